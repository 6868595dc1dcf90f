"""The commands that plan load neither networkx nor numpy (nor scipy, unified-planning, matplotlib, rich): world
loading and its campus checks, the hierarchy builders, HPWA, compilation, the plan check and the in-process
engine work on ``graphs.Graph``. Each command runs in a process of its own, as from the shell, which reports
the packages it ended up with. The plans the commands print are checked independently
(``independent.check_world_plan``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import independent as ind
import pytest

from elvira_pddl.campus import generate_campus
from elvira_pddl.hierarchy.builders import groups_hierarchy, save_hierarchy
from elvira_pddl.tasks import load_tasks
from elvira_pddl.world import load_world, save_world

ROOT = Path(__file__).resolve().parents[1]
END = ROOT / "problems" / "elvira-end.json"
TASKS = ROOT / "problems" / "elvira-end-tasks.json"
HEAVY = ("networkx", "numpy", "scipy", "unified_planning", "matplotlib", "rich")
SCRIPT = """\
import atexit, sys
def report():
    print("HEAVY", sorted({m.split(".")[0] for m in sys.modules} & set(%r)), file=sys.stderr)
atexit.register(report)
sys.argv = ["elvira-pddl", *%r]
from elvira_pddl.cli import main
sys.exit(main())
"""


def check_printed_plan(world_file: Path, task: str, out: str) -> None:
    """The plan a command printed (as text or as ``--json``) for ``task`` of TASKS, checked independently."""
    world = load_world(world_file)
    goal = next(t.goal for t in load_tasks(TASKS, world) if t.name == task)
    if out.lstrip().startswith("{"):
        ind.check_world_plan(world, goal, json.loads(out)["plan"], cost=json.loads(out)["cost"])
    else:
        ind.check_world_plan(world, goal, [line[1:-1].split() for line in out.splitlines()])


def run_command(args: list[str]) -> tuple[int, list[str], str]:
    """Exit code, heavy packages loaded, and stdout of one command in a fresh process."""
    run = subprocess.run([sys.executable, "-c", SCRIPT % (HEAVY, args)], capture_output=True, text=True,
                         timeout=120, check=False, cwd=ROOT)
    lines = [line for line in run.stderr.splitlines() if line.startswith("HEAVY ")]
    assert lines, run.stderr
    return run.returncode, json.loads(lines[-1][len("HEAVY "):].replace("'", '"')), run.stdout


@pytest.mark.parametrize("extra", [[], ["--hierarchy", "groups", "--json"], ["--method", "flat"],
                                   ["--engine", "fast"]])
def test_plan_loads_no_heavy_package(extra: list[str]) -> None:
    code, heavy, out = run_command(["plan", str(END), "--tasks", str(TASKS), "--task", "t4-stack-b12-on-b7",
                                    *extra])
    assert code == 0 and out.strip()
    assert heavy == []
    check_printed_plan(END, "t4-stack-b12-on-b7", out)


def test_plan_on_a_campus_with_the_site_hierarchy_and_a_hierarchy_file(tmp_path: Path) -> None:
    campus = tmp_path / "campus.json"
    save_world(generate_campus(2, 2, 4, seed=5, n_boxes=4), campus)
    goal = f"(robot-at {max(load_world(campus).places)})"
    code, heavy, out = run_command(["plan", str(campus), "--goal", goal, "--hierarchy", "site", "--json"])
    assert code == 0 and json.loads(out)["status"] == "solved"
    assert heavy == []
    world = load_world(campus)
    ind.check_world_plan(world, [("robot-at", max(world.places))], json.loads(out)["plan"],
                         cost=json.loads(out)["cost"])
    file = tmp_path / "groups.json"
    save_hierarchy(groups_hierarchy(load_world(END)), file)
    code, heavy, out = run_command(["plan", str(END), "--tasks", str(TASKS), "--task", "t6-stack-b28-on-b22",
                                    "--hierarchy", str(file)])
    assert code == 0 and out.strip()
    assert heavy == []
    check_printed_plan(END, "t6-stack-b28-on-b22", out)


def test_export_loads_no_heavy_package(tmp_path: Path) -> None:
    code, heavy, _ = run_command(["export", str(END), "--tasks", str(TASKS), "--task", "t4-stack-b12-on-b7",
                                  "--hierarchy", "groups", "--level", "1", "--out", str(tmp_path / "pddl")])
    assert code == 0 and (tmp_path / "pddl" / "problem.pddl").is_file()
    assert heavy == []


def test_the_check_sees_a_heavy_package() -> None:
    """The check itself can fail: a command that needs unified-planning (``--validate``) is reported with it."""
    code, heavy, _ = run_command(["plan", str(END), "--tasks", str(TASKS), "--task", "t4-stack-b12-on-b7",
                                  "--validate"])
    assert code == 0
    assert "unified_planning" in heavy
