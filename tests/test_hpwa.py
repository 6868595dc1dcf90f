"""HPWA never fails on a solvable task, even when the abstract plan misleads; records, cache, refinements.

Plans are validated independently (pyperplan and tarski on the full, no-costs export; a direct simulation in
world ids from the world JSON), never only with our own simulator.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.generator import generate_world
from elvira_pddl.hierarchy.builders import groups_hierarchy, resolve_hierarchy, rooms_hierarchy
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.methods import plan_task
from elvira_pddl.optimize.fitness import planning_seconds
from elvira_pddl.planner.base import PlanStatus
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.tasks import format_atom
from elvira_pddl.world import World

if str(Path(__file__).parent) not in sys.path:  # pytest --import-mode=importlib leaves tests/ off sys.path
    sys.path.insert(0, str(Path(__file__).parent))
import independent as ind

FAST = get_engine("fast", "lama-first")


# --------------------------------------------------------------------------- hand-made worlds
def world_dict(places, connections, boxes, robot, name="hand") -> dict:
    return {
        "format": "elvira-world", "name": name, "robot": robot,
        "places": [{"id": i, "x": x, "y": y, "room": r, "kind": k} for i, x, y, r, k in places],
        "connections": [{"a": a, "b": b, "length": length} for a, b, length in connections],
        "boxes": boxes,
    }


def detour_world() -> dict:
    """(a) The only A-B crossing is a long detour inside B; the short way goes through corridor C."""
    places = [
        ("a-c", 0, 0, "A", "room-centre"), ("a-d", 2, 0, "A", "door"), ("a-s", 0, -2, "A", "door"),
        ("b-d", 3, 0, "B", "door"), ("b-x1", 3, 8, "B", "place"), ("b-x2", 6, 8, "B", "place"),
        ("b-c", 6, 0, "B", "room-centre"), ("b-s", 6, -2, "B", "door"),
        ("c-1", 0, -3, "C", "door"), ("c-c", 3, -3, "C", "room-centre"), ("c-2", 6, -3, "C", "door"),
    ]
    connections = [
        ("a-c", "a-d", 2), ("a-c", "a-s", 2), ("a-d", "b-d", 1), ("b-d", "b-x1", 8), ("b-x1", "b-x2", 3),
        ("b-x2", "b-c", 8), ("b-c", "b-s", 2), ("a-s", "c-1", 1), ("c-1", "c-c", 3), ("c-c", "c-2", 3),
        ("c-2", "b-s", 1),
    ]
    return world_dict(places, connections, [{"id": "bx", "colour": "red", "at": "b-c"}], "a-c", "detour")


def dead_end_door_world() -> dict:
    """(a') The A-B door leads into a part of B that reaches B's centre only through corridor C."""
    places = [
        ("a-c", 0, 0, "A", "room-centre"), ("a-d", 2, 0, "A", "door"),
        ("b-d", 3, 0, "B", "door"), ("b-c", 6, 0, "B", "room-centre"), ("b-s", 6, -2, "B", "door"),
        ("c-1", 3, -2, "C", "door"), ("c-2", 5, -2, "C", "room-centre"),
    ]
    connections = [("a-c", "a-d", 2), ("a-d", "b-d", 1), ("b-d", "c-1", 2), ("c-1", "c-2", 2), ("c-2", "b-s", 1),
                   ("b-s", "b-c", 2)]
    return world_dict(places, connections, [{"id": "bx", "colour": "red", "at": "b-c"}], "a-c", "dead-end")


def split_room_world() -> dict:
    """(b) Room A's two places are joined only through room B's place."""
    places = [("a1", 0, 0, "A", "room-centre"), ("a2", 4, 0, "A", "place"), ("bm", 2, 2, "B", "room-centre")]
    connections = [("a1", "bm", 3), ("bm", "a2", 3)]
    return world_dict(places, connections, [{"id": "bx", "colour": "red", "at": "a2"}], "a1", "split")


def stacks_world(disconnected: bool = False) -> dict:
    """Rooms A - B - C in a line; b1 (bottom) b2 b3 stacked in C, b4 in A, b5 in B; D is cut off when asked."""
    places = [
        ("a-c", 0, 0, "A", "room-centre"), ("a-d", 2, 0, "A", "door"), ("a-p", 0, 2, "A", "place"),
        ("b-d1", 3, 0, "B", "door"), ("b-c", 5, 0, "B", "room-centre"), ("b-d2", 7, 0, "B", "door"),
        ("c-d", 8, 0, "C", "door"), ("c-c", 10, 0, "C", "room-centre"), ("c-p", 10, 2, "C", "place"),
    ]
    connections = [("a-c", "a-d", 2), ("a-c", "a-p", 2), ("a-d", "b-d1", 1), ("b-d1", "b-c", 2), ("b-c", "b-d2", 2),
                   ("b-d2", "c-d", 1), ("c-d", "c-c", 2), ("c-c", "c-p", 2)]
    boxes = [{"id": "b1", "colour": "red", "at": "c-p"}, {"id": "b2", "colour": "green", "on": "b1"},
             {"id": "b3", "colour": "red", "on": "b2"}, {"id": "b4", "colour": "green", "at": "a-p"},
             {"id": "b5", "colour": "red", "at": "b-c"}]
    if disconnected:
        places += [("d-c", 20, 20, "D", "room-centre"), ("d-p", 22, 20, "D", "place")]
        connections += [("d-c", "d-p", 2)]
        boxes += [{"id": "b6", "colour": "red", "at": "d-p"}]
    return world_dict(places, connections, boxes, "a-c", "stacks")


# --------------------------------------------------------------------------- helpers
_EXPORTS: dict[tuple[str, tuple], tuple[str, str, dict]] = {}


def full_export(data: dict, goal, tmp_path: Path) -> tuple[str, str, dict]:
    """The FULL flat, no-costs export (``elvira-pddl export WORLD --goal ... --no-costs``), once per world and goal."""
    key = (json.dumps(data, sort_keys=True), tuple(goal))
    if key not in _EXPORTS:
        _EXPORTS[key] = _export(data, goal, tmp_path)
    return _EXPORTS[key]


def _export(data: dict, goal, tmp_path: Path) -> tuple[str, str, dict]:
    world_file = tmp_path / f"{data['name']}.json"
    world_file.write_text(json.dumps(data))
    out = tmp_path / f"export-{abs(hash(tuple(goal)))}"
    args = ["export", str(world_file), *[x for a in goal for x in ("--goal", format_atom(a))], "--no-costs",
            "--out", str(out)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.stderr
    return ind.read_export(out)


def check_valid(data: dict, goal, result, tmp_path: Path) -> None:
    assert result.status is PlanStatus.SOLVED, result.message
    domain, problem, names = full_export(data, goal, tmp_path)
    steps = ind.plan_to_names(result.plan, names)
    ind.validate_pyperplan(domain, problem, steps)
    ind.validate_tarski(domain, problem, steps)
    ind.simulate_world_plan(data, result.plan, goal)
    assert result.cost == pytest.approx(ind.world_plan_length(data, result.plan), abs=1e-6)


def check_records(result, hierarchy) -> None:
    levels = result.levels
    assert [r.level for r in levels] == list(range(hierarchy.top - 1, -1, -1))
    for rec in levels:
        assert len(rec.subproblems) == rec.calls
        assert 0 <= rec.cached <= rec.calls
        assert rec.boxes >= 0 and rec.nodes >= 0
        if rec.calls:
            assert 1 <= rec.nodes <= hierarchy.levels[rec.level].graph.number_of_nodes()
    assert levels[-1].plan_length == len(result.plan)
    assert result.stats["calls"] == sum(r.calls for r in levels)


def hpwa(world, goal, hierarchy=None, **options):
    h = hierarchy or rooms_hierarchy(world)
    return plan_task(world, goal, FAST, h, "hpwa", timeout=60, **options), h


BOTH = pytest.mark.parametrize("refinement", ["window", "whole"])


# --------------------------------------------------------------------------- misleading abstractions
@BOTH
def test_a_detour_door(refinement, tmp_path):
    data = detour_world()
    world = World.from_dict(data)
    for goal in [(("robot-at", "b-c"),), (("box-at", "bx", "a-c"),), (("robot-at", "b-x1"), ("box-at", "bx", "a-s"))]:
        result, h = hpwa(world, goal, refinement=refinement)
        check_valid(data, goal, result, tmp_path)
        check_records(result, h)
        best = plan_task(world, goal, get_engine("fast", "optimal"), None, "flat")
        check_valid(data, goal, best, tmp_path)
        assert result.cost >= best.cost - 0.05  # nothing beats the optimum; HPWA may pay the detour


@BOTH
def test_a_dead_end_door_needs_widening(refinement, tmp_path):
    data = dead_end_door_world()
    world = World.from_dict(data)
    for goal in [(("robot-at", "b-c"),), (("box-at", "bx", "a-c"),)]:
        result, h = hpwa(world, goal, refinement=refinement)
        check_valid(data, goal, result, tmp_path)
        check_records(result, h)
        assert result.levels[-1].widened > 0


@BOTH
def test_b_room_connected_only_through_another_room(refinement, tmp_path):
    data = split_room_world()
    world = World.from_dict(data)
    for goal in [(("robot-at", "a2"),), (("box-at", "bx", "a1"),)]:
        result, h = hpwa(world, goal, refinement=refinement)
        check_valid(data, goal, result, tmp_path)
        check_records(result, h)
        ground = result.levels[-1]
        assert ground.level == 0 and ground.widened > 0
        assert any(sub.widened for sub in ground.subproblems)
        assert any(sub.status != "solved" for sub in ground.subproblems)  # the restricted try failed
        assert ("move", "a1", "bm") in result.plan


@BOTH
def test_c_fetch_a_box_buried_under_two(refinement, tmp_path):
    data = stacks_world()
    world = World.from_dict(data)
    goal = (("box-at", "b1", "a-p"),)
    result, h = hpwa(world, goal, refinement=refinement)
    check_valid(data, goal, result, tmp_path)
    check_records(result, h)
    steps = [s[:3] for s in result.plan]
    assert steps.index(("unstack", "b3", "b2")) < steps.index(("unstack", "b2", "b1"))


@BOTH
def test_d_stack_onto_a_buried_box(refinement, tmp_path):
    data = stacks_world()
    world = World.from_dict(data)
    for goal in [(("on", "b4", "b1"),), (("on", "b5", "b2"),), (("on", "b1", "b4"),)]:
        result, h = hpwa(world, goal, refinement=refinement)
        check_valid(data, goal, result, tmp_path)
        check_records(result, h)


def test_d_groups_hierarchy_and_window_sizes(tmp_path):
    data = stacks_world()
    world = World.from_dict(data)
    goal = (("on", "b4", "b1"), ("robot-at", "b-c"))
    for window in (1, 2, 5):
        result, h = hpwa(world, goal, groups_hierarchy(world, size=2), window=window)
        assert h.depth >= 4
        check_valid(data, goal, result, tmp_path)
        check_records(result, h)


@BOTH
def test_e_goals_already_satisfied(refinement, tmp_path):
    data = stacks_world()
    world = World.from_dict(data)
    for goal in [(("on", "b2", "b1"),), (("box-at", "b3", "c-p"), ("robot-at", "a-c")), (("hand-empty",),),
                 (("clear", "b3"), ("on-floor", "b4"))]:
        result, h = hpwa(world, goal, refinement=refinement)
        assert result.status is PlanStatus.SOLVED
        assert result.plan == [] and result.cost == 0
        check_valid(data, goal, result, tmp_path)  # the empty plan: the goal holds in the initial state
        assert sum(r.calls for r in result.levels) == 0
        check_records(result, h)


@pytest.mark.parametrize("goal", [(("robot-at", "d-c"),), (("box-at", "b6", "a-c"),), (("box-at", "b1", "d-p"),),
                                  (("on", "b1", "b2"), ("on", "b2", "b1"))],
                         ids=["goto-cut-off", "fetch-from-cut-off", "fetch-to-cut-off", "stack-cycle"])
@BOTH
def test_f_truly_unsolvable(goal, refinement):
    world = World.from_dict(stacks_world(disconnected=True))
    result, _ = hpwa(world, goal, refinement=refinement)
    assert result.status is PlanStatus.UNSOLVABLE, result.message
    assert result.plan == []
    # the level where planning failed says so; the levels above it were solved
    *above, failed = result.levels
    assert failed.status == "unsolvable" and failed.subproblems[-1].status == "unsolvable"
    assert all(rec.status in ("solved", "widened") for rec in above)


def test_f_unsolvable_cli_exit_code(tmp_path):
    world_file = tmp_path / "cut.json"
    world_file.write_text(json.dumps(stacks_world(disconnected=True)))
    for options in ([], ["--method", "flat"], ["--hierarchy", "groups", "--refinement", "whole"]):
        result = CliRunner().invoke(main, ["plan", str(world_file), "--goal", "(robot-at d-c)", *options])
        assert result.exit_code == 1, (options, result.stderr)
        assert result.stdout == ""
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("elvira-pddl:") and "Traceback" not in result.stderr
        result = CliRunner().invoke(main, ["plan", str(world_file), "--goal", "(robot-at d-c)", "--json", *options])
        assert result.exit_code == 1
        assert json.loads(result.stdout)["status"] == "unsolvable"


# --------------------------------------------------------------------------- the subproblem cache
def test_cache_hits_on_the_second_run_and_same_plan(tmp_path):
    data = stacks_world()
    world = World.from_dict(data)
    goal = (("on", "b4", "b1"),)
    cache = SubproblemCache()
    first, h = hpwa(world, goal, cache=cache)
    assert first.solved and cache.hits == 0 and len(cache) > 0
    calls = first.stats["calls"]
    second, _ = hpwa(world, goal, h, cache=cache)
    assert second.solved and second.plan == first.plan
    assert cache.hits == calls  # every subproblem of the second run came from the cache
    assert second.stats["cached"] == calls
    assert sum(r.cached for r in second.levels) == calls
    assert second.stats["expanded"] == 0
    check_valid(data, goal, second, tmp_path)
    # planning time counts the cached subproblems at the CPU time they took when first solved
    assert first.cpu_time_s is not None and second.cpu_time_s is not None
    assert second.stats["cached_cpu_s"] > 0 and first.stats["cached_cpu_s"] == 0
    assert second.cpu_time_s < first.cpu_time_s
    assert planning_seconds(second) >= second.stats["cached_cpu_s"] > 0.5 * (first.cpu_time_s - second.cpu_time_s)


def test_cache_is_cleared_when_the_world_version_changes():
    world = World.from_dict(stacks_world())
    goal = (("box-at", "b1", "a-p"),)
    cache = SubproblemCache()
    first, _ = hpwa(world, goal, cache=cache)
    changed = world.with_changes()  # same content, version + 1
    assert changed.version == world.version + 1
    hits = cache.hits
    again, _ = hpwa(changed, goal, rooms_hierarchy(changed), cache=cache)
    assert again.solved and again.plan == first.plan
    ind.check_world_plan(changed, goal, again.plan, cost=again.cost, tarski=True)
    assert cache.hits == hits and again.stats["cached"] == 0
    assert cache.world_version == changed.version
    # a real change: the robot elsewhere; nothing from before may be reused
    moved = changed.with_changes(robot="c-c")
    third, _ = hpwa(moved, goal, rooms_hierarchy(moved), cache=cache)
    assert third.solved and third.stats["cached"] == 0
    ind.check_world_plan(moved, goal, third.plan, cost=third.cost, tarski=True)
    assert ("move", "a-c", "a-d") not in third.plan


def test_cache_is_not_shared_between_searches():
    world = generate_world(5, 103, 22, 3)
    h = rooms_hierarchy(world)
    goal = (("box-at", "b1", "r3-c"),)
    optimal = get_engine("fast", "optimal")
    fresh = plan_task(world, goal, optimal, h, "hpwa", validate=False)
    cache = SubproblemCache()
    plan_task(world, goal, FAST, h, "hpwa", validate=False, cache=cache)
    shared = plan_task(world, goal, optimal, h, "hpwa", validate=False, cache=cache)
    assert shared.cost == pytest.approx(fresh.cost)
    for result in (fresh, shared):
        assert result.solved, result.message
        ind.check_world_plan(world, goal, result.plan, cost=result.cost, tarski=True)


# --------------------------------------------------------------------------- the chunk goal keeps the task's targets
def test_window_refinement_puts_a_fetched_box_down_once(tmp_path):
    data = stacks_world()
    world = World.from_dict(data)
    goal = (("box-at", "b4", "c-p"),)
    result, _ = hpwa(world, goal, refinement="window")
    check_valid(data, goal, result, tmp_path)
    put_downs = [s for s in result.plan if s[0] == "put-down" and s[1] == "b4"]
    assert put_downs == [("put-down", "b4", "c-p")]


# --------------------------------------------------------------------------- generated worlds
@pytest.mark.parametrize("seed,rooms,boxes", [(101, 4, 2), (102, 5, 3), (103, 6, 4), (104, 7, 5), (105, 8, 6)])
def test_both_refinements_valid_on_generated_worlds(seed, rooms, boxes, tmp_path):
    world = generate_world(rooms, seed, 4 * rooms + 2, boxes)
    data = world.to_dict()
    tasks = random_tasks(world, 2, np.random.default_rng(seed + 1000))
    for task in tasks:
        flat = plan_task(world, task.goal, FAST, None, "flat", validate=False)
        check_valid(data, task.goal, flat, tmp_path)
        for name, refinement, window in (("rooms", "window", 1), ("rooms", "whole", 2), ("groups", "window", 3)):
            h = resolve_hierarchy(world, name)
            result = plan_task(world, task.goal, FAST, h, "hpwa", validate=False, refinement=refinement,
                               window=window)
            check_valid(data, task.goal, result, tmp_path)
            check_records(result, h)
            assert result.cost <= 4 * flat.cost + 25, (name, refinement, result.cost, flat.cost)


def test_room_named_like_a_box():
    data = world_dict([("p1", 0, 0, "b1", "room-centre"), ("p2", 2, 0, "b1", "door"), ("p3", 3, 0, "rb", "door"),
                       ("p4", 5, 0, "rb", "room-centre")],
                      [("p1", "p2", 2), ("p2", "p3", 1), ("p3", "p4", 2)],
                      [{"id": "b1", "at": "p4"}, {"id": "b2", "at": "p1"}], "p1")
    world = World.from_dict(data)
    result, _ = hpwa(world, (("box-at", "b1", "p1"),))
    assert result.solved
    ind.check_world_plan(world, (("box-at", "b1", "p1"),), result.plan, cost=result.cost, tarski=True)
