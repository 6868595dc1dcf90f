"""World file loading: rejections with clear messages, round trips, GraphML."""

from __future__ import annotations

import json

import networkx as nx
import pytest

from elvira_pddl.errors import BadInput
from elvira_pddl.graphml import write_graphml
from elvira_pddl.graphs import is_connected
from elvira_pddl.world import World, load_world, save_world


def test_loads_and_derives_length(line_world):
    assert line_world.graph().edges["p3", "p4"]["length"] == pytest.approx(2.0)
    assert line_world.box_place("b2") == "p4"
    assert line_world.stacks() == [["b1", "b2"], ["b3"]]
    assert line_world.rooms() == {"ra": ["p1", "p2"], "rb": ["p3", "p4"]}


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d["connections"].append({"a": "p1", "b": "p9"}), "unknown place 'p9'"),
        (lambda d: d["places"].append(dict(d["places"][0])), "duplicate place id 'p1'"),
        (lambda d: d["boxes"].append({"id": "b1", "at": "p1"}), "duplicate box id 'b1'"),
        (lambda d: d["boxes"].__setitem__(0, {"id": "b1", "on": "b1"}), "on itself"),
        (lambda d: d["boxes"].__setitem__(0, {"id": "b1", "on": "b2"}), "cycle"),
        (lambda d: d["boxes"].append({"id": "b4", "on": "b9"}), "unknown box 'b9'"),
        (lambda d: d["boxes"].append({"id": "b4", "on": "b1"}), "both on 'b1'"),
        (lambda d: d["boxes"].append({"id": "b4", "at": "p1", "on": "b3"}), "exactly one"),
        (lambda d: d.__setitem__("robot", "p7"), "unknown place 'p7'"),
        (lambda d: d["places"].append({"id": "P1", "x": 1, "y": 1, "room": "ra"}), "both become PDDL name 'p1'"),
        (lambda d: d["places"].append({"id": "q", "x": 1, "y": "a", "room": "ra"}), "'y' has the wrong type"),
        (lambda d: d["places"].append({"id": "q", "x": 1, "y": 1, "room": "ra", "kind": "hall"}), "kind 'hall'"),
        (lambda d: d["connections"].append({"a": "p1", "b": "p1"}), "to itself"),
        (lambda d: d["connections"].append({"a": "p2", "b": "p1"}), "duplicate connection"),
        (lambda d: d["connections"].append({"a": "p1", "b": "p4", "length": -1}), "must be a number from 0 to"),
        (lambda d: d.__delitem__("places"), "missing key 'places'"),
        (lambda d: d["places"].append({"id": "  ", "x": 1, "y": 1, "room": "ra"}), "'id' is empty"),
        (lambda d: d.__setitem__("version", "abc"), "'version' must be an integer >= 0"),
        (lambda d: d.__setitem__("version", None), "'version' must be an integer >= 0"),
        (lambda d: d.__setitem__("version", True), "'version' must be an integer >= 0"),
        (lambda d: d.__setitem__("boxes", 5), "'boxes' must be a list"),
        (lambda d: d["boxes"].append({"id": "b4", "at": ["p1"]}), "'at' must be an id"),
        (lambda d: d["boxes"].append({"id": "b4", "on": ["b3"]}), "'on' must be an id"),
        (lambda d: d["connections"].append({"a": "p1", "b": "p4", "length": 1e308}), "at most 1e+06"),
        (lambda d: d["places"].append({"id": "q", "x": 1e300, "y": 1, "room": "ra"}), "at most 1e+07"),
        (lambda d: d.__setitem__("format_version", 99), "format_version 99 is not supported (supported: 1)"),
        (lambda d: d["places"].append({"id": "q\n(x)", "x": 1, "y": 1, "room": "ra"}), "control characters"),
        (lambda d: d.__setitem__("name", "lab\nforged: line"), "control characters"),
        (lambda d: d.__setitem__("name", 7), "'name' must be a string"),
    ],
)
def test_rejects_bad_worlds(line_dict, mutate, message):
    mutate(line_dict)
    with pytest.raises(BadInput) as err:
        World.from_dict(line_dict, "w.json")
    text = str(err.value)
    assert message in text
    assert "\n" not in text and text.startswith("w.json")


def test_rejects_disconnected_robot_place(line_dict):
    line_dict["places"].append({"id": "p9", "x": 9, "y": 9, "room": "rc"})
    line_dict["robot"] = "p9"
    with pytest.raises(BadInput, match="robot place 'p9' has no connection"):
        World.from_dict(line_dict)


def test_sanitises_ids_that_are_not_pddl_names(line_dict):
    line_dict["places"].append({"id": "Hall 1/a", "x": 9, "y": 9, "room": "rc"})
    line_dict["connections"].append({"a": "Hall 1/a", "b": "p4"})
    world = World.from_dict(line_dict)
    names = world.pddl_names()
    assert names["Hall 1/a"] == "hall_1_a"
    assert names["p1"] == "p1"


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(BadInput, match="cannot read"):
        load_world(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(BadInput, match="not valid JSON"):
        load_world(bad)
    bad.write_text("[1, 2]")
    with pytest.raises(BadInput, match="one JSON object"):
        load_world(bad)


def test_round_trip_and_graphml(line_world, tmp_path):
    path = tmp_path / "w.json"
    save_world(line_world, path)
    again = load_world(path)
    assert again.to_dict() == line_world.to_dict()
    assert json.loads(path.read_text())["format"] == "elvira-world"
    gml = tmp_path / "w.graphml"
    write_graphml(line_world, gml)
    g = nx.read_graphml(gml)
    assert set(g.nodes) == set(line_world.places)
    assert [[box["id"] for box in stack] for stack in json.loads(g.nodes["p4"]["stacks"])] == [["b1", "b2"]]
    assert float(g.edges["p1", "p2"]["length"]) == 2.0


def test_generated_worlds_are_valid_and_deterministic():
    from elvira_pddl.generator import generate_world

    a = generate_world(20, seed=3, n_places=128, n_boxes=5)
    b = generate_world(20, seed=3, n_places=128, n_boxes=5)
    c = generate_world(20, seed=4, n_places=128, n_boxes=5)
    assert a.to_dict() == b.to_dict()
    assert a.to_dict() != c.to_dict()
    assert len(a.places) == 128 and len(a.rooms()) == 20 and len(a.boxes) == 5
    assert is_connected(a.graph())
    World.from_dict(a.to_dict())
    per_room = [len(v) for v in a.rooms().values()]
    assert min(per_room) >= 4 and max(per_room) <= 10
    assert {b.colour for b in a.boxes.values()} <= {"red", "green"}
