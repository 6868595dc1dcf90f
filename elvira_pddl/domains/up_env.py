"""Guarded use of unified-planning's global environment.

UP hash-conses every expression in one environment-wide table without locking, so two threads building or
reading UP models at once can create duplicate nodes. Everything in this package that touches UP holds
``UP_LOCK``; separate processes have their own environments and run in parallel.
"""

from __future__ import annotations

import threading

from unified_planning.shortcuts import get_environment

UP_LOCK = threading.RLock()


def quiet_environment() -> None:
    """Stop UP from printing engine credits on standard output."""
    get_environment().credits_stream = None
