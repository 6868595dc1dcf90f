"""up-fast-downward's engines, with the translator's ``output.sas`` kept in UP's per-call temporary directory.

As shipped, Fast Downward's driver writes ``output.sas`` into the *current directory*: two processes planning
at once from the same directory overwrite each other's task and get wrong plans, errors, or a false
"unsolvable". These subclasses pass ``--sas-file`` next to the plan file, so every call is self-contained.
"""

from __future__ import annotations

import os

from unified_planning.shortcuts import get_environment
from up_fast_downward.fast_downward import FastDownwardOptimalPDDLPlanner, FastDownwardPDDLPlanner

#: UP factory name -> class name in this module
ENGINES = {
    "elvira-fast-downward": "PrivateSasFastDownward",
    "elvira-fast-downward-opt": "PrivateSasFastDownwardOptimal",
}


def _with_private_sas_file(cmd: list[str], plan_filename: str) -> list[str]:
    return [*cmd, "--sas-file", os.path.join(os.path.dirname(plan_filename), "output.sas")]


class PrivateSasFastDownward(FastDownwardPDDLPlanner):
    """``fast-downward`` (lama-first) with a private ``output.sas``."""

    def _base_cmd(self, plan_filename: str) -> list[str]:
        return _with_private_sas_file(super()._base_cmd(plan_filename), plan_filename)


class PrivateSasFastDownwardOptimal(FastDownwardOptimalPDDLPlanner):
    """``fast-downward-opt`` (A* with LM-cut) with a private ``output.sas``."""

    def _base_cmd(self, plan_filename: str) -> list[str]:
        return _with_private_sas_file(super()._base_cmd(plan_filename), plan_filename)


def register_engines() -> None:
    """Add both engines to UP's factory (once; call with ``UP_LOCK`` held)."""
    factory = get_environment().factory
    for name, class_name in ENGINES.items():
        if name not in factory.engines:
            factory.add_engine(name, __name__, class_name)
