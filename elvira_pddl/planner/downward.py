"""Run Fast Downward's ``downward`` search binary on a SAS+ task, safely under a time limit.

Every call runs in a fresh temporary directory (so concurrent calls never share a ``sas_plan``), in its own
process group, and is killed with SIGKILL and reaped if it outlives its wall-clock limit.
"""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from elvira_pddl.domains.problem import Action
from elvira_pddl.errors import PlannerFailure

PLAN_FILE = "sas_plan"


@dataclass
class DownwardRun:
    """The outcome of one ``downward`` process: exit code (None if we killed it), output and plan."""

    exit_code: int | None
    stdout: str
    stderr: str
    plan: list[Action] | None
    killed: bool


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
        proc = subprocess.Popen(cmd, cwd=workdir, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, process_group=0)
        killed = False
        try:
            try:
                stdout, stderr = proc.communicate(sas, timeout=kill_after)
            except subprocess.TimeoutExpired:
                killed = True
                _kill_group(proc)
                stdout, stderr = proc.communicate()
        finally:
            if proc.returncode is None:
                _kill_group(proc)
                proc.wait()
        plan_path = Path(workdir) / PLAN_FILE
        plan = parse_plan(plan_path.read_text()) if plan_path.exists() else None
    return DownwardRun(None if killed else proc.returncode, stdout, stderr, plan, killed)


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
