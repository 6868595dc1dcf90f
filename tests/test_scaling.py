"""The parts rewritten to scale: pair distances, plan checks on the plan's scope, the groups builder, parsing."""

from __future__ import annotations

import itertools
import json
from dataclasses import replace
from pathlib import Path

import independent as ind
import networkx as nx
import numpy as np
import pytest

from elvira_pddl.campus import generate_campus
from elvira_pddl.domains.compile import compile_ground
from elvira_pddl.domains.semantics import InvalidPlan, simulate
from elvira_pddl.domains.validate import validate_with_up
from elvira_pddl.generator import generate_world
from elvira_pddl.graphs import is_connected, to_networkx
from elvira_pddl.hierarchy.builders import group_nodes, rooms_hierarchy, site_hierarchy
from elvira_pddl.hierarchy.distances import pair_distances
from elvira_pddl.methods import plan_task
from elvira_pddl.plans.check import check_ground_plan, scope_problem
from elvira_pddl.plans.records import PlanMethod
from elvira_pddl.searches import make_engine
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.world import World, load_world

WORLD = generate_world(8, seed=3, n_boxes=8)
ENGINE = make_engine("fast")


def test_pair_distances_are_shortest_paths() -> None:
    world = generate_campus(2, 2, 5, seed=2)
    rng = np.random.default_rng(0)
    ids = sorted(world.places)
    pairs = [(ids[int(i)], ids[int(j)]) for i, j in rng.integers(len(ids), size=(40, 2))]
    dist = pair_distances(world, pairs)
    ground = to_networkx(world.graph())
    for a, b in pairs:
        expected = nx.shortest_path_length(ground, a, b, weight="length")
        assert dist[(a, b)] == pytest.approx(expected) and dist[(b, a)] == dist[(a, b)]


def test_pair_distances_of_an_unreachable_place_are_infinite() -> None:
    data = WORLD.to_dict()
    data["places"].append({"id": "island", "x": 99, "y": 99, "room": "r9"})
    world = World.from_dict(data)
    assert pair_distances(world, [(world.robot, "island")])[(world.robot, "island")] == float("inf")


def test_abstract_lengths_of_the_site_hierarchy_are_ground_distances() -> None:
    world = generate_campus(2, 2, 4, seed=4)
    h = site_hierarchy(world)
    ground = to_networkx(world.graph())
    for level in h.levels[1:]:
        for a, b, data in level.graph.edges.data():
            ra, rb = level.representative[a], level.representative[b]
            assert data["length"] == pytest.approx(nx.shortest_path_length(ground, ra, rb, weight="length"))


def _mutations(plan: list[tuple[str, ...]]) -> list[list[tuple[str, ...]]]:
    """Variants of a valid plan: each step dropped, neighbouring steps swapped."""
    out = [plan[:i] + plan[i + 1:] for i in range(len(plan))]
    out += [plan[:i] + [plan[i + 1], plan[i]] + plan[i + 2:] for i in range(len(plan) - 1)]
    return out


def _full_verdict(world: World, goal, plan) -> bool:
    full = compile_ground(world, ())
    names = world.pddl_names()
    problem = replace(full.problem, goal=tuple((a[0], *(names[x] for x in a[1:])) for a in goal))
    try:
        simulate(problem, full.plan_names(plan))
    except InvalidPlan:
        return False
    return True


def _scoped_verdict(world: World, goal, plan) -> bool:
    try:
        check_ground_plan(world, goal, plan, with_up=True)
    except InvalidPlan:
        return False
    return True


def _independent_verdict(world: World, goal, plan) -> bool:
    try:
        ind.check_world_plan(world, goal, plan)
    except ind.PlanInvalid:
        return False
    return True


@pytest.mark.parametrize("seed", [1, 2])
def test_the_scoped_check_agrees_with_the_whole_problem(seed: int) -> None:
    """Valid plans pass both; each mutation of them gets the same verdict from both (and UP's validator), and
    from pyperplan on the full ground export."""
    tasks = random_tasks(WORLD, 3, np.random.default_rng(seed), max_boxes=3)
    agreed = rejected = 0
    for task in tasks:
        result = plan_task(WORLD, task.goal, ENGINE, rooms_hierarchy(WORLD), PlanMethod.HPWA, validate=False)
        assert result.solved
        assert _scoped_verdict(WORLD, task.goal, result.plan) and _full_verdict(WORLD, task.goal, result.plan)
        ind.check_world_plan(WORLD, task.goal, result.plan, cost=result.cost)
        for variant in _mutations(result.plan)[:40]:
            verdict = _full_verdict(WORLD, task.goal, variant)
            assert _scoped_verdict(WORLD, task.goal, variant) == verdict, variant
            assert _independent_verdict(WORLD, task.goal, variant) == verdict, variant
            agreed += 1
            rejected += not verdict
    assert agreed > 50 and rejected > 20


