"""Run Fast Downward's ``downward`` search binary on a SAS+ task, safely under a time limit.

The task, the plan and the process's output go through anonymous in-memory files (``memfd``; the planner writes
its plan to ``/proc/self/fd/N``), so concurrent calls never share a ``sas_plan``, no folder is ever created, and
nothing is left on disk whatever happens to either process. The planner runs in its own process group, is killed
with SIGKILL and reaped if it outlives its wall-clock limit, and gets SIGKILL from the kernel if the thread that
started it dies (``kill -9`` of the command included). Feeding the task never blocks: the planner reads it from
a file, so the deadline holds from the start. The process's own CPU time (user + system, from ``wait4``) is
reported with its result.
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
from elvira_pddl.lifetime import preexec_die_with_parent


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


def _anonymous_file(name: str) -> int:
    """A file descriptor of an unnamed file that vanishes with its last descriptor."""
    try:
        return os.memfd_create(f"elvira-fd-{name}", 0)
    except (AttributeError, OSError):
        with tempfile.TemporaryFile(prefix="elvira-fd-") as handle:
            return os.dup(handle.fileno())  # the file stays alive through the duplicate


def _read_all(fd: int) -> str:
    os.lseek(fd, 0, os.SEEK_SET)
    chunks = []
    while chunk := os.read(fd, 1 << 20):
        chunks.append(chunk)
    return b"".join(chunks).decode("utf-8", errors="replace")


def run_downward(sas: str, search: str, kill_after: float | None) -> DownwardRun:
    """Run ``downward --search <search>`` with ``sas`` on stdin; kill it after ``kill_after`` seconds."""
    start = time.perf_counter()
    fds = {name: _anonymous_file(name) for name in ("task", "plan", "stdout", "stderr")}
    try:
        data = sas.encode("utf-8")
        view = memoryview(data)
        while view:
            view = view[os.write(fds["task"], view):]
        os.lseek(fds["task"], 0, os.SEEK_SET)
        cmd = [downward_binary(), "--search", search, "--internal-plan-file", f"/proc/self/fd/{fds['plan']}"]
        proc = subprocess.Popen(cmd, cwd=tempfile.gettempdir(), stdin=fds["task"], stdout=fds["stdout"],
                                stderr=fds["stderr"], pass_fds=(fds["plan"],), process_group=0,
                                # one prctl call, resolved before any fork: no lock, no allocation, no import
                                preexec_fn=preexec_die_with_parent)  # noqa: PLW1509
        try:
            killed, cpu_s = _wait(proc, None if kill_after is None else start + kill_after)
        finally:
            if proc.returncode is None:
                _kill_group(proc)
                proc.wait()
        plan_text = _read_all(fds["plan"])
        plan = parse_plan(plan_text) if plan_text else None
        stdout, stderr = _read_all(fds["stdout"]), _read_all(fds["stderr"])
    finally:
        for fd in fds.values():
            os.close(fd)
    return DownwardRun(None if killed else proc.returncode, stdout, stderr, plan, killed, cpu_s)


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
