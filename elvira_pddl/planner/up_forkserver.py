"""The fork server that unified-planning's limited calls are forked from.

A clean, single-threaded process that has imported unified-planning once: children forked from it start warm, and
never inherit a lock held by one of the caller's threads. It is started before the caller imports
unified-planning itself, so that its own import (about a second) overlaps the caller's instead of delaying the
first limited call past its limit. It ends with the caller: at the caller's exit it is killed rather than asked
to stop, since a server still importing unified-planning on a busy machine would otherwise live on for seconds,
holding the caller's standard output and error open (a pipeline reading them would wait for it).
"""

from __future__ import annotations

import atexit
import multiprocessing
import multiprocessing.forkserver
import os
import signal
from functools import cache
from multiprocessing.context import ForkServerContext

_PRELOAD = "elvira_pddl.planner.up_solve"


@cache
def forkserver() -> ForkServerContext:
    """The context limited calls are started in; the server is started (not waited for) on first use."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([_PRELOAD])
    multiprocessing.forkserver.ensure_running()
    atexit.register(_end_server)
    return context  # type: ignore[return-value]


def _end_server() -> None:
    """Kill the fork server, then let multiprocessing reap it and remove its socket."""
    server = multiprocessing.forkserver._forkserver  # type: ignore[attr-defined]
    pid = getattr(server, "_forkserver_pid", None)
    if pid is None:
        return
    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass
    try:
        server._stop()  # type: ignore[attr-defined]
    except OSError:
        pass
