"""The unified-planning engine: UP's one-shot Fast Downward planners on the boxnav UP model.

The reference path: PDDL written by UP, Fast Downward's Python driver and translator, then search. The planners
are up-fast-downward's ``fast-downward`` and ``fast-downward-opt`` with the translator's output kept in UP's
per-call temporary directory (``up_fd``), so calls in separate processes are independent; calls from threads
of one process run one at a time (see ``domains.up_env``).

Unified-planning does not hold its time limit (its translator runs on past it: minutes on a large task), so with a
limit every call runs in a forked child process in a process group of its own, which is killed, translator and
search included, when the limit (plus ``KILL_MARGIN_S``) has passed: the limit is hard.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
import warnings
from dataclasses import dataclass
from multiprocessing.connection import Connection

from unified_planning.engines import PlanGenerationResultStatus as UpStatus
from unified_planning.engines.results import LogLevel, PlanGenerationResult
from unified_planning.exceptions import UPException
from unified_planning.shortcuts import OneshotPlanner

from elvira_pddl.domains.boxnav import build_up_problem
from elvira_pddl.domains.problem import Action, PlanningProblem
from elvira_pddl.domains.semantics import plan_cost
from elvira_pddl.domains.up_env import UP_LOCK, quiet_environment
from elvira_pddl.errors import UsageError
from elvira_pddl.planner import fdlog
from elvira_pddl.planner.base import PlanResult, PlanStatus
from elvira_pddl.planner.fast_engine import GREEDY, WASTAR
from elvira_pddl.planner.up_fd import register_engines
from elvira_pddl.planner.up_forkserver import forkserver

#: our search name -> UP engine name (see ``up_fd``) and its parameters
UP_PLANNERS: dict[str, tuple[str, dict[str, str]]] = {
    "wastar": ("elvira-fast-downward", {"fast_downward_search_config": WASTAR.format(limit="")}),
    "greedy": ("elvira-fast-downward", {"fast_downward_search_config": GREEDY.format(limit="")}),
    "lama-first": ("elvira-fast-downward", {}),
    "optimal": ("elvira-fast-downward-opt", {}),
}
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
#: how long after the limit a call's process group is killed if UP has not stopped by itself
KILL_MARGIN_S = 0.05


@dataclass
class UpEngine:
    """``Engine`` through unified-planning's one-shot Fast Downward planners (a name of ``UP_PLANNERS``)."""

    search: str = "wastar"
    name: str = "up"

    def __post_init__(self) -> None:
        if self.search not in UP_PLANNERS:
            raise UsageError(f"unknown search {self.search!r} for the up engine: use {', '.join(UP_PLANNERS)}")

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        """Plan for ``problem`` with UP; a fresh UP planner per call (UP keeps the running process on it), in a
        child process killed at the limit when there is one."""
        if timeout is None:
            return self._solve_here(problem, None)
        start = time.perf_counter()
        context = forkserver()
        receiver, sender = context.Pipe(duplex=False)
        child = context.Process(target=_child, args=(self, problem, timeout, sender), daemon=True)
        child.start()
        sender.close()
        try:
            if receiver.poll(max(0.0, timeout + KILL_MARGIN_S - (time.perf_counter() - start))):
                try:
                    result: PlanResult = receiver.recv()
                except EOFError:  # the child died without an answer
                    result = PlanResult(PlanStatus.ERROR, message="the unified-planning process died")
            else:
                result = PlanResult(PlanStatus.TIMEOUT, message="time limit reached")
        finally:
            receiver.close()
            _kill_group(child.pid)
            child.kill()  # also when it had not made its group yet
            child.join()
            _kill_group(child.pid)  # a planner it started between the two
        result.planning_time_s = time.perf_counter() - start
        return result

    def _solve_here(self, problem: PlanningProblem, timeout: float | None) -> PlanResult:
        start = time.perf_counter()
        with UP_LOCK:
            quiet_environment()
            register_engines()
            model = build_up_problem(problem)
            try:
                # a timed-out planner's Popen, pipes and all, is dropped by UP unwaited: reaped here, unwarned
                engine_name, params = UP_PLANNERS[self.search]
                with warnings.catch_warnings(), OneshotPlanner(name=engine_name, params=params) as planner:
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


def _child(engine: UpEngine, problem: PlanningProblem, timeout: float, sender: Connection) -> None:
    """The body of a limited call: its own process group (killed whole at the limit), gone with the fork server
    (which ends with the caller)."""
    from elvira_pddl.lifetime import die_with_parent

    os.setpgid(0, 0)
    die_with_parent(os.getppid())
    _keep_planners_in_this_group()
    try:
        result = engine._solve_here(problem, timeout)
    except BaseException as exc:  # noqa: BLE001 - any failure is the caller's ERROR, not a lost call
        result = PlanResult(PlanStatus.ERROR, message=f"unified-planning failed: {type(exc).__name__}: {exc}")
    sender.send(result)
    sender.close()


def _keep_planners_in_this_group() -> None:
    """In a limited call's child only: the planners UP starts (in sessions of their own, as it does) stay in the
    child's process group, so that killing the group at the limit stops them too. UP's own timeout signals that
    group with SIGTERM, which the child itself ignores (its planners, after exec, do not)."""
    signal.signal(signal.SIGTERM, lambda _signum, _frame: None)
    start = subprocess.Popen.__init__

    def in_this_group(self: subprocess.Popen, *args: object, **kwargs: object) -> None:
        kwargs.pop("start_new_session", None)
        kwargs.pop("process_group", None)
        start(self, *args, **kwargs)  # type: ignore[call-overload]

    subprocess.Popen.__init__ = in_this_group  # type: ignore[method-assign]


def _kill_group(pid: int | None) -> None:
    if pid is None:
        return
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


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
