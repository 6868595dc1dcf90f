"""The ``elvira-pddl`` command line: parse, call the library, print. No planning logic lives here.

Every command lives in a module of this package and is imported only when it runs (or when ``--help`` lists it:
the command modules import nothing heavy at module level), so a command pays only for what it uses.

Exit codes: 0 solved / done, 1 unsolvable, 2 usage error, 3 bad input file, 4 timeout, 5 planner failure or
internal error. Errors are one line on stderr.
"""

from __future__ import annotations

from elvira_pddl.cli.group import LazyGroup
from elvira_pddl.cli.help import MAIN_EPILOG

#: command name -> "module:attribute" of its click command
COMMANDS = {
    "plan": "elvira_pddl.cli.plan:plan",
    "export": "elvira_pddl.cli.plan:export",
    "world": "elvira_pddl.cli.world:world",
    "tasks": "elvira_pddl.cli.tasks:tasks",
    "history": "elvira_pddl.cli.history:history",
    "optimize": "elvira_pddl.cli.optimize:optimize",
    "simulate": "elvira_pddl.cli.simulate:simulate",
    "anchor": "elvira_pddl.cli.anchor:anchor",
    "pddl": "elvira_pddl.cli.pddl:pddl_group",
}

main = LazyGroup(
    name="elvira-pddl",
    commands_by_path=COMMANDS,
    help="Plan fast over an optimized hierarchy of a robot's symbolic map (ELVIRA / HPWA, PDDL, Fast Downward).",
    epilog=MAIN_EPILOG,
)

__all__ = ["main"]
