"""The fast engine: the SAS+ task written directly from the problem, solved by the ``downward`` binary.

No PDDL, no translator, no Python driver: one process start per call. Built-in searches get
``max_time=timeout`` so Fast Downward stops by itself and reports its statistics; the process is killed
``KILL_MARGIN_S`` later if it has not (and, for custom search strings, at ``timeout``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.errors import PlannerFailure, UnknownSearch, UsageError
from elvira_pddl.planner import fdlog
from elvira_pddl.planner.base import PlanResult, PlanStatus
from elvira_pddl.planner.downward import DownwardRun, run_downward
from elvira_pddl.planner.sas import DeadlineReached, sas_text

#: Fast Downward's ``lama-first`` alias (driver/aliases.py), with a slot for the time limit.
LAMA_FIRST = (
    "let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),pref=false),"
    "cost_type=one),let(hff, eval_modify_costs(ff(),cost_type=one),"
    "lazy_greedy([hff,hlm],preferred=[hff,hlm],cost_type=one,reopen_closed=false{limit})))"
)
#: Lazy weighted A* (w = 3) on FF with preferred operators, on the real action costs (+1): the default, because it
#: finds short routes (lama-first ignores costs) at about the same speed on our subproblems (bench/RESULTS.md).
WASTAR = (
    "let(hff,eval_modify_costs(ff(),cost_type=plusone),"
    "lazy_wastar([hff],preferred=[hff],w=3,cost_type=plusone{limit}))"
)
#: Lazy greedy best-first search on FF with unit costs and preferred operators: lama-first without its landmark
#: heuristic (the in-process engine's "greedy", run here as its reference).
GREEDY = (
    "let(hff,eval_modify_costs(ff(),cost_type=one),"
    "lazy_greedy([hff],preferred=[hff],cost_type=one,reopen_closed=false{limit}))"
)
#: A* with LM-cut (what up-fast-downward's optimal engine runs), with a slot for the time limit.
OPTIMAL = "astar(lmcut(){limit})"
SEARCHES = {"wastar": WASTAR, "greedy": GREEDY, "lama-first": LAMA_FIRST, "optimal": OPTIMAL}
DEFAULT_SEARCH = "wastar"
#: How long after ``timeout`` a built-in search that did not stop by itself is killed.
KILL_MARGIN_S = 0.25


def search_string(search: str, timeout: float | None) -> str:
    """The ``--search`` argument for a built-in name (with ``max_time``) or a custom search string."""
    if search in SEARCHES:
        return SEARCHES[search].format(limit="" if timeout is None else f", max_time={max(timeout, 0.0):.3f}")
    return search


@dataclass
class FastEngine:
    """``Engine`` on Fast Downward's search binary; ``search`` is a name of ``SEARCHES`` or a search string."""

    search: str = "wastar"
    name: str = "fast"

    def __post_init__(self) -> None:
        if self.search not in SEARCHES and "(" not in self.search:
            raise UnknownSearch(self.search, tuple(SEARCHES), strings=True)

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        """Plan for ``problem``; statuses from downward's exit code and log (see ``fdlog``).

        A malformed problem (inconsistent stacks, unknown names) raises ``BadInput``: that is not a planner failure.
        """
        start, cpu_start = time.perf_counter(), time.thread_time()
        try:  # writing the task counts against the limit
            sas = sas_text(problem, None if timeout is None else start + timeout)
        except DeadlineReached:
            return PlanResult(PlanStatus.TIMEOUT, planning_time_s=time.perf_counter() - start,
                              stats={"process_cpu_s": 0.0}, message="time limit reached while writing the task",
                              cpu_time_s=time.thread_time() - cpu_start)
        kill_after = None
        if timeout is not None:
            timeout = max(0.01, timeout - (time.perf_counter() - start))
            kill_after = timeout + (KILL_MARGIN_S if self.search in SEARCHES else 0.0)
        try:
            run = run_downward(sas, search_string(self.search, timeout), kill_after)
        except (OSError, PlannerFailure) as exc:
            return PlanResult(PlanStatus.ERROR, planning_time_s=time.perf_counter() - start, message=str(exc))
        result = run_result(run)
        result.planning_time_s = time.perf_counter() - start
        if run.cpu_s is not None:
            result.stats["process_cpu_s"] = run.cpu_s
            result.cpu_time_s = time.thread_time() - cpu_start + run.cpu_s
        return result


def run_result(run: DownwardRun) -> PlanResult:
    """The outcome of a ``downward`` run, from its exit code and log (times are the caller's to set);
    ``UsageError`` when Fast Downward cannot run the search it was given."""
    log = fdlog.parse_search_log(run.stdout, run.exit_code)
    stats = log.stats()
    if not run.killed and run.exit_code in fdlog.EXIT_PLAN_FOUND_CODES and run.plan is not None:
        return PlanResult(PlanStatus.SOLVED, plan=run.plan, planner_cost=log.plan_cost, stats=stats)
    if run.killed or log.timed_out:
        return PlanResult(PlanStatus.TIMEOUT, stats=stats, message="time limit reached")
    if log.unsolvable:
        return PlanResult(PlanStatus.UNSOLVABLE, stats=stats)
    if run.exit_code == fdlog.EXIT_OUT_OF_MEMORY:
        return PlanResult(PlanStatus.ERROR, stats=stats, message="Fast Downward ran out of memory")
    reason = fdlog.error_line(run.stderr) or fdlog.error_line(run.stdout)
    if run.exit_code in (fdlog.EXIT_SEARCH_INPUT_ERROR, fdlog.EXIT_SEARCH_UNSUPPORTED):
        raise UsageError(f"Fast Downward cannot run this search: {reason}")
    return PlanResult(PlanStatus.ERROR, stats=stats, message=f"downward exited with {run.exit_code}: {reason}")
