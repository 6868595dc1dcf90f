"""The one call through which PDDL planning reaches a search engine: ``solve_task(task, timeout)``.

The in-process compiled search (``planner.native``) solves the task when it can (its searches, a task below
its size threshold); otherwise Fast Downward's ``downward`` binary solves the task's text form, with the reason
recorded in the result's ``fallback``.
"""

from __future__ import annotations

import time

from elvira_pddl.errors import PlannerFailure
from elvira_pddl.planner import native
from elvira_pddl.planner.base import Fallback, PlanResult, PlanStatus
from elvira_pddl.planner.downward import run_downward
from elvira_pddl.planner.fast_engine import KILL_MARGIN_S, run_result, search_string
from elvira_pddl.planner.inprocess_engine import IN_PROCESS_SEARCHES, MAX_ACTIONS
from elvira_pddl.planner.sastask import SasTask, sas_task_text

#: the search used unless told otherwise (``fast_engine.SEARCHES``: wastar, lama-first, optimal)
DEFAULT_SEARCH = "wastar"


_STATUS = {native.SearchStatus.SOLVED: PlanStatus.SOLVED, native.SearchStatus.UNSOLVABLE: PlanStatus.UNSOLVABLE,
           native.SearchStatus.TIMEOUT: PlanStatus.TIMEOUT}


def solve_task(task: SasTask, timeout: float | None, search: str = DEFAULT_SEARCH) -> PlanResult:
    """Solve a SAS+ task; the plan's actions are the operator names split at spaces.

    ``cpu_time_s`` is this thread's time (plus the search process's on Fast Downward); a planner that cannot run
    is an ``ERROR``.
    """
    reason = None
    if search not in IN_PROCESS_SEARCHES:
        reason = Fallback.SEARCH
    elif not native.available():
        reason = Fallback.UNAVAILABLE
    elif len(task.operators) > MAX_ACTIONS:
        reason = Fallback.SIZE
    if reason is None:
        return _solve_in_process(task, timeout, search)
    result = _solve_on_downward(task, timeout, search)
    result.fallback = reason
    return result


def _solve_in_process(task: SasTask, timeout: float | None, search: str) -> PlanResult:
    start, cpu0 = time.perf_counter(), time.thread_time()
    found = native.search(task, IN_PROCESS_SEARCHES[search], timeout=timeout)
    status = _STATUS.get(found.status, PlanStatus.ERROR)
    stats = {"expanded": float(found.expanded), "generated": float(found.generated),
             "evaluated": float(found.evaluated), "search_time_s": found.search_time_s, "process_cpu_s": 0.0}
    message = {PlanStatus.TIMEOUT: "time limit reached",
               PlanStatus.ERROR: f"the in-process search stopped: {found.status.value}"}.get(status, "")
    plan = [tuple(task.operators[i].name.split()) for i in found.plan] if status is PlanStatus.SOLVED else []
    return PlanResult(status, plan=plan, planner_cost=found.cost, planning_time_s=time.perf_counter() - start,
                      stats=stats, message=message, cpu_time_s=time.thread_time() - cpu0)


def _solve_on_downward(task: SasTask, timeout: float | None, search: str) -> PlanResult:
    start, cpu0 = time.perf_counter(), time.thread_time()
    text = sas_task_text(task)
    limit = None if timeout is None else max(0.01, timeout - (time.perf_counter() - start))
    try:
        run = run_downward(text, search_string(search, limit), None if limit is None else limit + KILL_MARGIN_S)
    except (OSError, PlannerFailure) as exc:
        return PlanResult(PlanStatus.ERROR, planning_time_s=time.perf_counter() - start, message=str(exc))
    result = run_result(run)
    result.planning_time_s = time.perf_counter() - start
    if run.cpu_s is not None:
        result.stats["process_cpu_s"] = run.cpu_s
    result.cpu_time_s = time.thread_time() - cpu0 + (run.cpu_s or 0.0)
    return result
