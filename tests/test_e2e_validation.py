"""End to end: plans from ``elvira-pddl plan --json`` validated independently against the full exported PDDL.

Every plan (flat and HPWA, rooms and groups hierarchies, window and whole refinement, fast and up engines) is
checked on the FULL flat problem (``export WORLD --goal ... --no-costs``: all places, all boxes, level 0) with
pyperplan's grounder and with tarski's progression (``tests/independent.py``, none of our code), plus a direct
simulation in world ids from the world JSON; the reported ``cost`` must be the sum of the lengths of the moves.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.generator import generate_world
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.tasks import format_atom
from elvira_pddl.world import save_world

if str(Path(__file__).parent) not in sys.path:  # pytest --import-mode=importlib leaves tests/ off sys.path
    sys.path.insert(0, str(Path(__file__).parent))
import independent as ind

ROOT = Path(__file__).resolve().parents[1]
#: (seed, rooms, boxes): seeds 101..105, 4-8 rooms, 2-6 boxes; about four places a room keeps them small
GENERATED = [(101, 4, 2), (102, 5, 3), (103, 6, 4), (104, 7, 5), (105, 8, 6)]
CONFIGS = {
    "flat": ["--method", "flat"],
    "rooms-window": ["--hierarchy", "rooms", "--refinement", "window"],
    "rooms-whole": ["--hierarchy", "rooms", "--refinement", "whole"],
    "groups-window": ["--hierarchy", "groups", "--refinement", "window", "--window", "1"],
    "groups-whole": ["--hierarchy", "groups", "--refinement", "whole"],
}


# --------------------------------------------------------------------------- helpers
def cli(*args: object):
    result = CliRunner().invoke(main, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result


def goal_args(goal) -> list[str]:
    return [x for atom in goal for x in ("--goal", format_atom(atom))]


def plan_json(world_file: Path, goal, *options: str) -> tuple[int, dict]:
    result = cli("plan", world_file, *goal_args(goal), "--json", *options)
    assert "Traceback" not in result.stderr
    return result.exit_code, json.loads(result.stdout)


def export_full(world_file: Path, goal, out: Path) -> tuple[str, str, dict[str, str]]:
    """The FULL flat, no-costs problem (all places and boxes, level 0) of a goal."""
    result = cli("export", world_file, *goal_args(goal), "--no-costs", "--out", out)
    assert result.exit_code == 0, result.stderr
    domain, problem, names = ind.read_export(out)
    assert ":action-costs" not in domain
    return domain, problem, names


def check_solved(world_json: dict, exported, out: dict, goal) -> None:
    """The independent checks of a solved ``--json`` result."""
    assert out["status"] == "solved", out["message"]
    domain, problem, names = exported
    steps = ind.plan_to_names(out["plan"], names)
    ind.validate_pyperplan(domain, problem, steps)
    ind.validate_tarski(domain, problem, steps)
    ind.simulate_world_plan(world_json, out["plan"], goal)
    assert out["cost"] == pytest.approx(ind.world_plan_length(world_json, out["plan"]), abs=1e-3)
    assert all(isinstance(step, list) and all(isinstance(x, str) for x in step) for step in out["plan"])


def check_levels(out: dict, method: str) -> None:
    assert out["method"] == method
    levels = out["levels"]
    assert levels, "no per-level record"
    for rec in levels:
        for key in ("level", "nodes", "boxes", "calls", "plan_length", "planning_time_s", "expanded", "cached",
                    "widened", "subproblems"):
            assert key in rec, key
    assert [r["level"] for r in levels] == sorted((r["level"] for r in levels), reverse=True)
    assert levels[-1]["level"] == 0
    assert levels[-1]["plan_length"] == len(out["plan"])


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """Per seed: world file, world JSON, two random tasks and the full export of each task's goal."""
    base = tmp_path_factory.mktemp("e2e")
    cases = {}
    for seed, rooms, boxes in GENERATED:
        world = generate_world(rooms, seed, 4 * rooms + 2, boxes)
        path = base / f"w{seed}.json"
        save_world(world, path)
        tasks = random_tasks(world, 2, np.random.default_rng(seed))
        exports = [export_full(path, t.goal, base / f"x{seed}-{i}") for i, t in enumerate(tasks)]
        cases[seed] = (path, json.loads(path.read_text()), tasks, exports)
    return cases


@pytest.fixture
def fast_cli(monkeypatch):
    """Skip unified-planning's in-process validation (slow: it re-evaluates the whole state per step) for the
    matrix below: every plan there is validated independently with pyperplan and tarski instead."""
    from elvira_pddl.domains import validate

    monkeypatch.setattr(validate, "validate_with_up", lambda problem, plan: None)


