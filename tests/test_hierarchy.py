"""AH-graph invariants for every builder and for hierarchy files."""

from __future__ import annotations

import json

import pytest

from elvira_pddl.errors import BadInput
from elvira_pddl.generator import generate_world
from elvira_pddl.graphs import is_connected
from elvira_pddl.hierarchy.ahgraph import build_hierarchy
from elvira_pddl.hierarchy.builders import (
    flat_hierarchy,
    groups_hierarchy,
    load_hierarchy,
    resolve_hierarchy,
    rooms_hierarchy,
    save_hierarchy,
)


def assert_invariants(h, world):
    assert set(h.levels[0].graph.nodes) == set(world.places)
    assert h.levels[-1].graph.number_of_nodes() == 1
    for k in range(h.depth - 1):
        below, above = h.levels[k], h.levels[k + 1]
        assert set(below.parent) == set(below.graph.nodes)
        assert set(below.parent.values()) == set(above.graph.nodes)
        for a, b in below.graph.edges:
            pa, pb = below.parent[a], below.parent[b]
            assert pa == pb or above.graph.has_edge(pa, pb)
        for a, b in above.graph.edges:
            assert any(below.parent[x] == a and below.parent[y] == b or below.parent[x] == b and below.parent[y] == a
                       for x, y in below.graph.edges)
            assert above.graph.edges[a, b]["length"] > 0
    for k in range(h.depth):
        ground = [p for n in h.levels[k].graph.nodes for p in h.ground_places(n, k)]
        assert sorted(ground) == sorted(world.places)


@pytest.mark.parametrize("builder", [flat_hierarchy, rooms_hierarchy, groups_hierarchy])
@pytest.mark.parametrize("rooms, seed", [(1, 0), (6, 1), (40, 2)])
def test_builders_satisfy_invariants(builder, rooms, seed):
    world = generate_world(rooms, seed, n_boxes=2)
    h = builder(world)
    assert_invariants(h, world)


def test_rooms_and_groups_shapes():
    world = generate_world(40, 5, n_boxes=2)
    rooms = rooms_hierarchy(world)
    assert rooms.depth == 3
    assert rooms.levels[1].graph.number_of_nodes() == 40
    assert is_connected(rooms.levels[1].graph)
    centre = rooms.levels[1].representative["r3"]
    assert world.places[centre].kind == "room-centre"
    groups = groups_hierarchy(world)
    assert groups.depth >= 4
    sizes = [groups.levels[k].graph.number_of_nodes() for k in range(groups.depth)]
    assert sizes == sorted(sizes, reverse=True)


def test_abstract_edge_length_is_ground_distance_between_representatives(line_world):
    h = rooms_hierarchy(line_world)
    # ra is represented by p1, rb by p4: 2 + 1 + 2 metres
    assert h.levels[1].graph.edges["ra", "rb"]["length"] == pytest.approx(5.0)
    assert h.ancestor("p3", 1) == "rb"
    assert h.ancestor("p3", 2) == "universe"


def test_file_round_trip_and_rejections(tmp_path, line_world):
    path = tmp_path / "h.json"
    save_hierarchy(rooms_hierarchy(line_world), path)
    again = load_hierarchy(line_world, path)
    assert again.parent_maps() == rooms_hierarchy(line_world).parent_maps()
    assert resolve_hierarchy(line_world, str(path)).depth == 3

    path.write_text(json.dumps({"levels": [{"p1": "x", "p2": "x", "p3": "y"}]}))
    with pytest.raises(BadInput, match="'p4' has no parent"):
        load_hierarchy(line_world, path)
    path.write_text(json.dumps({"levels": [{"p1": "x", "p2": "x", "p3": "y", "p4": "y", "p9": "y"}]}))
    with pytest.raises(BadInput, match="unknown node 'p9'"):
        load_hierarchy(line_world, path)
    path.write_text(json.dumps({"levels": "nope"}))
    with pytest.raises(BadInput, match="'levels' list"):
        load_hierarchy(line_world, path)
    with pytest.raises(BadInput, match="neither"):
        resolve_hierarchy(line_world, str(tmp_path / "absent.json"))


def test_explicit_multi_level_map_gets_universe_on_top(line_world):
    h = build_hierarchy(line_world, [{"p1": "a", "p2": "a", "p3": "b", "p4": "c"}, {"a": "x", "b": "x", "c": "y"}])
    assert h.depth == 4
    assert_invariants(h, line_world)
    assert sorted(h.ground_places("x", 2)) == ["p1", "p2", "p3"]
