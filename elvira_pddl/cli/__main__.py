"""``python -m elvira_pddl.cli ...`` is the ``elvira-pddl`` command."""

from elvira_pddl.cli import main

if __name__ == "__main__":  # not when a fork server or spawned worker imports the main module
    main()
