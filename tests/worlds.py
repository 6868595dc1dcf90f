"""Hand-made worlds shared by several test files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from independent import checked_planner

from elvira_pddl.execution.history_gen import generate_history
from elvira_pddl.execution.truth import TrueDurations
from elvira_pddl.generator import generate_world
from elvira_pddl.history import HistoryRecord, write_history
from elvira_pddl.methods import make_planner
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.world import World, save_world


def saved_history(folder: Path, rooms: int, world_seed: int, tasks: int) -> tuple[World, list[HistoryRecord]]:
    """A generated world of ``rooms`` rooms and 4 boxes, 12 simulated runs of ``tasks`` random tasks (each plan
    checked independently), saved as ``folder/w.json`` and ``folder/h.jsonl``."""
    world = generate_world(rooms, world_seed, n_boxes=4)
    rng = np.random.default_rng(3)
    drawn = random_tasks(world, tasks, rng)
    truth = TrueDurations.random(world, rng)
    records = generate_history(world, drawn, 12, rng, checked_planner(make_planner(get_engine("fast"))), truth)
    save_world(world, folder / "w.json")
    write_history(folder / "h.jsonl", records)
    return world, records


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


#: A world whose ids are no PDDL names (spaces, slashes, brackets, a number, a PDDL keyword), for the name
#: sanitising of compilation, export and the PDDL profiles.
ODD: dict[str, Any] = {
    "format": "elvira-world", "name": "Odd World", "robot": "Hall A",
    "places": [{"id": "Hall A", "x": 0, "y": 0, "room": "Main Hall", "kind": "room-centre"},
               {"id": "Hall/Door", "x": 2, "y": 0, "room": "Main Hall", "kind": "door"},
               {"id": "Lab(1) door", "x": 3, "y": 0, "room": "Lab #1", "kind": "door"},
               {"id": "Lab(1) centre", "x": 5, "y": 0, "room": "Lab #1", "kind": "room-centre"},
               {"id": "12", "x": 5, "y": 2, "room": "Lab #1", "kind": "place"},
               {"id": "at", "x": 0, "y": 2, "room": "Main Hall", "kind": "place"}],
    "connections": [{"a": "Hall A", "b": "Hall/Door", "length": 2}, {"a": "Hall/Door", "b": "Lab(1) door"},
                    {"a": "Lab(1) door", "b": "Lab(1) centre"}, {"a": "Lab(1) centre", "b": "12"},
                    {"a": "Hall A", "b": "at"}],
    "boxes": [{"id": "Box 1", "colour": "red", "at": "12"}, {"id": "Box#2", "on": "Box 1"}, {"id": "b3", "at": "at"}],
}
