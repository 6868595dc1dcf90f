"""``python -m elvira_pddl.cli ...`` is the ``elvira-pddl`` command."""

from elvira_pddl.cli import main

main()
