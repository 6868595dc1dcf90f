"""The fork server that unified-planning's limited calls are forked from.

A clean, single-threaded process that has imported unified-planning once: children forked from it start warm, and
never inherit a lock held by one of the caller's threads. It is started before the caller imports
unified-planning itself, so that its own import (about a second) overlaps the caller's instead of delaying the
first limited call past its limit. It ends with the caller.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.forkserver
from functools import cache
from multiprocessing.context import ForkServerContext

_PRELOAD = "elvira_pddl.planner.up_solve"


@cache
def forkserver() -> ForkServerContext:
    """The context limited calls are started in; the server is started (not waited for) on first use."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([_PRELOAD])
    multiprocessing.forkserver.ensure_running()
    return context  # type: ignore[return-value]
