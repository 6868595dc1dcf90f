"""Help texts several commands share: the exit-code epilogs (``\\b`` keeps click from re-wrapping them)."""

from __future__ import annotations

_TAIL = ("  3  bad input file: unreadable, malformed or inconsistent\n"
         "  5  internal error\n")
_SIGNALS = "  130  interrupted (Ctrl-C)\n  143  terminated (SIGTERM)"
_COMMON = "  2  usage error: bad options, an output that cannot be written there\n" + _TAIL + _SIGNALS
#: the same for the commands that take a goal (``export``)
_GOALS = ("  2  usage error: bad options, unknown goal objects, malformed goal atoms, an output that cannot\n"
          "     be written there\n" + _TAIL + _SIGNALS)

#: epilog of the planning commands (``plan``)
PLAN_EPILOG = ("\b\nExit codes:\n  0  solved\n  1  the task is unsolvable\n"
                   "  2  usage error: bad options, unknown goal objects, malformed goal atoms\n"
                   "  3  bad input file: unreadable, malformed or inconsistent world, task or hierarchy file\n"
                   "  4  the planner timed out (the limit counts from the command's start)\n"
                   "  5  planner failure or internal error\n  130  interrupted (Ctrl-C)\n  143  terminated (SIGTERM)")

#: epilog of ``pddl plan``
PDDL_EPILOG = ("\b\nExit codes:\n  0  solved\n  1  the task is unsolvable\n"
               "  2  usage error: bad options, an output (--out) that cannot be written there\n"
               "  3  bad input file: unreadable or malformed PDDL (the message names file:line)\n"
               "  4  the planner timed out\n  5  planner failure or internal error\n  130  interrupted (Ctrl-C)\n"
               "  143  terminated (SIGTERM)")

#: epilog of ``pddl export`` (``--prune`` plans first)
PDDL_EXPORT_EPILOG = ("\b\nExit codes:\n  0  done\n  1  --prune: the problem is unsolvable\n"
                      "  2  usage error: bad options, an output (--out) that cannot be written there or is an input\n"
                      "  3  bad input file: unreadable or malformed PDDL (the message names file:line)\n"
                      "  4  --prune: the plan it follows timed out\n  5  planner failure or internal error\n"
                      "  130  interrupted (Ctrl-C)\n  143  terminated (SIGTERM)")

#: epilog of the commands that may evaluate on a Dask cluster (``optimize``, ``simulate``)
CLUSTER_EPILOG = ("\b\nExit codes:\n  0  done\n" + _COMMON.replace(
    _SIGNALS, "  6  the Dask cluster (--cluster) cannot be reached or went away; --resume continues\n" + _SIGNALS))

#: epilog of every other command
EPILOG = "\b\nExit codes:\n  0  done\n" + _COMMON

#: epilog of ``export`` (a command that takes a goal but does not plan)
GOAL_EPILOG = "\b\nExit codes:\n  0  done\n" + _GOALS

#: the help of ``--quiet`` on the commands that show progress
QUIET_HELP = ("No progress on stderr (by default: a live bar on a terminal, a plain line every few seconds "
              "otherwise).")

#: the help of a figure path option
FIGURE_HELP = "The format follows the suffix: .png, .svg or .pdf."

#: epilog of ``elvira-pddl`` itself
MAIN_EPILOG = ("\b\nExit codes (every command):\n  0  done (plan: solved)\n  1  the task is unsolvable\n"
               "  2  usage error\n  3  bad input file\n  4  the planner timed out\n"
               "  5  planner failure or internal error\n  6  the Dask cluster cannot be reached\n"
               "  130  interrupted (Ctrl-C)\n  143  terminated (SIGTERM)")
