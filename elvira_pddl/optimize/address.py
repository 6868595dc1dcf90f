"""Where the evaluations run: ``--cluster`` addresses (a module of its own, light, so the CLI can check them).

``tcp://HOST:PORT`` is a running Dask scheduler; ``local:N`` an in-process ``distributed.LocalCluster`` of N
worker processes that lives and dies with the command.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from elvira_pddl.errors import UsageError

_TCP = re.compile(r"tcp://[^\s:/]+:\d{1,5}")
_LOCAL = re.compile(r"local:(\d+)")


@dataclass(frozen=True)
class ClusterAddress:
    """A scheduler's address, or ``local_workers`` > 0 for a local cluster of that many worker processes."""

    scheduler: str | None = None
    local_workers: int = 0

    @classmethod
    def parse(cls, text: str) -> ClusterAddress:
        """``tcp://host:port`` or ``local:N`` (N >= 1); ``UsageError`` otherwise."""
        if _TCP.fullmatch(text):
            return cls(scheduler=text)
        local = _LOCAL.fullmatch(text)
        if local and int(local.group(1)) >= 1:
            return cls(local_workers=int(local.group(1)))
        raise UsageError(f"--cluster {text!r}: expected tcp://HOST:PORT (a Dask scheduler) or local:N (N >= 1)")

    def __str__(self) -> str:
        return self.scheduler if self.scheduler is not None else f"local:{self.local_workers}"
