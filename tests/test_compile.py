"""Compilation of every level of the rooms and groups hierarchies, read back with unified-planning's PDDL reader.

At level k the locations are the level's nodes, every box stands at the ancestor (at k) of its place, goal
places are mapped to their ancestors, and the PDDL names map back to world / hierarchy ids.
"""

from __future__ import annotations

import hashlib
import re

import pytest
from worlds import ODD

from elvira_pddl.domains.compile import LevelState, compile_level, compile_state, relevant_boxes
from elvira_pddl.domains.pddl import domain_pddl, problem_pddl
from elvira_pddl.errors import BadInput
from elvira_pddl.generator import generate_world
from elvira_pddl.graphs import to_networkx
from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy
from elvira_pddl.world import World

PDDL_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")
_PARSED: dict[str, object] = {}


def up_parse(domain: str, problem: str):
    """unified-planning's PDDLReader on the texts (parsed once per text: level 0 is shared by all hierarchies)."""
    from unified_planning.io import PDDLReader

    key = hashlib.sha256((domain + "\0" + problem).encode()).hexdigest()
    if key not in _PARSED:
        _PARSED[key] = PDDLReader().parse_problem_string(domain, problem)
    return _PARSED[key]


def true_atoms(up_problem) -> set[tuple[str, ...]]:
    atoms = set()
    for fluent, value in up_problem.explicit_initial_values.items():
        if value.is_bool_constant() and value.is_true():
            atoms.add((fluent.fluent().name, *(str(a) for a in fluent.args)))
    return atoms


def distances(up_problem) -> dict[tuple[str, str], int]:
    return {(str(f.args[0]), str(f.args[1])): int(v.constant_value())
            for f, v in up_problem.explicit_initial_values.items() if f.fluent().name == "distance"}


def goal_atoms(up_problem) -> set[tuple[str, ...]]:
    result = set()
    for g in up_problem.goals:
        parts = g.args if g.is_and() else [g]
        for p in parts:
            result.add((p.fluent().name, *(str(a) for a in p.args)))
    return result


@pytest.fixture(scope="module")
def world() -> World:
    return generate_world(12, 5, 50, 6)


HIERARCHIES = {
    "rooms": rooms_hierarchy,
    "groups": groups_hierarchy,
    "groups-of-2": lambda w: groups_hierarchy(w, size=2),
}


@pytest.mark.parametrize("use_costs", [True, False], ids=["costs", "no-costs"])
@pytest.mark.parametrize("hname", list(HIERARCHIES))
def test_every_level_compiles_and_reads_back(world, hname, use_costs):
    h = HIERARCHIES[hname](world)
    assert h.depth >= 3
    goal = (("box-at", "b3", "r11-c"), ("robot-at", "r2-c"), ("on", "b6", "b1"))
    for k in range(h.depth):
        lv = h.levels[k]
        compiled = compile_level(world, h, k, goal, use_costs=use_costs)
        p = compiled.problem
        loc_name, box_name = compiled.location_names, compiled.box_names
        # names: valid PDDL names, one per node and box, and they map back
        assert set(p.locations) == {loc_name[n] for n in lv.graph.nodes}
        assert set(p.boxes) == {box_name[b] for b in world.boxes}
        for pddl_name, ident in compiled.to_id.items():
            assert PDDL_NAME.match(pddl_name), pddl_name
            assert pddl_name in (loc_name.get(ident), box_name.get(ident))
            assert ident in lv.graph or ident in world.boxes
        if k == 0:
            assert all({**loc_name, **box_name}[x] == x for x in list(world.places) + list(world.boxes))  # valid ids are unchanged
        up = up_parse(domain_pddl(use_costs), problem_pddl(p))
        assert {o.name for o in up.all_objects if o.type.name == "location"} == set(p.locations)
        assert {o.name for o in up.all_objects if o.type.name == "box"} == set(p.boxes)
        atoms = true_atoms(up)
        # boxes at the ancestor of their place, the robot at the ancestor of its place
        assert ("robot-at", loc_name[h.ancestor(world.robot, k)]) in atoms
        for b in world.boxes:
            assert ("box-at", box_name[b], loc_name[h.ancestor(world.box_place(b), k)]) in atoms
            box = world.boxes[b]
            assert (("on", box_name[b], box_name[box.on]) if box.on else ("on-floor", box_name[b])) in atoms
        assert sum(1 for a in atoms if a[0] == "robot-at") == 1
        assert sum(1 for a in atoms if a[0] == "box-at") == len(world.boxes)
        assert ("hand-empty",) in atoms
        covered = {bx.on for bx in world.boxes.values() if bx.on}
        assert {a[1] for a in atoms if a[0] == "clear"} == {box_name[b] for b in world.boxes if b not in covered}
        # connected exactly along the level's edges, both ways
        connected = {a[1:] for a in atoms if a[0] == "connected"}
        expected = {(loc_name[a], loc_name[b]) for a, b in lv.graph.edges}
        expected |= {(y, x) for x, y in expected}
        assert connected == expected
        if use_costs:
            assert distances(up) == {
                pair: round(lv.graph.edges[compiled.to_id[pair[0]], compiled.to_id[pair[1]]]["length"] * 100)
                for pair in expected}
            assert up.quality_metrics
        else:
            assert not distances(up) and not up.quality_metrics
        # goal places mapped to their ancestors
        assert goal_atoms(up) == {
            ("box-at", "b3", loc_name[h.ancestor("r11-c", k)]), ("robot-at", loc_name[h.ancestor("r2-c", k)]),
            ("on", "b6", "b1")}
    top = compile_level(world, h, h.top, goal).problem
    assert len(top.locations) == 1 and top.edges == ()


