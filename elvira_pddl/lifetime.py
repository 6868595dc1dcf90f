"""Child processes that never outlive the process that started them.

``die_with_parent`` asks the Linux kernel to send SIGKILL to the calling process when its parent dies
(``prctl(PR_SET_PDEATHSIG)``): worker processes and planner processes call it right after they start, so a
``kill -9`` of the command leaves nothing running. Elsewhere it falls back to a watch thread.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable

_PR_SET_PDEATHSIG = 1


def _load_prctl() -> Callable[..., int] | None:
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True).prctl  # type: ignore[no-any-return]
    except (OSError, AttributeError):
        return None


#: resolved once, here: a child between fork and exec must not load libraries
_PRCTL = _load_prctl()


def _prctl_pdeathsig() -> bool:
    return _PRCTL is not None and _PRCTL(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0


def die_with_parent(parent: int) -> None:
    """Make this process end when process ``parent`` (its parent now) ends; exit at once if it already has."""
    if not _prctl_pdeathsig():
        threading.Thread(target=_watch, args=(parent,), daemon=True).start()
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _watch(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def preexec_die_with_parent() -> None:
    """For ``subprocess.Popen(preexec_fn=...)``: the child gets SIGKILL when the thread that started it ends
    (Linux ties PDEATHSIG to the parent thread; our planner calls wait in the thread that started them)."""
    _prctl_pdeathsig()


def seconds_since_start() -> float:
    """Wall seconds since this process started (interpreter start-up and imports included): what a whole-command
    time limit is measured from. Falls back to 0 where ``/proc`` cannot tell."""
    try:
        with open("/proc/self/stat", "rb") as handle:
            fields = handle.read().rsplit(b")", 1)[1].split()
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22 of stat(5), after pid and comm
        with open("/proc/uptime", "rb") as handle:
            uptime = float(handle.read().split()[0])
    except (OSError, ValueError, IndexError):
        return 0.0
    return max(0.0, uptime - started)


#: monotonic time at which the running command started counting (None: the process start)
_command_start: float | None = None


def start_command(whole_process: bool) -> None:
    """Mark the start of a command: the process start when the command is the process (``elvira-pddl ...``),
    now when it is invoked in an existing process (a test's runner, a notebook)."""
    global _command_start
    _command_start = None if whole_process else time.monotonic()


def seconds_since_command_start() -> float:
    """Seconds since the running command started (see ``start_command``): what ``--timeout`` counts."""
    if _command_start is None:
        return seconds_since_start()
    return time.monotonic() - _command_start
