"""What ``compile_state`` keeps per graph (each node's later neighbours with costs, the map parts of recurring node
sets): problems compiled from it are those compiled afresh, and a changed world or graph is seen at once.

The oracle is the plain derivation: locations in node order, each edge once from its smaller end, in the order a
scan of the sorted nodes meets it, its cost the length in centimetres.
"""

from __future__ import annotations

import independent as ind
import numpy as np
import pytest

from elvira_pddl.domains import compile as comp
from elvira_pddl.domains.compile import (
    LevelState,
    compile_ground,
    compile_level,
    compile_state,
    relevant_boxes,
)
from elvira_pddl.generator import generate_world
from elvira_pddl.graphs import Graph
from elvira_pddl.hierarchy.builders import build_hierarchy, groups_hierarchy, rooms_hierarchy
from elvira_pddl.methods import plan_task
from elvira_pddl.names import sanitise
from elvira_pddl.planner import boxtask, sas
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.world import Connection, Place, World


def oracle_map(graph: Graph, nodes: set[str], names: dict[str, str]) -> tuple[tuple, tuple]:
    ordered = sorted(nodes)
    edges = tuple((names[a], names[b], round(data.get("length", 0.0) * 100))
                  for a in ordered for b, data in graph.adj[a].items() if a < b and b in nodes)
    return tuple(names[n] for n in ordered), edges


@pytest.fixture(scope="module")
def world() -> World:
    return generate_world(14, 21, n_boxes=8)


def test_a_recurring_node_set_is_compiled_once_and_as_afresh(world):
    h = rooms_hierarchy(world)
    graph = h.levels[0].graph
    nodes = set(h.levels[1].children[h.ancestor(world.robot, 1)]) | set(h.levels[1].children[
        h.ancestor(world.box_place("b1"), 1)])
    state = LevelState.from_world(world, h, 0)
    goal = (("holding", "b1"),)
    comp.clear_caches()
    first = compile_state(world, graph, state, goal, nodes, relevant_boxes(world, goal))
    again = compile_state(world, graph, state, goal, set(nodes), relevant_boxes(world, goal))
    assert again.problem.edges is first.problem.edges  # the cached map part
    comp.clear_caches()
    fresh = compile_state(world, graph, state, goal, nodes, relevant_boxes(world, goal))
    assert fresh.problem.edges is not first.problem.edges
    assert fresh.problem == first.problem == again.problem
    assert fresh.to_id == first.to_id and fresh.location_names == first.location_names
    assert (first.problem.locations, first.problem.edges) == oracle_map(graph, nodes, world.pddl_names())


def test_every_level_of_both_hierarchies_matches_the_oracle(world):
    for h in (rooms_hierarchy(world), groups_hierarchy(world)):
        for k in range(h.depth):
            graph = h.levels[k].graph
            compiled = compile_level(world, h, k, ())
            names = world.pddl_names() if k == 0 else {n: sanitise(n) for n in graph.nodes}
            assert (compiled.problem.locations, compiled.problem.edges) == oracle_map(graph, set(graph.nodes), names)


def test_a_changed_world_is_a_new_map(world):
    before = compile_ground(world, ())
    a = min(world.places)
    new = Place("zz-new-place", world.places[a].x + 1.0, world.places[a].y, world.places[a].room)
    changed = world.with_changes(places={**world.places, new.id: new},
                                 connections=[*world.connections, Connection(a, new.id, 1.25)])
    after = compile_ground(changed, ())
    assert "zz-new-place" in after.problem.locations and "zz-new-place" not in before.problem.locations
    assert (after.problem.locations, after.problem.edges) == oracle_map(changed.graph(), set(changed.places),
                                                                         changed.pddl_names())
    assert compile_ground(world, ()).problem == before.problem  # the old world's map is still its own


