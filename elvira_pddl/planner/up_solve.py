"""The part of the up engine that runs unified-planning: imported only where a UP planner runs (the fork
server of limited calls, or the caller for a call without a limit), never just to make an ``UpEngine``."""

from __future__ import annotations

import re
import subprocess
import time
import warnings

from unified_planning.engines import PlanGenerationResultStatus as UpStatus
from unified_planning.engines.results import LogLevel, PlanGenerationResult
from unified_planning.exceptions import UPException
from unified_planning.shortcuts import OneshotPlanner

from elvira_pddl.domains.boxnav import build_up_problem
from elvira_pddl.domains.problem import Action, PlanningProblem
from elvira_pddl.domains.semantics import plan_cost
from elvira_pddl.domains.up_env import UP_LOCK, quiet_environment
from elvira_pddl.planner import fdlog
from elvira_pddl.planner.base import PlanResult, PlanStatus
from elvira_pddl.planner.up_fd import register_engines

_STATUS = {
    UpStatus.SOLVED_SATISFICING: PlanStatus.SOLVED,
    UpStatus.SOLVED_OPTIMALLY: PlanStatus.SOLVED,
    UpStatus.UNSOLVABLE_PROVEN: PlanStatus.UNSOLVABLE,
    UpStatus.UNSOLVABLE_INCOMPLETELY: PlanStatus.UNSOLVABLE,
    UpStatus.TIMEOUT: PlanStatus.TIMEOUT,
}
_TRANSLATE_DONE = re.compile(r"^Done! \[[0-9.]+s CPU, ([0-9.]+)s wall-clock\]", re.MULTILINE)
_MESSAGE_TAIL = 400
#: how long to wait for a timed-out planner, which UP only sends SIGTERM, to exit
_REAP_WAIT_S = 2.0


def solve_with_up(planner_name: str, params: dict[str, str], problem: PlanningProblem,
                  timeout: float | None) -> PlanResult:
    """Plan for ``problem`` in this process with the UP planner ``planner_name`` (see ``up_fd``) and ``params``."""
    start = time.perf_counter()
    with UP_LOCK:
        quiet_environment()
        register_engines()
        model = build_up_problem(problem)
        try:
            # a timed-out planner's Popen, pipes and all, is dropped by UP unwaited: reaped here, unwarned
            with warnings.catch_warnings(), OneshotPlanner(name=planner_name, params=params) as planner:
                warnings.simplefilter("ignore")
                # the model's bounded int fluent (distance) makes UP's kind check fail needlessly
                planner.skip_checks = True
                up_result = planner.solve(model.problem, timeout=timeout)
                if up_result.status is UpStatus.TIMEOUT:
                    _reap_killed_planner()
        except UPException as exc:
            return PlanResult(PlanStatus.ERROR, planning_time_s=time.perf_counter() - start,
                              message=f"unified-planning failed: {exc}")
        result = _result(problem, up_result)
    result.planning_time_s = time.perf_counter() - start
    return result


def _result(problem: PlanningProblem, up_result: PlanGenerationResult) -> PlanResult:
    out = "".join(m.message for m in up_result.log_messages or () if m.level is LogLevel.INFO)
    err = "".join(m.message for m in up_result.log_messages or () if m.level is LogLevel.ERROR)
    stats = fdlog.parse_search_log(out).stats()
    if done := _TRANSLATE_DONE.search(out):
        stats["translate_time_s"] = float(done.group(1))
    status = _STATUS.get(up_result.status, PlanStatus.ERROR)
    if status is PlanStatus.SOLVED:
        plan = _plan(up_result)
        # Computed from the plan: the optimal engine's "Plan cost" also counts an artificial goal action.
        cost = plan_cost(problem, plan) if problem.use_costs else len(plan)
        return PlanResult(status, plan=plan, planner_cost=cost, stats=stats)
    message = ""
    if status is PlanStatus.ERROR:
        tail = err.strip()[-_MESSAGE_TAIL:] or out.strip()[-_MESSAGE_TAIL:]
        message = f"unified-planning returned {up_result.status.name}: {tail}"
    return PlanResult(status, stats=stats, message=message)


def _plan(up_result: PlanGenerationResult) -> list[Action]:
    return [(step.action.name, *(str(arg.object()) for arg in step.actual_parameters))
            for step in up_result.plan.actions]


def _reap_killed_planner() -> None:
    """Reap the planner UP killed on timeout.

    UP sends SIGTERM to the planner's process group and drops its ``Popen`` without waiting; CPython keeps such
    objects in ``subprocess._active`` and reaps them only at the next ``Popen``. Reap now, so no zombie stays.
    """
    deadline = time.monotonic() + _REAP_WAIT_S
    while subprocess._active and time.monotonic() < deadline:  # type: ignore[attr-defined]
        subprocess._cleanup()  # type: ignore[attr-defined]
        if subprocess._active:  # type: ignore[attr-defined]
            time.sleep(0.01)
