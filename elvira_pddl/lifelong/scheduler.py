"""A discrete-event scheduler over a simulated or a real-time clock.

The three ELVIRA loops (anchoring, optimizer, tasks) are periodic entries; one-shot entries (the robot
finishing an action) go in the same queue. Entries run in order of (time, priority, insertion), so a run is
deterministic. ``SimulatedClock`` jumps to the next entry; ``RealTimeClock`` sleeps until the wall clock has
caught up with it at ``speedup`` simulated seconds per wall second. The queue is JSON-ready for checkpoints.

>>> s = Scheduler(SimulatedClock())
>>> s.every("optimizer", 60.0, priority=1)
>>> s.every("tasks", 300.0, priority=2)
>>> [(e.t, e.name) for e in (s.pop() for _ in range(3))]
[(0.0, 'optimizer'), (0.0, 'tasks'), (60.0, 'optimizer')]
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, field
from typing import Any, Protocol


class Clock(Protocol):
    """Simulated time in seconds; ``advance_to`` moves it forward (and may wait)."""

    now: float

    def advance_to(self, t: float) -> None: ...


@dataclass
class SimulatedClock:
    """Time-compressed: jumps straight to the next event."""

    now: float = 0.0

    def advance_to(self, t: float) -> None:
        self.now = max(self.now, t)


@dataclass
class RealTimeClock:
    """Runs ``speedup`` simulated seconds per wall second, sleeping until each event is due (never backwards:
    when the work falls behind, events run late and ``lag_s`` says by how much)."""

    speedup: float = 1.0
    now: float = 0.0
    lag_s: float = 0.0
    _origin: tuple[float, float] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.speedup <= 0:
            raise ValueError("speedup must be > 0")

    def advance_to(self, t: float) -> None:
        wall = time.monotonic()
        if self._origin is None:
            self._origin = (wall, self.now)
        wall0, sim0 = self._origin
        due = wall0 + (t - sim0) / self.speedup
        if due > wall:
            time.sleep(due - wall)
        self.lag_s = max(0.0, (wall - due) * self.speedup)
        self.now = max(self.now, t)


@dataclass(order=True, frozen=True)
class Entry:
    """A queued event: when, priority among equal times, insertion number; ``period`` > 0 repeats it."""

    t: float
    priority: int
    seq: int
    name: str = field(compare=False)
    period: float = field(default=0.0, compare=False)


class Scheduler:
    """A priority queue of entries over a clock."""

    def __init__(self, clock: Clock) -> None:
        self.clock = clock
        self._queue: list[Entry] = []
        self._seq = 0

    def _push(self, t: float, name: str, priority: int, period: float) -> None:
        heapq.heappush(self._queue, Entry(t, priority, self._seq, name, period))
        self._seq += 1

    def every(self, name: str, period: float, start: float = 0.0, priority: int = 0) -> None:
        """A loop: ``name`` runs at ``start``, ``start + period``, ..."""
        if period <= 0:
            raise ValueError(f"the period of {name!r} must be > 0")
        self._push(start, name, priority, period)

    def at(self, t: float, name: str, priority: int = 0) -> None:
        """A one-shot entry at time ``t``."""
        self._push(t, name, priority, 0.0)

    def peek_time(self) -> float | None:
        """The time of the next entry (None when the queue is empty)."""
        return self._queue[0].t if self._queue else None

    def pop(self) -> Entry:
        """Advance the clock to the next entry and return it; a loop's next run is queued first."""
        entry = heapq.heappop(self._queue)
        if entry.period > 0:
            self._push(entry.t + entry.period, entry.name, entry.priority, entry.period)
        self.clock.advance_to(entry.t)
        return entry

    def cancel(self, name: str) -> None:
        """Drop every queued entry called ``name``."""
        self._queue = [e for e in self._queue if e.name != name]
        heapq.heapify(self._queue)

    def to_state(self) -> dict[str, Any]:
        """The queue and counters, JSON-ready."""
        return {"now": self.clock.now, "seq": self._seq,
                "queue": [[e.t, e.priority, e.seq, e.name, e.period] for e in sorted(self._queue)]}

    def load_state(self, state: dict[str, Any]) -> None:
        """Restore ``to_state`` output (the clock is moved to the saved time)."""
        self._queue = [Entry(float(t), int(p), int(s), str(n), float(per)) for t, p, s, n, per in state["queue"]]
        heapq.heapify(self._queue)
        self._seq = int(state["seq"])
        self.clock.now = float(state["now"])
