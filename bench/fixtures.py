"""What the benchmarks share: the 10-place per-call problem, side-by-side call timing, HPWA's subproblems."""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass, field

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.errors import PlannerFailure
from elvira_pddl.methods import plan_task
from elvira_pddl.planner import boxtask, sas
from elvira_pddl.planner.base import Engine, PlanResult
from elvira_pddl.plans.records import PlanMethod
from elvira_pddl.tasks import Task
from elvira_pddl.world import World


def ten_place_problem() -> PlanningProblem:
    """The benchmarks' per-call problem: a corridor of ten places with a loop; b2 sits on b1 at p4 and b1
    must end on b2 at p8, with the robot back at p0."""
    locations = tuple(f"p{i}" for i in range(10))
    edges = tuple((locations[i], locations[i + 1], 100 + 10 * i) for i in range(9)) + (("p0", "p9", 400),)
    return PlanningProblem("bench-10x2", locations, edges, ("b1", "b2"), "p0", (("b1", "p4"),), (("b2", "b1"),),
                           (("on", "b1", "b2"), ("box-at", "b2", "p8"), ("robot-at", "p0")))


@dataclass
class CallTimes:
    """Wall and CPU milliseconds of the calls of one engine."""

    wall_ms: list[float] = field(default_factory=list)
    cpu_ms: list[float] = field(default_factory=list)

    @property
    def wall(self) -> float:
        return statistics.median(self.wall_ms)

    @property
    def cpu(self) -> float:
        return statistics.median(self.cpu_ms)


def timed_call(engine: Engine, problem: PlanningProblem, timeout: float | None = 60.0,
               cold: bool = False) -> tuple[PlanResult, float, float]:
    """One call: (result, wall ms, CPU ms); ``cold`` clears the SAS+ caches first (a subproblem seen once)."""
    if cold:
        clear_task_caches()
    start = time.perf_counter()
    result = engine.solve(problem, timeout)
    return result, (time.perf_counter() - start) * 1000.0, result.cpu_s * 1000.0


def side_by_side(engines: dict[str, Engine], problem: PlanningProblem, calls: int,
                 timeout: float | None = 60.0) -> dict[str, CallTimes]:
    """``calls`` solved calls per engine, interleaved in a rotating order after one untimed warm-up call each.

    Raises ``PlannerFailure`` if a call does not solve the problem: timing failures would mean nothing.
    """
    times = {name: CallTimes() for name in engines}
    names = list(engines)
    for name in names:
        engines[name].solve(problem, timeout)
    for i in range(calls):
        for name in names[i % len(names):] + names[:i % len(names)]:
            result, wall, cpu = timed_call(engines[name], problem, timeout)
            if not result.solved:
                raise PlannerFailure(f"{name}: {result.status.value} on {problem.name}: {result.message}")
            times[name].wall_ms.append(wall)
            times[name].cpu_ms.append(cpu)
    return times


def clear_task_caches() -> None:
    """Forget the cached SAS+ layouts and operator sets (and so their compiled forms), and the in-process
    engine's compiled box tasks."""
    sas.clear_caches()
    boxtask.clear_caches()


class Recorder:
    """An engine that passes calls on and keeps every problem it was asked to solve."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self.name = engine.name
        self.search = getattr(engine, "search", "")
        self.problems: list[PlanningProblem] = []

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        self.problems.append(problem)
        return self.engine.solve(problem, timeout)


def hpwa_subproblems(world: World, tasks: list[Task], engine: Engine, hierarchies: dict) -> list[PlanningProblem]:
    """The planner calls HPWA makes for each task on each hierarchy (whole refinement, fresh caches)."""
    recorder = Recorder(engine)
    for hierarchy in hierarchies.values():
        for task in tasks:
            plan_task(world, task.goal, recorder, hierarchy, PlanMethod.HPWA, validate=False)
    return recorder.problems


def pearson(xs: list[float], ys: list[float]) -> float:
    """Pearson's correlation coefficient (nan for fewer than two points or no spread)."""
    n = len(xs)
    if n < 2:
        return math.nan
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    sxx = sum((x - mx) ** 2 for x in xs)
    syy = sum((y - my) ** 2 for y in ys)
    return sxy / math.sqrt(sxx * syy) if sxx > 0 and syy > 0 else math.nan


def spearman(xs: list[float], ys: list[float]) -> float:
    """Spearman's rank correlation (average ranks for ties)."""

    def ranks(values: list[float]) -> list[float]:
        order = sorted(range(len(values)), key=values.__getitem__)
        result = [0.0] * len(values)
        i = 0
        while i < len(order):
            j = i
            while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
                j += 1
            for k in range(i, j + 1):
                result[order[k]] = (i + j) / 2.0
            i = j + 1
        return result

    return pearson(ranks(xs), ranks(ys))
