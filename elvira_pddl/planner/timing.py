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
