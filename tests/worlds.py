"""Hand-made worlds shared by several test files."""

from __future__ import annotations

from typing import Any

from elvira_pddl.world import World


def two_rooms(boxes: list[dict[str, Any]]) -> World:
    """Rooms A and B joined by a 10 m corridor a2-b1 and a 14 m detour a2-h1-b1 through the hall H; robot at a1."""
    return World.from_dict({
        "name": "two-rooms",
        "robot": "a1",
        "places": [
            {"id": "a1", "x": 0, "y": 0, "room": "A"}, {"id": "a2", "x": 4, "y": 0, "room": "A"},
            {"id": "h1", "x": 9, "y": 5, "room": "H"},
            {"id": "b1", "x": 14, "y": 0, "room": "B"}, {"id": "b2", "x": 18, "y": 0, "room": "B"},
        ],
        "connections": [
            {"a": "a1", "b": "a2", "length": 4}, {"a": "a2", "b": "b1", "length": 10},
            {"a": "a2", "b": "h1", "length": 7}, {"a": "h1", "b": "b1", "length": 7},
            {"a": "b1", "b": "b2", "length": 4},
        ],
        "boxes": boxes,
    })
