"""Places, doors and connections of the drawn office, and the world they make."""

from __future__ import annotations

import math

import networkx as nx
import pytest

from elvira_pddl.anchoring.places import PlaceParams, anchor_places
from elvira_pddl.anchoring.rooms import segment_rooms
from elvira_pddl.graphs import is_connected, to_networkx
from elvira_pddl.names import is_valid_pddl_name
from elvira_pddl.world import World


@pytest.fixture(scope="module")
def anchored(office):
    return anchor_places(office.grid, segment_rooms(office.grid))


def _room_names(office, anchored) -> dict[str, str]:
    """World room id -> drawn room name."""
    result = {}
    for name, (x, y) in office.rooms.items():
        row, col = office.grid.world_to_pixel(x, y)
        result[f"r{anchored.rooms.labels[row, col]}"] = name
    return result


def test_world_validates_and_ids_are_pddl_names(anchored) -> None:
    world = World.from_dict(anchored.world.to_dict())
    assert all(is_valid_pddl_name(pid) for pid in world.places)
    assert world.boxes == {}
    assert world.places[world.robot].kind == "room-centre"
    assert is_connected(world.graph())


def test_every_room_has_one_centre_inside_it(office, anchored) -> None:
    world = anchored.world
    names = _room_names(office, anchored)
    centres = [p for p in world.places.values() if p.kind == "room-centre"]
    assert sorted(p.room for p in centres) == sorted(names)
    for place in world.places.values():
        row, col = office.grid.world_to_pixel(place.x, place.y)
        assert f"r{anchored.rooms.labels[row, col]}" == place.room


def test_two_connected_door_places_at_each_doorway(office, anchored) -> None:
    world = anchored.world
    names = _room_names(office, anchored)
    doors = [p for p in world.places.values() if p.kind == "door"]
    assert len(doors) == 2 * len(office.doors)
    for (first, second), (x, y) in office.doors.items():
        near = [p for p in doors if math.hypot(p.x - x, p.y - y) <= 0.75]
        assert sorted(names[p.room] for p in near) == sorted((first, second))
        assert world.graph().has_edge(near[0].id, near[1].id)
        a, b = near
        assert a.id == f"d{a.room[1:]}-{b.room[1:]}" and b.id == f"d{b.room[1:]}-{a.room[1:]}"


def test_connections_stay_in_a_room_or_cross_a_doorway(anchored) -> None:
    world = anchored.world
    for link in world.connections:
        a, b = world.places[link.a], world.places[link.b]
        assert a.room == b.room or (a.kind == b.kind == "door")


def test_geodesic_lengths_are_plausible(office, anchored) -> None:
    world = anchored.world
    for link in world.connections:
        a, b = world.places[link.a], world.places[link.b]
        straight = math.hypot(a.x - b.x, a.y - b.y)
        assert straight - 0.15 <= link.length <= 1.5 * straight + 0.3
    # from room C's centre to room A's centre the robot goes through B and the corridor: at least the detour
    names = {v: k for k, v in _room_names(office, anchored).items()}
    route = nx.shortest_path_length(to_networkx(world.graph()), f"{names['C']}-c", f"{names['A']}-c", weight="length")
    (xa, ya), (xc, yc) = office.rooms["A"], office.rooms["C"]
    assert route >= math.hypot(xa - xc, ya - yc) + 2.0
    assert route <= 2.0 * math.hypot(xa - xc, ya - yc) + 6.0


def test_large_rooms_get_distinctive_places_apart(anchored) -> None:
    world = anchored.world
    extra = [p for p in world.places.values() if p.kind == "place"]
    assert extra, "the 15 x 3 m room and the corridor deserve places of their own"
    for place in extra:
        others = [q for q in world.places.values() if q.room == place.room and q.id != place.id]
        assert min(math.hypot(place.x - q.x, place.y - q.y) for q in others) >= 2.0 - 1e-6


def test_place_parameters_change_the_count(office) -> None:
    rooms = segment_rooms(office.grid)
    dense = anchor_places(office.grid, rooms, PlaceParams(area_per_place=4.0, spacing=1.5)).world
    sparse = anchor_places(office.grid, rooms, PlaceParams(max_places=1)).world
    assert len(dense.places) > len(sparse.places)
    assert not [p for p in sparse.places.values() if p.kind == "place"]
