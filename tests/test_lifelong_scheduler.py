"""The discrete-event scheduler: loop periods in simulated time, ordering, checkpoints, the real-time clock."""

from __future__ import annotations

import time

import pytest

from elvira_pddl.lifelong.scheduler import RealTimeClock, Scheduler, SimulatedClock


def paper_loops(clock: SimulatedClock | RealTimeClock) -> Scheduler:
    s = Scheduler(clock)
    s.every("anchoring", 10.0, priority=0)
    s.every("tasks", 300.0, priority=1)
    s.every("optimizer", 60.0, priority=2)
    return s


def run_until(s: Scheduler, end: float) -> list[tuple[float, str]]:
    seen = []
    while (t := s.peek_time()) is not None and t < end:
        entry = s.pop()
        seen.append((entry.t, entry.name))
        assert s.clock.now == entry.t
    return seen


def test_loops_run_at_their_periods_in_simulated_time() -> None:
    seen = run_until(paper_loops(SimulatedClock()), 3600.0)
    times = {name: [t for t, n in seen if n == name] for name in ("anchoring", "tasks", "optimizer")}
    assert times["anchoring"] == [10.0 * k for k in range(360)]
    assert times["optimizer"] == [60.0 * k for k in range(60)]
    assert times["tasks"] == [300.0 * k for k in range(12)]
    assert [t for t, _ in seen] == sorted(t for t, _ in seen)


def test_equal_times_run_by_priority_then_insertion() -> None:
    s = paper_loops(SimulatedClock())
    s.at(300.0, "robot", priority=3)
    s.at(300.0, "early", priority=-1)
    at_300 = [n for t, n in run_until(s, 310.0) if t == 300.0]
    assert at_300 == ["early", "anchoring", "tasks", "optimizer", "robot"]


def test_one_shot_entries_and_cancel() -> None:
    s = Scheduler(SimulatedClock())
    s.at(5.0, "robot")
    s.at(2.0, "robot")
    s.at(3.0, "other")
    s.cancel("robot")
    assert run_until(s, 10.0) == [(3.0, "other")]
    with pytest.raises(ValueError):
        s.every("bad", 0.0)


def test_state_round_trip_continues_identically() -> None:
    s = paper_loops(SimulatedClock())
    s.at(123.5, "robot", priority=3)
    run_until(s, 100.0)
    state = s.to_state()
    resumed = Scheduler(SimulatedClock())
    resumed.load_state(state)
    assert resumed.clock.now == s.clock.now
    assert run_until(resumed, 1000.0) == run_until(s, 1000.0)


def test_real_time_clock_sleeps_at_the_speed_up() -> None:
    s = Scheduler(RealTimeClock(speedup=100.0))
    s.every("tick", 2.0)
    start = time.monotonic()
    run_until(s, 10.0)  # 10 simulated seconds at 100x: ~0.08 s after the first tick
    elapsed = time.monotonic() - start
    assert 0.07 <= elapsed < 1.0
    with pytest.raises(ValueError):
        RealTimeClock(speedup=0.0)
