"""Run Fast Downward's ``downward`` search binary on a SAS+ task, safely under a time limit.

Every call runs in a fresh temporary directory (so concurrent calls never share a ``sas_plan``), in its own
process group, and is killed with SIGKILL and reaped if it outlives its wall-clock limit. The process's own CPU time
(user + system, from ``wait4``) is reported with its result.
"""

from __future__ import annotations

import importlib.util
import os
import select
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from elvira_pddl.domains.problem import Action
from elvira_pddl.errors import PlannerFailure

PLAN_FILE = "sas_plan"


@dataclass
class DownwardRun:
    """The outcome of one ``downward`` process: exit code (None if we killed it), output, plan, CPU seconds."""

    exit_code: int | None
    stdout: str
    stderr: str
    plan: list[Action] | None
    killed: bool
    cpu_s: float | None = None


@cache
def downward_binary() -> str:
    """Path of the ``downward`` binary shipped with up-fast-downward (PlannerFailure if it is missing)."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlannerFailure("up-fast-downward is not installed")
    binary = Path(spec.submodule_search_locations[0]) / "downward" / "builds" / "release" / "bin" / "downward"
    if not os.access(binary, os.X_OK):
        raise PlannerFailure(f"Fast Downward's search binary is missing: {binary}")
    return str(binary)


def parse_plan(text: str) -> list[Action]:
    """Actions of a ``sas_plan`` file (``(move a b)`` lines; ``;`` comment lines skipped)."""
    return [tuple(line.strip()[1:-1].split()) for line in text.splitlines() if line.startswith("(")]


def run_downward(sas: str, search: str, kill_after: float | None) -> DownwardRun:
    """Run ``downward --search <search>`` with ``sas`` on stdin; kill it after ``kill_after`` seconds."""
    with tempfile.TemporaryDirectory(prefix="elvira-fd-") as workdir:
        cmd = [downward_binary(), "--search", search, "--internal-plan-file", PLAN_FILE]
        out_path, err_path = Path(workdir) / "stdout", Path(workdir) / "stderr"
        with open(out_path, "w") as out, open(err_path, "w") as err:
            proc = subprocess.Popen(cmd, cwd=workdir, stdin=subprocess.PIPE, stdout=out, stderr=err, text=True,
                                    process_group=0)
        start = time.perf_counter()
        try:
            _feed(proc, sas)
            killed, cpu_s = _wait(proc, None if kill_after is None else start + kill_after)
        finally:
            if proc.returncode is None:
                _kill_group(proc)
                proc.wait()
        plan_path = Path(workdir) / PLAN_FILE
        plan = parse_plan(plan_path.read_text()) if plan_path.exists() else None
        stdout, stderr = out_path.read_text(), err_path.read_text()
    return DownwardRun(None if killed else proc.returncode, stdout, stderr, plan, killed, cpu_s)


def _feed(proc: subprocess.Popen, text: str) -> None:
    """Write the task to the planner's stdin and close it (a planner that died early is not an error here)."""
    assert proc.stdin is not None
    try:
        proc.stdin.write(text)
        proc.stdin.close()
    except BrokenPipeError:
        pass


def _wait(proc: subprocess.Popen, deadline: float | None) -> tuple[bool, float | None]:
    """Wait for ``proc`` until ``deadline`` (then kill its group); (killed, CPU seconds of the process).

    The process is reaped with ``wait4`` so that its own user + system time is known: unlike wall time, it
    hardly depends on what else the machine runs. Where a pidfd cannot be had (not Linux, or a kernel before
    5.3) the process is waited for as usual and the CPU time is None.
    """
    try:
        fd = os.pidfd_open(proc.pid)
    except (AttributeError, OSError):
        return _wait_plain(proc, deadline), None
    killed = False
    try:
        poller = select.poll()
        poller.register(fd, select.POLLIN)
        timeout_ms = None if deadline is None else max(0, int((deadline - time.perf_counter()) * 1000))
        if not poller.poll(timeout_ms):
            killed = True
            _kill_group(proc)
    finally:
        os.close(fd)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return killed, usage.ru_utime + usage.ru_stime


def _wait_plain(proc: subprocess.Popen, deadline: float | None) -> bool:
    """Wait for ``proc`` until ``deadline``, then kill its group; whether it was killed."""
    try:
        proc.wait(None if deadline is None else max(0.0, deadline - time.perf_counter()))
        return False
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        proc.wait()
        return True


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
