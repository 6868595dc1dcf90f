"""What fits in this machine's memory: refuse a size up front, with the estimate, instead of running out later;
and building large structures without garbage-collector pauses."""

from __future__ import annotations

import contextlib
import gc
import os
from collections.abc import Iterator

from elvira_pddl.errors import ElviraError

GIB = 1024 ** 3


def available_bytes() -> int | None:
    """The memory available to a new process (``MemAvailable`` of /proc/meminfo), or None when unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_fits(what: str, need_bytes: float, error: type[ElviraError], available: int | None = None) -> None:
    """Raise ``error`` with the estimate when ``need_bytes`` exceed the available memory (``available``, default:
    ``available_bytes()``); do nothing when the available memory is unknown."""
    have = available_bytes() if available is None else available
    if have is not None and need_bytes > have:
        raise error(f"{what} would need about {need_bytes / GIB:.1f} GiB of memory; {have / GIB:.1f} GiB is "
                    f"available")


@contextlib.contextmanager
def paused_gc() -> Iterator[None]:
    """Run a block that makes many objects without the cyclic garbage collector scanning them again and again;
    restores the collector's previous state.

    For blocks that make many long-lived objects (a large world, a hierarchy) and for planning one task (its
    subproblems, SAS+ tasks and operators are small acyclic tuples, freed by reference counting, while the
    collections their allocations trigger scan every young object, the planner's caches included)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