def test_a_graph_changed_in_place_is_derived_again():
    graph = Graph()
    graph.add_nodes_from(["a", "b", "c"])
    graph.add_edge("a", "b", length=1.0)
    world = World("g", {n: Place(n, float(i), 0.0, "r") for i, n in enumerate("abc")},
                  [Connection("a", "b", 1.0)], {}, "a")
    state = LevelState(0, "a")
    assert compile_state(world, graph, state, ()).problem.edges == (("a", "b", 100),)
    graph.add_edge("b", "c", length=2.5)
    assert compile_state(world, graph, state, ()).problem.edges == (("a", "b", 100), ("b", "c", 250))


def test_abstract_names_that_clash_with_a_box_are_not_shared(world):
    """A cluster named as a box gets a suffix in problems holding that box, its own name in the others."""
    box = min(b for b, spec in world.boxes.items() if spec.at is not None)
    rooms = sorted({p.room for p in world.places.values()})
    parent = {p.id: (box if p.room == rooms[0] else p.room) for p in world.places.values()}
    h = build_hierarchy(world, [parent], "clash")
    graph = h.levels[1].graph
    state = LevelState.from_world(world, h, 1)
    with_box = compile_state(world, graph, state, (), None, {box})
    without = compile_state(world, graph, state, (), None, set())
    again = compile_state(world, graph, state, (), None, {box})
    assert with_box.location_names[box] == f"{box}-l1-1" and without.location_names[box] == box
    assert again.problem == with_box.problem
    assert with_box.to_id[f"{box}-l1-1"] == box and with_box.to_id[box] == box


def test_level_state_over_some_boxes_is_the_whole_state_restricted(world):
    h = groups_hierarchy(world)
    some = {"b1", "b3", "b6"}
    for k in range(h.depth):
        full, part = LevelState.from_world(world, h, k), LevelState.from_world(world, h, k, some)
        assert part.robot == full.robot
        assert part.floor == {b: n for b, n in full.floor.items() if b in some}
        assert part.on == {b: u for b, u in full.on.items() if b in some}


def test_relevant_boxes_are_the_stacks_of_the_named_boxes():
    for seed in range(6):
        w = generate_world(10, seed, n_boxes=12)
        for box in sorted(w.boxes):
            goal = (("holding", box), ("robot-at", w.robot))
            expected = {b for stack in w.stacks() if box in stack for b in stack}
            assert relevant_boxes(w, goal) == expected
        assert relevant_boxes(w, (("robot-at", w.robot),)) == set()


def test_plans_are_those_of_cold_caches_and_valid():
    """HPWA and flat plans on an unseen world, multi-box tasks included, are the same with warm caches as
    after every cache was dropped; unified-planning's validator accepts each, and pyperplan on the full ground
    export with the simulation from the world JSON (``independent.check_world_plan``)."""
    w = generate_world(16, 77, n_boxes=10)
    rng = np.random.default_rng(5)
    tasks = random_tasks(w, 4, rng) + random_tasks(w, 3, rng, max_boxes=4)
    engine = get_engine("inprocess")
    hierarchies = [rooms_hierarchy(w), groups_hierarchy(w)]

    def plans() -> list[tuple]:
        out = []
        for task in tasks:
            for h in hierarchies:
                for refinement in ("whole", "window"):
                    r = plan_task(w, task.goal, engine, h, "hpwa", refinement=refinement, validate=True)
                    assert r.solved and r.stats["validated"] == 1.0, (task.name, r.message)
                    out.append((task.name, refinement, tuple(r.plan)))
        return out

    comp.clear_caches()
    sas.clear_caches()
    boxtask.clear_caches()
    cold = plans()
    warm = plans()
    assert warm == cold
    goals = {task.name: task.goal for task in tasks}
    for name, _, plan in cold:
        ind.check_world_plan(w, goals[name], plan)


def test_sas_task_without_mutexes_differs_only_there(world):
    h = rooms_hierarchy(world)
    problem = compile_level(world, h, 0, (("holding", "b2"),), boxes=relevant_boxes(world, (("holding", "b2"),)),
                            prune_sites=True).problem
    full, bare = sas.sas_task(problem), sas.sas_task(problem, mutexes=False)
    assert full.mutexes and bare.mutexes == ()
    assert (bare.variables, bare.initial, bare.goal, bare.operators) == (full.variables, full.initial, full.goal,
                                                                         full.operators)
