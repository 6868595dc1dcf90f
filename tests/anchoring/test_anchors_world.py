"""Boxes from anchors into the world: each at the nearest place of its room."""

from __future__ import annotations

import pytest

from elvira_pddl.anchoring.anchors import Anchor, boxes_in_world
from elvira_pddl.world import World


def _world() -> World:
    """Two rooms side by side joined through the door places d1-2 and d2-1."""
    return World.from_dict(
        {
            "name": "two",
            "robot": "r1-c",
            "places": [
                {"id": "r1-c", "x": 0.0, "y": 0.0, "room": "r1", "kind": "room-centre"},
                {"id": "d1-2", "x": 2.4, "y": 0.0, "room": "r1", "kind": "door"},
                {"id": "d2-1", "x": 3.4, "y": 0.0, "room": "r2", "kind": "door"},
                {"id": "r2-c", "x": 6.0, "y": 0.0, "room": "r2", "kind": "room-centre"},
                {"id": "r2-p1", "x": 6.0, "y": 3.0, "room": "r2", "kind": "place"},
            ],
            "connections": [
                {"a": "r1-c", "b": "d1-2"},
                {"a": "d1-2", "b": "d2-1"},
                {"a": "d2-1", "b": "r2-c"},
                {"a": "r2-c", "b": "r2-p1"},
            ],
        }
    )


def test_boxes_go_to_the_nearest_place_of_their_room() -> None:
    anchors = {
        "b1": Anchor("b1", "red", 5.5, 2.8, 0.0),  # room r2, nearest place r2-p1
        "b2": Anchor("b2", "green", 0.5, 0.2, 1.0),  # room r1, nearest place r1-c
        "b3": Anchor("b3", "red", 3.8, 1.5, 2.0),  # nearest inner place r2-c: room r2, nearest there d2-1
    }
    world = boxes_in_world(_world(), anchors)
    assert {b.id: (b.colour, b.at) for b in world.boxes.values()} == {
        "b1": ("red", "r2-p1"),
        "b2": ("green", "r1-c"),
        "b3": ("red", "d2-1"),
    }
    assert world.version == 1
    World.from_dict(world.to_dict())


def test_known_room_overrides_the_guess() -> None:
    anchors = {"b1": Anchor("b1", "red", 3.8, 1.5, 0.0)}
    world = boxes_in_world(_world(), anchors, room_of={"b1": "r1"})
    assert world.boxes["b1"].at == "d1-2"


def test_previous_boxes_are_replaced() -> None:
    first = boxes_in_world(_world(), {"b1": Anchor("b1", "red", 0.0, 0.0, 0.0)})
    second = boxes_in_world(first, {})
    assert first.boxes and second.boxes == {}
    assert second.version == pytest.approx(first.version + 1)