def test_a_box_the_plan_never_names_still_counts() -> None:
    """A box lies on the box the plan takes: taking it is invalid although the plan never names the box on top."""
    on_top = next(b for b in WORLD.boxes.values() if b.on is not None)
    under = WORLD.boxes[on_top.on or ""]
    place = WORLD.box_place(under.id)
    path = nx.shortest_path(to_networkx(WORLD.graph()), WORLD.robot, place, weight="length")
    take = ("pick-up", under.id, place) if under.on is None else ("unstack", under.id, under.on, place)
    plan = [("move", a, b) for a, b in itertools.pairwise(path)] + [take]
    goal = (("holding", under.id),)
    assert not _full_verdict(WORLD, goal, plan)
    assert not _scoped_verdict(WORLD, goal, plan)
    assert not _independent_verdict(WORLD, goal, plan)
    scope = scope_problem(WORLD, goal, plan).problem
    assert on_top.id in scope.boxes and len(scope.locations) < len(WORLD.places)


def test_the_scope_is_small_on_a_large_world() -> None:
    world = generate_campus(3, 3, 10, seed=1, n_boxes=30)
    goal = (("robot-at", "bld2-f2-r5-c"),)
    result = plan_task(world, goal, ENGINE, site_hierarchy(world), PlanMethod.HPWA, validate=True)
    assert result.solved and result.stats["validated"] == 1.0
    scope = scope_problem(world, goal, result.plan).problem
    assert len(scope.locations) == len({world.robot} | {x for s in result.plan for x in s[1:]})
    assert scope.boxes == ()
    names = world.pddl_names()
    validate_with_up(scope, [tuple(names.get(x, x) for x in s) for s in result.plan])
    ind.check_world_plan(world, goal, result.plan, cost=result.cost)


def test_unknown_objects_in_a_plan_are_invalid() -> None:
    with pytest.raises(InvalidPlan, match="unknown object nowhere"):
        check_ground_plan(WORLD, (), [("move", WORLD.robot, "nowhere")], with_up=False)
    with pytest.raises(InvalidPlan, match="unknown action"):
        check_ground_plan(WORLD, (), [("fly", WORLD.robot)], with_up=False)


def test_group_nodes_make_connected_groups_of_about_the_size() -> None:
    world = generate_campus(2, 3, 8, seed=7)
    h = rooms_hierarchy(world)
    level = h.levels[1]
    positions = {n: (world.places[r].x, world.places[r].y) for n, r in level.representative.items()}
    parent = group_nodes(level.graph, positions, 5, "g-")
    assert set(parent) == set(level.graph.nodes)
    groups: dict[str, list[str]] = {}
    for node, group in parent.items():
        groups.setdefault(group, []).append(node)
    assert len(groups) == -(-level.graph.number_of_nodes() // 5)
    for members in groups.values():
        assert is_connected(level.graph.subgraph(members))
    assert group_nodes(level.graph, positions, 5, "g-") == parent


def test_fast_and_slow_parsing_paths_agree(tmp_path: Path) -> None:
    """A file whose entries take the slow path (lengths left out, integer coordinates) loads as the same world."""
    world = generate_campus(1, 2, 4, seed=3, n_boxes=4)
    data = world.to_dict()
    for c in data["connections"][:20]:
        a, b = world.places[c["a"]], world.places[c["b"]]
        if (a.x, a.y) != (b.x, b.y):
            c["length"] = float(np.hypot(a.x - b.x, a.y - b.y))
    slow = json.loads(json.dumps(data))
    for p in slow["places"][:10]:
        p["x"] = int(p["x"]) if float(p["x"]).is_integer() else p["x"]
    for c in slow["connections"][:20]:
        if world.places[c["a"]].x != world.places[c["b"]].x or world.places[c["a"]].y != world.places[c["b"]].y:
            del c["length"]
    (tmp_path / "a.json").write_text(json.dumps(data))
    (tmp_path / "b.json").write_text(json.dumps(slow))
    first, second = load_world(tmp_path / "a.json"), load_world(tmp_path / "b.json")
    assert first.places == second.places
    assert [(c.a, c.b) for c in first.connections] == [(c.a, c.b) for c in second.connections]
    assert [c.length for c in first.connections] == pytest.approx([c.length for c in second.connections])
