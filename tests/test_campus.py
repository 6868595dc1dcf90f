"""Campus worlds: the building/floor fields, their checks, the generator, the site hierarchy, sizes refused."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import independent as ind
import pytest
from click.testing import CliRunner

from elvira_pddl.campus import CampusSize, generate_campus
from elvira_pddl.capacity import check_fits
from elvira_pddl.cli import main
from elvira_pddl.errors import BadInput, UsageError
from elvira_pddl.graphs import is_connected
from elvira_pddl.hierarchy.builders import OUTDOORS, resolve_hierarchy, site_hierarchy, site_parent_maps
from elvira_pddl.world import World, load_world, save_world, world_summary


@pytest.fixture(scope="module")
def campus() -> World:
    """Two buildings of three floors, six rooms a floor, ten boxes."""
    return generate_campus(2, 3, 6, seed=5, n_boxes=10)


def _tower() -> dict:
    """One building of two floors (one room each, joined by stairs) and a yard outdoors."""
    def place(pid: str, x: float, room: str, kind: str = "place", floor: int | None = None) -> dict:
        entry: dict = {"id": pid, "x": x, "y": 0.0, "room": room, "kind": kind}
        if floor is not None:
            entry.update(building="h", floor=floor)
        return entry

    return {
        "format": "elvira-world", "name": "tower", "robot": "y1",
        "places": [place("y1", -5, "yard"), place("a1", 0, "f0", "room-centre", 0), place("a2", 2, "f0", "stairs", 0),
                   place("b1", 0, "f1", "room-centre", 1), place("b2", 2, "f1", "stairs", 1)],
        "connections": [{"a": "y1", "b": "a1"}, {"a": "a1", "b": "a2"}, {"a": "a2", "b": "b2", "length": 8},
                        {"a": "b2", "b": "b1"}],
        "boxes": [{"id": "x", "colour": "red", "at": "b1"}],
    }


# --------------------------------------------------------------------- the world format
def test_building_and_floor_round_trip(tmp_path: Path) -> None:
    world = World.from_dict(_tower())
    assert world.places["a2"].kind == "stairs"
    assert (world.places["b1"].building, world.places["b1"].floor) == ("h", 1)
    assert world.places["y1"].building is None and world.places["y1"].floor is None
    save_world(world, tmp_path / "w.json")
    data = json.loads((tmp_path / "w.json").read_text())
    assert "building" not in data["places"][0] and data["places"][1]["building"] == "h"
    again = load_world(tmp_path / "w.json")
    assert again.places == world.places
    assert world.graph().nodes["b1"]["floor"] == 1 and "building" not in world.graph().nodes["y1"]
    summary = world_summary(world)
    assert (summary["buildings"], summary["floors"]) == (1, 2)


@pytest.mark.parametrize(("change", "message"), [
    (lambda d: d["places"][1].pop("floor"), "needs both 'building' and 'floor'"),
    (lambda d: d["places"][1].pop("building"), "needs both 'building' and 'floor'"),
    (lambda d: d["places"][1].update(floor="0"), "'floor' has the wrong type"),
    (lambda d: d["places"][1].update(floor=True), "'floor' has the wrong type"),
    (lambda d: d["places"][1].update(building=""), "'building' is empty"),
    (lambda d: d["places"][1].update(building="a\nb"), "control characters"),
    (lambda d: d["places"][1].update(kind="escalator"), "kind 'escalator'"),
    (lambda d: d["places"][2].update(room="f1"), "room 'f1' spans two sites"),
    (lambda d: d["places"][4].update(kind="place"), r"building 'h': floor 1 of floors 0,1 has no stairs or lift"),
    (lambda d: d["connections"].pop(2), (r"building 'h' is not connected inside: its places form 2 separate "
                                         r"parts \(floor 0 \| floor 1\)")),
])
def test_campus_structure_errors_name_the_parts(change, message) -> None:
    data = copy.deepcopy(_tower())
    change(data)
    with pytest.raises(BadInput, match=message):
        World.from_dict(data, "w.json")


def test_a_building_out_of_reach_is_an_error() -> None:
    data = copy.deepcopy(_tower())
    data["connections"].pop(0)
    data["places"].append({"id": "y2", "x": -9, "y": 0, "room": "yard"})
    data["connections"].append({"a": "y1", "b": "y2"})
    with pytest.raises(BadInput, match="building 'h' cannot be reached from the robot's place 'y1'"):
        World.from_dict(data, "w.json")


def test_a_broken_campus_file_is_one_line_exit_3(tmp_path: Path) -> None:
    data = copy.deepcopy(_tower())
    data["connections"].pop(2)
    (tmp_path / "w.json").write_text(json.dumps(data))
    result = CliRunner().invoke(main, ["world", "show", str(tmp_path / "w.json")])
    assert result.exit_code == 3
    assert result.output.count("\n") == 1 and "not connected inside" in result.output


# --------------------------------------------------------------------- the generator
def test_campus_is_seeded_and_has_its_parts(campus: World) -> None:
    assert generate_campus(2, 3, 6, seed=5, n_boxes=10).to_dict() == campus.to_dict()
    assert generate_campus(2, 3, 6, seed=6, n_boxes=10).to_dict() != campus.to_dict()
    places = campus.places.values()
    assert {p.building for p in places} == {"bld0", "bld1", None}
    assert {(p.building, p.floor) for p in places if p.building} == {(f"bld{b}", f) for b in (0, 1) for f in range(3)}
    inside = {p.room for p in places if p.building}
    assert len(inside) == 2 * 3 * 6
    for b in (0, 1):
        for f in range(3):
            kinds = [p.kind for p in places if (p.building, p.floor) == (f"bld{b}", f)]
            assert kinds.count("lift") == 1 and kinds.count("stairs") >= 1
    assert is_connected(campus.graph())
    assert len(campus.boxes) == 10
    assert all(campus.places[campus.box_place(b)].building is not None for b in campus.boxes)
    # the file round-trips through the validating loader
    assert World.from_dict(campus.to_dict()).to_dict() == campus.to_dict()


def test_floors_are_joined_by_lift_and_stairs(campus: World) -> None:
    graph = campus.graph()
    lift0, lift1 = "bld0-f0-r0-lift", "bld0-f1-r0-lift"
    assert graph.edges[lift0, lift1]["length"] > 0
    assert graph.has_edge("bld0-f0-r0-s1", "bld0-f1-r0-s1")
    outdoors = [p.id for p in campus.places.values() if p.building is None]
    assert "bld0-f0-r0-e" in {n for o in outdoors for n in graph.neighbors(o)}


def test_sizes_beyond_memory_are_refused_with_the_estimate() -> None:
    size = CampusSize(400, 50, 400, 0)
    with pytest.raises(UsageError, match=r"about 8,\d{3},\d{3} places|too large"):
        generate_campus(400, 50, 400, seed=1)
    with pytest.raises(UsageError, match=r"would need about 2\.0 GiB of memory; 1\.0 GiB is available"):
        check_fits("a thing", 2 * 1024 ** 3, UsageError, available=1024 ** 3)
    check_fits("a thing", 10, UsageError, available=1024)
    assert size.estimated_places() > 8_000_000


def test_world_generate_campus_command(tmp_path: Path) -> None:
    out = tmp_path / "c.json"
    args = ["world", "generate", "--campus", "--buildings", "2", "--floors", "2", "--rooms", "4", "--boxes", "3",
            "--seed", "1", "--out", str(out)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    assert "2 buildings of 2 floors" in result.output
    assert load_world(out).to_dict() == generate_campus(2, 2, 4, 1, 3).to_dict()
    bad = CliRunner().invoke(main, ["world", "generate", "--campus", "--rooms", "4", "--seed", "1", "--out", str(out)])
    assert bad.exit_code == 2 and "--campus needs --buildings" in bad.output
    bad = CliRunner().invoke(main, ["world", "generate", "--floors", "2", "--rooms", "4", "--seed", "1",
                                    "--out", str(out)])
    assert bad.exit_code == 2 and "need --campus" in bad.output


# --------------------------------------------------------------------- the site hierarchy
def test_site_hierarchy_levels(campus: World) -> None:
    h = site_hierarchy(campus)
    sizes = [lv.graph.number_of_nodes() for lv in h.levels]
    rooms = len(campus.rooms())
    assert sizes == [len(campus.places), rooms, 2 * 3 + 1, 2 + 1, 1]
    place = "bld1-f2-r3-c"
    assert [h.ancestor(place, k) for k in range(1, 4)] == ["bld1-f2-r3", "bld1-f2", "bld1"]
    assert h.ancestor("yard0-c", 2) == OUTDOORS and h.ancestor("yard0-c", 3) == OUTDOORS
    assert h.levels[1].representative["bld1-f2-r3"] == place  # rooms are represented by their centres
    assert h.levels[2].graph.has_edge("bld0-f0", OUTDOORS) and not h.levels[2].graph.has_edge("bld0-f1", OUTDOORS)
    assert resolve_hierarchy(campus, "site").summary() == h.summary()


def test_site_hierarchy_leaves_out_levels_that_copy_the_one_below() -> None:
    data = _tower()
    for p in data["places"]:
        if "floor" in p:
            p["floor"] = 0
            p["kind"] = "room-centre" if p["kind"] == "room-centre" else "place"
    data["connections"][2]["length"] = 2
    world = World.from_dict(data)
    maps = site_parent_maps(world)
    # rooms f0, f1 and yard -> one floor of h and outdoors -> the building h and outdoors: the floor level goes
    assert len(maps) == 2
    assert set(maps[1].values()) == {"h", OUTDOORS}


def test_site_hierarchy_needs_a_campus() -> None:
    world = World.from_dict({"robot": "p", "places": [{"id": "p", "x": 0, "y": 0, "room": "A"}], "connections": []})
    with pytest.raises(BadInput, match="has no buildings"):
        site_hierarchy(world)


def test_plan_with_the_site_hierarchy(tmp_path: Path, campus: World) -> None:
    path = tmp_path / "c.json"
    save_world(campus, path)
    result = CliRunner().invoke(main, ["plan", str(path), "--hierarchy", "site", "--json", "--validate",
                                       "--goal", "(box-at b1 bld1-f2-r3-c)"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert out["status"] == "solved" and out["stats"]["validated"] == 1.0
    assert [lv["level"] for lv in out["levels"]] == [3, 2, 1, 0]
    ind.check_world_plan(campus, [("box-at", "b1", "bld1-f2-r3-c")], out["plan"], cost=out["cost"])
