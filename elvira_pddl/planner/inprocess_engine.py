"""The in-process engine: the box domain's SAS+ task (``planner.sas``) solved by the compiled search
(``planner.native``) in the calling thread, with no process per call.

Its "wastar" is Fast Downward's lazy weighted A* with FF and preferred operators, raced against a blind
uniform-cost search (``planner.native``): its plan is ``FastEngine("wastar")``'s or, when the blind search ends
first (small state spaces), an optimal one, never a dearer one; with ``exact=True`` it is Fast Downward's search
step for step, the same plans and counters as ``FastEngine("wastar")``. "greedy" is lazy greedy best-first search
on FF with unit costs. A problem it does not take is handed to ``FastEngine`` with the reason in
``PlanResult.fallback``:

* ``Fallback.SIZE``: more ground actions than ``max_actions`` (``MAX_ACTIONS`` by default, see there);
* ``Fallback.SEARCH``: a search it does not implement ("optimal", "lama-first", a Fast Downward search string);
* ``Fallback.UNAVAILABLE``: the C extension is not built here.

A search that reaches the memory cap (``max_memory_mb``) ends with ``PlanStatus.ERROR`` and a one-line message:
Fast Downward would not do better within the same memory.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.errors import UnknownSearch
from elvira_pddl.planner import boxtask, native
from elvira_pddl.planner.base import Fallback, PlanResult, PlanStatus
from elvira_pddl.planner.fast_engine import SEARCHES, FastEngine
from elvira_pddl.planner.sas import DeadlineReached

#: The searches run in process; any other known search goes to Fast Downward.
IN_PROCESS_SEARCHES = {"wastar": native.Algorithm.WASTAR, "greedy": native.Algorithm.GREEDY}
#: Ground actions (``PlanningProblem.ground_action_count``) above which Fast Downward plans instead.
#: Measured (bench/engine_sizes.py, bench/RESULTS.md): the in-process call is faster than Fast Downward's at
#: every size tried, up to 200,000 ground actions, so the threshold is where the tests and measurements stop,
#: not a crossover: beyond it the in-process engine is unmeasured and Fast Downward, the reference, plans.
MAX_ACTIONS = 200_000
#: Memory the search may allocate before it gives up (states, search nodes, open lists).
MAX_MEMORY_MB = 2048.0

_STATUS = {
    native.SearchStatus.SOLVED: PlanStatus.SOLVED,
    native.SearchStatus.UNSOLVABLE: PlanStatus.UNSOLVABLE,
    native.SearchStatus.TIMEOUT: PlanStatus.TIMEOUT,
    native.SearchStatus.LIMIT: PlanStatus.ERROR,
    native.SearchStatus.ERROR: PlanStatus.ERROR,
}


def check_search(search: str) -> None:
    """``UnknownSearch`` unless ``search`` runs in process or on Fast Downward (a name, or a search string)."""
    if search not in IN_PROCESS_SEARCHES and search not in SEARCHES and "(" not in search:
        raise UnknownSearch(search, tuple(dict.fromkeys([*IN_PROCESS_SEARCHES, *SEARCHES])), strings=True)


@dataclass
class InProcessEngine:
    """``Engine`` on the compiled in-process search; ``search`` is "wastar", "greedy", or a search for Fast
    Downward (a name of ``fast_engine.SEARCHES`` or a search string), which it then hands on. ``exact``: Fast
    Downward's search step for step (``native.search``'s ``exact``)."""

    search: str = "wastar"
    name: str = "inprocess"
    max_actions: int = MAX_ACTIONS
    max_memory_mb: float = MAX_MEMORY_MB
    exact: bool = False

    def __post_init__(self) -> None:
        check_search(self.search)
        self._fast: FastEngine | None = None

    def fallback_reason(self, problem: PlanningProblem) -> Fallback | None:
        """Why ``problem`` would go to Fast Downward (None: it is solved in process)."""
        if self.search not in IN_PROCESS_SEARCHES:
            return Fallback.SEARCH
        if not native.available():
            return Fallback.UNAVAILABLE
        if problem.ground_action_count() > self.max_actions:
            return Fallback.SIZE
        return None

    def caps_memory(self, problem: PlanningProblem) -> bool:
        """Whether ``max_memory_mb`` bounds the search for ``problem`` (it does unless Fast Downward plans it)."""
        return self.fallback_reason(problem) is None

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        """Plan for ``problem`` in process (or on Fast Downward, see ``fallback_reason``).

        ``cpu_time_s`` is this thread's CPU time over the whole call (writing the task and searching);
        ``stats["process_cpu_s"]`` is 0 (there is no planner process).
        A malformed problem raises ``BadInput``, as with the other engines.
        """
        reason = self.fallback_reason(problem)
        if reason is not None:
            return self._hand_on(problem, timeout, reason)
        start, cpu_start = time.perf_counter(), time.thread_time()
        deadline = None if timeout is None else start + timeout
        try:
            prepared = boxtask.prepare(problem, deadline)  # the task straight into the compiled search
        except DeadlineReached:
            return PlanResult(PlanStatus.TIMEOUT, planning_time_s=time.perf_counter() - start,
                              message="time limit reached while writing the task",
                              cpu_time_s=time.thread_time() - cpu_start)
        task = prepared.task
        remaining = None if deadline is None else max(0.0, deadline - time.perf_counter())
        found = native.run(task.compiled, prepared.initial, prepared.goal, IN_PROCESS_SEARCHES[self.search],
                           timeout=remaining, max_memory_mb=self.max_memory_mb, exact=self.exact)
        status = _STATUS[found.status]
        plan = task.plan(found.plan) if status is PlanStatus.SOLVED else []
        stats: dict[str, float] = {
            "expanded": found.expanded, "generated": found.generated, "evaluated": found.evaluated,
            "reopened": found.reopened, "states": found.states, "search_time_s": found.search_time_s,
            "operators": task.operator_count,
            # the raced blind search: its expansions, and 1 when it ended first (the plan is optimal)
            "blind_expanded": found.blind_expanded, "optimal": float(found.optimal),
            # the work units both searches spent: a measure of the call's effort that the load does not move
            "work": found.ff_work + found.blind_work,
            # no planner process: the whole CPU time is this thread's, which callers measure around the call
            "process_cpu_s": 0.0,
        }
        if found.cost is not None:
            stats["plan_cost"] = found.cost
        return PlanResult(status, plan=plan, planner_cost=found.cost, planning_time_s=time.perf_counter() - start,
                          stats=stats, message=found.message, cpu_time_s=time.thread_time() - cpu_start)

    def _hand_on(self, problem: PlanningProblem, timeout: float | None, reason: Fallback) -> PlanResult:
        if self._fast is None:
            self._fast = FastEngine(self.search)
        result = self._fast.solve(problem, timeout)
        result.fallback = reason
        return result