def test_abstract_edge_lengths_are_ground_distances_between_representatives(world):
    import networkx as nx

    h = rooms_hierarchy(world)
    lv = h.levels[1]
    ground = to_networkx(world.graph())
    for a, b, data in lv.graph.edges.data():
        ra, rb = lv.representative[a], lv.representative[b]
        assert world.places[ra].kind == "room-centre" and world.places[ra].room == a
        assert data["length"] == pytest.approx(nx.shortest_path_length(ground, ra, rb, weight="length"))


def test_odd_ids_get_sanitised_names_at_every_level():
    world = World.from_dict(ODD)
    h = rooms_hierarchy(world)
    goal = (("box-at", "Box 1", "at"), ("robot-at", "Lab(1) centre"))
    for k in range(h.depth):
        compiled = compile_level(world, h, k, goal, use_costs=False)
        for pddl_name in (*compiled.problem.locations, *compiled.problem.boxes):
            assert PDDL_NAME.match(pddl_name), pddl_name
            assert pddl_name in compiled.to_id
        assert set(compiled.to_id.values()) == set(h.levels[k].graph.nodes) | set(world.boxes)
        up = up_parse(domain_pddl(False), problem_pddl(compiled.problem))
        assert len(up.all_objects) == len(h.levels[k].graph.nodes) + 3
        # a plan in PDDL names maps back to ids and forth again
        plan = [("move", compiled.location_names[h.ancestor("Hall A", k)], compiled.location_names[h.ancestor("Hall A", k)])]
        assert compiled.plan_names(compiled.plan_ids(plan)) == plan
    names = world.pddl_names()
    assert names["Hall A"] == "hall_a" and names["12"] == "n12" and names["at"] == "at_" and names["b3"] == "b3"


def test_clashing_pddl_names_are_rejected():
    data = {"format": "elvira-world", "robot": "p 1",
            "places": [{"id": "p 1", "x": 0, "y": 0, "room": "r"}, {"id": "p_1", "x": 1, "y": 0, "room": "r"}],
            "connections": [{"a": "p 1", "b": "p_1"}]}
    with pytest.raises(BadInput, match="p_1"):
        World.from_dict(data)


# --------------------------------------------------------------------------- relevance pruning
def test_relevance_pruning_keeps_whole_stacks():
    world = generate_world(6, 103, 26, 4)
    assert world.stacks() == [["b1", "b2", "b3"], ["b4"]]
    assert relevant_boxes(world, [("clear", "b2")]) == {"b1", "b2", "b3"}
    assert relevant_boxes(world, [("box-at", "b3", world.robot)]) == {"b1", "b2", "b3"}
    assert relevant_boxes(world, [("on", "b4", "b1")]) == {"b1", "b2", "b3", "b4"}
    assert relevant_boxes(world, [("robot-at", world.robot)]) == set()
    h = rooms_hierarchy(world)
    for k in range(h.depth):
        compiled = compile_level(world, h, k, [("on", "b1", "b4")], boxes=relevant_boxes(world, [("on", "b1", "b4")]))
        assert set(compiled.problem.boxes) == {"b1", "b2", "b3", "b4"}
        compiled = compile_level(world, h, k, [("holding", "b2")], boxes=relevant_boxes(world, [("holding", "b2")]))
        assert set(compiled.problem.boxes) == {"b1", "b2", "b3"}
        assert set(compiled.problem.on) == {("b2", "b1"), ("b3", "b2")}
    # a box whose support is left out, or a goal naming a left-out box, is refused (never silently dropped)
    with pytest.raises(BadInput):
        compile_level(world, h, 0, [("clear", "b2")], boxes={"b2", "b3"})
    with pytest.raises(BadInput):
        compile_level(world, h, 0, [("on", "b4", "b1")], boxes={"b4"})


def test_compile_state_over_a_node_subset(world):
    h = rooms_hierarchy(world)
    state = LevelState.from_world(world, h, 1)
    nodes = {state.robot, h.ancestor("r7-p2", 1)}
    compiled = compile_state(world, h.levels[1].graph, state, [("box-at", "b1", h.ancestor(world.robot, 1))], nodes, {"b1"},
                             use_costs=False)
    assert set(compiled.problem.locations) == {compiled.location_names[n] for n in nodes}
    for a, b, _ in compiled.problem.edges:
        assert h.levels[1].graph.has_edge(compiled.to_id[a], compiled.to_id[b])
    with pytest.raises(BadInput):  # a goal place outside the subset
        compile_state(world, h.levels[1].graph, state, [("robot-at", "r11")], nodes, {"b1"})


def test_room_id_equal_to_a_box_id_maps_back():
    data = {"format": "elvira-world", "robot": "p1",
            "places": [{"id": "p1", "x": 0, "y": 0, "room": "b1", "kind": "room-centre"},
                       {"id": "p2", "x": 2, "y": 0, "room": "rb", "kind": "room-centre"}],
            "connections": [{"a": "p1", "b": "p2"}],
            "boxes": [{"id": "b1", "at": "p2"}]}
    world = World.from_dict(data)
    h = rooms_hierarchy(world)
    compiled = compile_level(world, h, 1, [("box-at", "b1", "p1")])
    for pddl_name in (*compiled.problem.locations, *compiled.problem.boxes):
        assert pddl_name in compiled.to_id, pddl_name
    move = [("move", compiled.location_names["rb"], compiled.problem.locations[0])]
    assert compiled.plan_ids(move)[0][0] == "move"