# --------------------------------------------------------------------------- the validators can fail
def test_independent_validators_reject_broken_plans(generated):
    path, world_json, tasks, exports = generated[103]
    goal = tasks[0].goal
    code, out = plan_json(path, goal, "--method", "flat")
    assert code == 0 and out["plan"]
    domain, problem, names = exports[0]
    plan = ind.plan_to_names(out["plan"], names)
    ind.validate_independently(domain, problem, plan)
    assert plan[0][0] == "move"
    start = plan[0][1]
    adjacent = {c["a"] for c in world_json["connections"] if c["b"] == start} | {
        c["b"] for c in world_json["connections"] if c["a"] == start}
    far = max(p["id"] for p in world_json["places"] if p["id"] not in adjacent and p["id"] != start)
    broken = {
        "truncated": plan[:-1],
        "first step dropped": plan[1:],
        "teleport": [("move", start, far)] + plan[1:],
        "unknown object": [("move", plan[0][1], "nowhere")] + plan[1:],
        "wrong arity": [("pick-up", "b1")] + plan,
    }
    for bad in broken.values():
        with pytest.raises(ind.PlanInvalid):
            ind.validate_pyperplan(domain, problem, bad)
        with pytest.raises(ind.PlanInvalid):
            ind.validate_tarski(domain, problem, bad)
        with pytest.raises(ind.PlanInvalid):
            ind.simulate_world_plan(world_json, [(s[0], *(names.get(x, x) for x in s[1:])) for s in bad], goal)


# --------------------------------------------------------------------------- the matrix
@pytest.mark.parametrize("seed", [g[0] for g in GENERATED])
def test_generated_worlds_all_methods_validate(generated, fast_cli, seed):
    path, world_json, tasks, exports = generated[seed]
    for task, exported in zip(tasks, exports):
        costs = {}
        for label, options in CONFIGS.items():
            code, out = plan_json(path, task.goal, *options)
            assert code == 0, (label, task.goal, out["message"])
            check_solved(world_json, exported, out, task.goal)
            check_levels(out, "flat" if label == "flat" else "hpwa")
            costs[label] = out["cost"]
        # HPWA may be worse than flat, but not absurdly
        for label, cost in costs.items():
            assert cost <= 4 * costs["flat"] + 25, (label, costs)


@pytest.mark.parametrize("seed", [101, 103, 105])
def test_pyperplan_solves_the_exported_problem(generated, seed):
    path, world_json, tasks, exports = generated[seed]
    for task, (domain, problem, names) in zip(tasks, exports):
        plan = ind.solve_pyperplan(domain, problem)
        assert plan is not None, task.goal
        ind.validate_tarski(domain, problem, plan)
        in_ids = [(s[0], *(names[x] for x in s[1:])) for s in plan]
        ind.simulate_world_plan(world_json, in_ids, task.goal)
        if seed == 101:  # small enough for breadth-first search: no valid plan can be shorter than its plan
            shortest = ind.solve_pyperplan(domain, problem, search="bfs")
            ind.validate_pyperplan(domain, problem, shortest)
            for options in (CONFIGS["flat"], CONFIGS["rooms-window"]):
                code, out = plan_json(path, task.goal, *options)
                assert code == 0 and len(out["plan"]) >= len(shortest)
                check_solved(world_json, (domain, problem, names), out, task.goal)


def test_groups_hierarchy_is_deeper_than_rooms_on_the_8_room_world(generated):
    from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy
    from elvira_pddl.world import load_world

    world = load_world(generated[105][0])
    assert rooms_hierarchy(world).depth == 3
    assert groups_hierarchy(world).depth == 4
    path, world_json, tasks, exports = generated[105]
    code, out = plan_json(path, tasks[0].goal, "--hierarchy", "groups")
    assert code == 0
    check_solved(world_json, exports[0], out, tasks[0].goal)
    assert [r["level"] for r in out["levels"]] == [2, 1, 0]


# --------------------------------------------------------------------------- hand-made goals
@pytest.fixture(scope="module")
def handmade(tmp_path_factory):
    """A 6-room world with the stack b1 (bottom) b2 b3 and the box b4 moved to another room."""
    base = tmp_path_factory.mktemp("hand")
    world = generate_world(6, 103, 26, 4)
    assert world.stacks() == [["b1", "b2", "b3"], ["b4"]]
    data = world.to_dict()
    stack_room = world.places[world.box_place("b1")].room
    robot_room = world.places[world.robot].room
    spots = sorted(p.id for p in world.places.values()
                   if p.room not in (stack_room, robot_room) and p.kind != "door")
    far = spots[-1]
    for box in data["boxes"]:
        if box["id"] == "b4":
            box["at"] = far
    path = base / "hand.json"
    path.write_text(json.dumps(data))
    other = sorted(p.id for p in world.places.values()
                   if p.room not in (stack_room, robot_room, world.places[far].room))
    goals = {
        "navigation": (("robot-at", far),),
        "buried-fetch": (("box-at", "b1", other[0]),),
        "stack-on-buried": (("on", "b4", "b1"),),
        "conjunction": (("box-at", "b2", world.robot), ("robot-at", other[-1])),
    }
    exports = {name: export_full(path, goal, base / name) for name, goal in goals.items()}
    return path, data, goals, exports


