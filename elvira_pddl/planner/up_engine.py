"""The unified-planning engine: UP's one-shot Fast Downward planners on the boxnav UP model.

The reference path: PDDL written by UP, Fast Downward's Python driver and translator, then search. The planners
are up-fast-downward's ``fast-downward`` and ``fast-downward-opt`` with the translator's output kept in UP's
per-call temporary directory (``up_fd``), so calls in separate processes are independent; calls from threads
of one process run one at a time (see ``domains.up_env``).

Unified-planning does not hold its time limit (its translator runs on past it: minutes on a large task), so with a
limit every call runs in a child process in a process group of its own, which is killed, translator and search
included, when the limit (plus ``KILL_MARGIN_S``) has passed: the limit is hard. The children are forked from a
fork server (``up_forkserver``) that has imported unified-planning (``up_solve``); this module does not import it,
so making an engine and a limited call cost the caller nothing of unified-planning. Every process of a call ends
with the caller: the fork server with its caller, the child with the fork server, the planners with the child.
"""

from __future__ import annotations

import multiprocessing.process
import os
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from multiprocessing.connection import Connection

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.errors import UnknownSearch
from elvira_pddl.planner.base import PlanResult, PlanStatus
from elvira_pddl.planner.fast_engine import GREEDY, WASTAR
from elvira_pddl.planner.up_forkserver import forkserver

#: our search name -> UP engine name (see ``up_fd``) and its parameters
UP_PLANNERS: dict[str, tuple[str, dict[str, str]]] = {
    "wastar": ("elvira-fast-downward", {"fast_downward_search_config": WASTAR.format(limit="")}),
    "greedy": ("elvira-fast-downward", {"fast_downward_search_config": GREEDY.format(limit="")}),
    "lama-first": ("elvira-fast-downward", {}),
    "optimal": ("elvira-fast-downward-opt", {}),
}
#: how long after the limit a call's process group is killed if UP has not stopped by itself
KILL_MARGIN_S = 0.05


@dataclass
class UpEngine:
    """``Engine`` through unified-planning's one-shot Fast Downward planners (a name of ``UP_PLANNERS``)."""

    search: str = "wastar"
    name: str = "up"

    def __post_init__(self) -> None:
        if self.search not in UP_PLANNERS:
            raise UnknownSearch(self.search, tuple(UP_PLANNERS), where=" for the up engine")

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        """Plan for ``problem`` with UP; a fresh UP planner per call (UP keeps the running process on it), in a
        child process killed at the limit when there is one."""
        if timeout is None:
            return self._solve_here(problem, None)
        start = time.perf_counter()
        context = forkserver()
        receiver, sender = context.Pipe(duplex=False)
        deadline = time.monotonic() + timeout  # CLOCK_MONOTONIC: the same clock in the child
        child = context.Process(target=_child, args=(self, problem, deadline, sender), daemon=True)
        # Starting waits for the fork server, which may still be importing unified-planning: wait only up to
        # the limit; a child that starts later is stopped as soon as it has.
        starting = threading.Thread(target=child.start, daemon=True)
        starting.start()
        starting.join(timeout + KILL_MARGIN_S)
        if starting.is_alive():
            threading.Thread(target=_stop_when_started, args=(starting, child, sender, receiver), daemon=True).start()
            return PlanResult(PlanStatus.TIMEOUT, planning_time_s=time.perf_counter() - start,
                              message="time limit reached")
        sender.close()
        try:
            if receiver.poll(max(0.0, deadline + KILL_MARGIN_S - time.monotonic())):
                try:
                    result: PlanResult = receiver.recv()
                except EOFError:  # the child died without an answer
                    result = PlanResult(PlanStatus.ERROR, message="the unified-planning process died")
            else:
                result = PlanResult(PlanStatus.TIMEOUT, message="time limit reached")
        finally:
            receiver.close()
            _stop(child)
        result.planning_time_s = time.perf_counter() - start
        return result

    def _solve_here(self, problem: PlanningProblem, timeout: float | None) -> PlanResult:
        from elvira_pddl.planner.up_solve import solve_with_up

        planner_name, params = UP_PLANNERS[self.search]
        return solve_with_up(planner_name, params, problem, timeout)


def _stop_when_started(starting: threading.Thread, child: multiprocessing.process.BaseProcess,
                       sender: Connection, receiver: Connection) -> None:
    """A limited call's child that started after its limit: stopped with its group once it has started."""
    starting.join()
    sender.close()
    receiver.close()
    _stop(child)


def _stop(child: multiprocessing.process.BaseProcess) -> None:
    """Kill a limited call's child with its process group and reap it."""
    _kill_group(child.pid)
    child.kill()  # also when it had not made its group yet
    child.join()
    _kill_group(child.pid)  # a planner it started between the two


def _child(engine: UpEngine, problem: PlanningProblem, deadline: float, sender: Connection) -> None:
    """The body of a limited call: its own process group (killed whole at the limit), gone with the fork server
    (which ends with the caller)."""
    from elvira_pddl.lifetime import die_with_parent

    os.setpgid(0, 0)
    die_with_parent(os.getppid())
    _keep_planners_in_this_group()
    try:
        left = deadline - time.monotonic()
        if left <= 0:  # started late (the fork server was still loading): nothing to plan in
            result = PlanResult(PlanStatus.TIMEOUT, message="time limit reached")
        else:
            result = engine._solve_here(problem, left)
    except BaseException as exc:  # noqa: BLE001 - any failure is the caller's ERROR, not a lost call
        result = PlanResult(PlanStatus.ERROR, message=f"unified-planning failed: {type(exc).__name__}: {exc}")
    try:
        sender.send(result)
        sender.close()
    except OSError:  # the caller stopped waiting (a late start, or it is gone)
        pass


def _keep_planners_in_this_group() -> None:
    """In a limited call's child only: the planners UP starts (in sessions of their own, as it does) stay in the
    child's process group, so that killing the group at the limit stops them too. UP's own timeout signals that
    group with SIGTERM, which the child itself ignores (its planners, after exec, do not)."""
    from elvira_pddl.lifetime import preexec_die_with_parent

    signal.signal(signal.SIGTERM, lambda _signum, _frame: None)
    start = subprocess.Popen.__init__

    def in_this_group(self: subprocess.Popen, *args: object, **kwargs: object) -> None:
        kwargs.pop("start_new_session", None)
        kwargs.pop("process_group", None)
        kwargs["preexec_fn"] = preexec_die_with_parent  # and ends with this child, whatever kills it
        start(self, *args, **kwargs)  # type: ignore[call-overload]

    subprocess.Popen.__init__ = in_this_group  # type: ignore[method-assign]


def _kill_group(pid: int | None) -> None:
    if pid is None:
        return
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
