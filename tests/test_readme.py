"""The README's commands and file samples work as written (so the README cannot rot).

Every ``$ elvira-pddl ...`` line of the README's code blocks is run, block by block in order, from a scratch
folder that sees the repository's ``problems/``; so is the ``elvira-pddl`` command of the README's first line.
Commands that run long get a smaller budget (``CHEAPER``: same command, fewer runs or generations); a command
ending in ``> FILE`` has its stdout saved to FILE. The JSON
samples of the file formats are loaded by the loaders they document, and the task sample is planned on the world
sample with the hierarchy sample. Every plan a ``plan`` or ``pddl plan`` command prints is checked independently
(``independent.check_world_plan``; unified-planning's validator on the original PDDL files for ``pddl plan``).
"""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import independent as ind
import pytest

from elvira_pddl.hierarchy.builders import load_hierarchy
from elvira_pddl.tasks import load_tasks, parse_atom
from elvira_pddl.world import World, load_world

ROOT = Path(__file__).resolve().parents[1]
#: the shared data beside the repository (benchmark maps, Taskography problems), which some commands use
SHARED = ROOT.parent / "shared"
README = (ROOT / "README.md").read_text(encoding="utf-8")
#: the same commands with a smaller budget where the README's would take minutes
CHEAPER = {"--runs 60": "--runs 4", "--generations 30": "--generations 1"}
_FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.MULTILINE | re.DOTALL)


def _blocks(kind: str | None = None) -> list[str]:
    return [body for lang, body in _FENCE.findall(README) if kind is None or lang == kind]


def _command_blocks() -> list[list[str]]:
    """The ``$ elvira-pddl`` lines of each code block that has some, in README order."""
    result = []
    for body in _blocks():
        lines = [line[2:].strip() for line in body.splitlines() if line.startswith("$ elvira-pddl ")]
        if lines:
            result.append(lines)
    return result


def _first_line_command() -> str:
    first = next(line for line in README.splitlines() if "elvira-pddl plan" in line)
    return first.split("&&")[-1].strip().removeprefix(".venv/bin/")


def _argv(command: str, cwd: Path) -> list[str]:
    """A README command as it is run in ``cwd``."""
    for long, short in CHEAPER.items():
        command = command.replace(long, short)
    return shlex.split(command.replace("/tmp/", f"{cwd}/tmp/").replace("../shared/", f"{SHARED}/"))


def _option(argv: list[str], name: str) -> list[str]:
    return [argv[i + 1] for i, x in enumerate(argv[:-1]) if x == name]


def _check_printed_plan(command: str, run: subprocess.CompletedProcess[str], cwd: Path) -> None:
    """A successful ``plan`` or ``pddl plan`` command's plan solves its task (checked independently)."""
    argv = _argv(command, cwd)
    if argv[-2:-1] == [">"]:
        argv = argv[:-2]
    steps = [line[1:-1].split() for line in run.stdout.splitlines() if line.startswith("(")]
    if argv[1:3] == ["pddl", "plan"]:
        from elvira_pddl.pddl.validate import validate_pddl_plan

        validate_pddl_plan(cwd / argv[3], cwd / argv[4], steps)
        return
    if argv[1] != "plan":
        return
    world = load_world(cwd / argv[2])
    goal = [parse_atom(text, world) for text in _option(argv, "--goal")]
    for tasks, name in zip(_option(argv, "--tasks"), _option(argv, "--task")):
        goal += next(t.goal for t in load_tasks(cwd / tasks, world) if t.name == name)
    assert goal, command
    if "--json" in argv:
        out = json.loads(run.stdout)
        ind.check_world_plan(world, goal, out["plan"], cost=out["cost"])
    else:
        assert steps, run.stdout
        ind.check_world_plan(world, goal, steps)


def _run(command: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run one README command in ``cwd``; a trailing ``> FILE`` saves its stdout there, as a shell would."""
    argv = _argv(command, cwd)
    assert argv[0] == "elvira-pddl"
    target = None
    if len(argv) > 2 and argv[-2] == ">":
        argv, target = argv[:-2], argv[-1]
    executable = Path(sys.executable).with_name("elvira-pddl")
    run = subprocess.run([str(executable), *argv[1:]], cwd=cwd, capture_output=True, text=True, timeout=600,
                         check=False)
    if target is not None:
        (cwd / target).write_text(run.stdout, encoding="utf-8")
    return run


@pytest.fixture
def scratch(tmp_path: Path) -> Path:
    (tmp_path / "problems").symlink_to(ROOT / "problems")
    return tmp_path


def test_the_readme_has_commands_and_samples() -> None:
    assert len(_command_blocks()) >= 2
    assert len(_blocks("json")) >= 3


def test_first_line_command(scratch: Path) -> None:
    run = _run(_first_line_command(), scratch)
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("(")
    _check_printed_plan(_first_line_command(), run, scratch)


@pytest.mark.parametrize("index", range(len(_command_blocks())))
def test_command_block(scratch: Path, index: int) -> None:
    block = _command_blocks()[index]
    if any("../shared/" in command for command in block) and not SHARED.is_dir():
        pytest.skip(f"the shared data the block uses is absent ({SHARED})")
    for command in block:
        run = _run(command, scratch)
        assert run.returncode == 0, f"{command}: {run.stderr}"
        _check_printed_plan(command, run, scratch)


def test_file_samples_load_and_plan(tmp_path: Path) -> None:
    samples = {json.loads(body)["format"]: body for body in _blocks("json")}
    assert set(samples) >= {"elvira-world", "elvira-tasks", "elvira-hierarchy"}
    world = World.from_dict(json.loads(samples["elvira-world"]), "README world sample")
    for name, fmt in (("world.json", "elvira-world"), ("tasks.json", "elvira-tasks"),
                      ("hierarchy.json", "elvira-hierarchy")):
        (tmp_path / name).write_text(samples[fmt], encoding="utf-8")
    tasks = load_tasks(tmp_path / "tasks.json", world)
    hierarchy = load_hierarchy(world, tmp_path / "hierarchy.json")
    assert tasks and hierarchy.depth >= 2
    command = f"elvira-pddl plan world.json --tasks tasks.json --task {tasks[0].name} --hierarchy hierarchy.json"
    run = _run(command, tmp_path)
    assert run.returncode == 0, run.stderr
    _check_printed_plan(command, run, tmp_path)