HAND_CONFIGS = ["flat", "rooms-window", "rooms-whole", "groups-window", "groups-whole"]


@pytest.mark.parametrize("goal_name", ["navigation", "buried-fetch", "stack-on-buried", "conjunction"])
def test_handmade_goals_validate(handmade, goal_name):
    """With unified-planning's in-process validation on (`--validate`): ``stats.validated`` is 1."""
    path, world_json, goals, exports = handmade
    goal = goals[goal_name]
    for label in HAND_CONFIGS:
        code, out = plan_json(path, goal, *CONFIGS[label], "--validate")
        assert code == 0, (label, out["message"])
        check_solved(world_json, exports[goal_name], out, goal)
        check_levels(out, "flat" if label == "flat" else "hpwa")
        assert out["stats"].get("validated") == 1.0
    if goal_name == "buried-fetch":  # b1 is under b2 and b3: both must come off first
        steps = [tuple(s[:3]) for s in out["plan"]]
        assert steps.index(("unstack", "b3", "b2")) < steps.index(("unstack", "b2", "b1"))


@pytest.mark.parametrize("options", [["--method", "flat"], ["--hierarchy", "rooms", "--refinement", "window"]],
                         ids=["flat", "hpwa-rooms-window"])
def test_up_engine_plans_validate(generated, fast_cli, options):
    path, world_json, tasks, exports = generated[101]
    task = next(t for t in tasks if t.goal[0][0] != "robot-at")
    code, out = plan_json(path, task.goal, "--engine", "up", *options)
    assert code == 0, out["message"]
    if "flat" in options:  # the reference path: unified-planning runs Fast Downward's translator
        assert "translate_time_s" in out["stats"]
    check_solved(world_json, exports[tasks.index(task)], out, task.goal)


def test_no_costs_and_optimal_search_plans_validate(handmade, fast_cli):
    path, world_json, goals, exports = handmade
    for options in (["--no-costs"], ["--search", "optimal", "--method", "flat"], ["--no-prune", "--window", "3"]):
        code, out = plan_json(path, goals["stack-on-buried"], *options)
        assert code == 0, (options, out["message"])
        check_solved(world_json, exports["stack-on-buried"], out, goals["stack-on-buried"])


def test_optimal_flat_is_no_worse_than_any_other_method(handmade, fast_cli):
    """A* with LM-cut on the full problem with action costs: nothing may beat its cost (metres + manipulations)."""
    path, world_json, goals, exports = handmade
    goal = goals["conjunction"]

    def metric(out):
        return round(out["cost"] * 100) + sum(1 for s in out["plan"] if s[0] != "move")

    code, best = plan_json(path, goal, "--method", "flat", "--search", "optimal")
    assert code == 0
    check_solved(world_json, exports["conjunction"], best, goal)
    for label in ("flat", "rooms-window", "groups-whole"):
        code, out = plan_json(path, goal, *CONFIGS[label])
        assert code == 0
        check_solved(world_json, exports["conjunction"], out, goal)
        # each move's cost is rounded to centimetres separately: allow that rounding
        assert metric(out) >= metric(best) - len(out["plan"]), label


# --------------------------------------------------------------------------- the real console script
def _console_script() -> str:
    candidate = Path(sys.executable).with_name("elvira-pddl")
    return str(candidate) if candidate.exists() else (shutil.which("elvira-pddl") or "elvira-pddl")


def test_console_script_subprocess_on_elvira_start(tmp_path):
    world_file = ROOT / "problems" / "elvira-start.json"
    tasks_file = ROOT / "problems" / "elvira-start-tasks.json"
    task = "t3-fetch-b1-to-r2-d1"
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    proc = subprocess.run([_console_script(), "plan", str(world_file), "--tasks", str(tasks_file), "--task", task,
                           "--hierarchy", "groups", "--json"], capture_output=True, text=True, timeout=120, env=env,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    out = json.loads(proc.stdout)
    goal = (("box-at", "b1", "r2-d1"),)
    exported = export_full(world_file, goal, tmp_path / "x")
    check_solved(json.loads(world_file.read_text()), exported, out, goal)
    check_levels(out, "hpwa")
