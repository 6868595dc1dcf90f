"""Per-call timing of an engine, for benchmarks."""

from __future__ import annotations

import statistics
import time

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.errors import PlannerFailure
from elvira_pddl.planner.base import Engine


def per_call_ms(engine: Engine, problem: PlanningProblem, n: int = 20, timeout: float | None = 60.0) -> float:
    """Median wall time in milliseconds of ``n`` solved calls (after one untimed warm-up call).

    Raises ``PlannerFailure`` if a call does not solve the problem: timing failures would mean nothing.
    """
    times = []
    for i in range(n + 1):
        start = time.perf_counter()
        result = engine.solve(problem, timeout)
        elapsed = time.perf_counter() - start
        if not result.solved:
            raise PlannerFailure(f"{engine.name}: {result.status.value} on {problem.name}: {result.message}")
        if i:
            times.append(elapsed * 1000.0)
    return statistics.median(times)


def ten_place_problem() -> PlanningProblem:
    """The benchmarks' per-call problem: a corridor of ten places with a loop; b2 sits on b1 at p4 and b1
    must end on b2 at p8, with the robot back at p0."""
    locations = tuple(f"p{i}" for i in range(10))
    edges = tuple((locations[i], locations[i + 1], 100 + 10 * i) for i in range(9)) + (("p0", "p9", 400),)
    return PlanningProblem("bench-10x2", locations, edges, ("b1", "b2"), "p0", (("b1", "p4"),), (("b2", "b1"),),
                           (("on", "b1", "b2"), ("box-at", "b2", "p8"), ("robot-at", "p0")))
