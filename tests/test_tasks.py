"""Goal atoms, the task file, goal checks and random tasks."""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import to_networkx
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.tasks import (
    Task,
    format_atom,
    goal_holds,
    goal_key,
    load_tasks,
    parse_atom,
    save_tasks,
    split_atom,
    world_atoms,
)
from elvira_pddl.world import World


def chain_world(n_rooms: int = 6, boxes: bool = True) -> World:
    """Rooms r0..r{n-1} in a row, 3 places each (p<room>0..2), joined door to door; stacks in some rooms.

    Boxes: b1 at p00 with b2 on it and b3 on b2; b4 at p21; b5 at p42 (when there are enough rooms).
    """
    places, connections = [], []
    for r in range(n_rooms):
        ids = [f"p{r}{k}" for k in range(3)]
        for k, pid in enumerate(ids):
            places.append({"id": pid, "x": 10.0 * r + 3 * k, "y": 0.0, "room": f"r{r}"})
        connections += [{"a": ids[0], "b": ids[1]}, {"a": ids[1], "b": ids[2]}]
        if r:
            connections.append({"a": f"p{r - 1}2", "b": ids[0]})
    stacks = [{"id": "b1", "at": "p00"}, {"id": "b2", "on": "b1"}, {"id": "b3", "on": "b2"},
              {"id": "b4", "at": "p21"}, {"id": "b5", "at": "p42"}]
    known = {p["id"] for p in places}
    data = {
        "name": f"chain-{n_rooms}",
        "robot": "p01",
        "places": places,
        "connections": connections,
        "boxes": [b for b in stacks if b.get("at", "p00") in known] if boxes else [],
    }
    return World.from_dict(data)


WORLD = chain_world()


# --------------------------------------------------------------------- atoms
@pytest.mark.parametrize(
    ("text", "atom"),
    [
        ("(on b3 b1)", ("on", "b3", "b1")),
        ("  ( ON   b3\tb1 )  ", ("on", "b3", "b1")),
        ("(box-at b3 p51)", ("box-at", "b3", "p51")),
        ("(robot-at p22)", ("robot-at", "p22")),
        ("(On-Floor b2)", ("on-floor", "b2")),
        ("(clear b1)", ("clear", "b1")),
        ("(holding b1)", ("holding", "b1")),
        ("(hand-empty)", ("hand-empty",)),
        ("( hand-empty )", ("hand-empty",)),
    ],
)
def test_parse_atom(text: str, atom: tuple[str, ...]) -> None:
    assert parse_atom(text, WORLD) == atom
    assert parse_atom(format_atom(atom), WORLD) == atom


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("(robot-at p999)", "unknown place 'p999' in goal (robot-at p999)"),
        ("(on b9 b1)", "unknown box 'b9' in goal (on b9 b1)"),
        ("(on p00 b1)", "'p00' is a place, not a box, in goal (on p00 b1)"),
        ("(box-at b1 b2)", "'b2' is a box, not a place, in goal (box-at b1 b2)"),
        ("(on b3)", "goal (on b3): on takes 2 arguments (box box), got 1"),
        ("(hand-empty b1)", "goal (hand-empty b1): hand-empty takes 0 arguments (none), got 1"),
        ("(levitate b1)", "unknown predicate 'levitate' in goal (levitate b1)"),
        ("on b3 b1", "goal atom 'on b3 b1' is not of the form (predicate args...)"),
        ("()", "goal atom '()' is not of the form"),
        ("(on (b3) b1)", "is not of the form"),
        ("(on b1 b1)", "box 'b1' cannot be on itself in goal (on b1 b1)"),
    ],
)
def test_parse_atom_errors(text: str, message: str) -> None:
    with pytest.raises(BadInput) as info:
        parse_atom(text, WORLD)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_ids_that_are_not_plain_tokens_round_trip_through_their_pddl_name() -> None:
    world = World.from_dict({
        "robot": "Room 1",
        "places": [{"id": "Room 1", "x": 0, "y": 0, "room": "A"}, {"id": "(hall)", "x": 5, "y": 0, "room": "B"}],
        "connections": [{"a": "Room 1", "b": "(hall)"}],
        "boxes": [{"id": "Box A", "at": "(hall)"}],
    })
    atom = ("box-at", "Box A", "Room 1")
    assert format_atom(atom) == "(box-at box_a room_1)"
    assert parse_atom(format_atom(atom), world) == atom
    assert parse_atom(format_atom(("robot-at", "(hall)")), world) == ("robot-at", "(hall)")


def test_split_atom_needs_no_world() -> None:
    assert split_atom("(ROBOT-AT Whatever)") == ("robot-at", "Whatever")


# --------------------------------------------------------------------- goal checks
def test_world_atoms_and_goal_holds() -> None:
    atoms = world_atoms(WORLD)
    assert {("on", "b2", "b1"), ("on", "b3", "b2"), ("on-floor", "b1"), ("clear", "b3"),
            ("box-at", "b3", "p00"), ("robot-at", "p01"), ("hand-empty",)} <= atoms
    assert ("clear", "b1") not in atoms and ("on-floor", "b2") not in atoms
    assert goal_holds(WORLD, [("box-at", "b3", "p00"), ("clear", "b4")])
    assert goal_holds(WORLD, [])
    assert not goal_holds(WORLD, [("box-at", "b3", "p00"), ("robot-at", "p22")])
    assert not goal_holds(WORLD, [("holding", "b3")])
    moved = WORLD.with_changes(robot="p22")
    assert goal_holds(moved, [("robot-at", "p22")])


def test_goal_key_ignores_order_and_duplicates() -> None:
    a = Task("a", (("robot-at", "p22"), ("on", "b3", "b1")))
    b = Task("b", (("on", "b3", "b1"), ("robot-at", "p22"), ("on", "b3", "b1")))
    assert a.key == b.key == goal_key(a.goal)


# --------------------------------------------------------------------- the task file
def write(path: Path, tasks: object) -> Path:
    path.write_text(json.dumps({"format": "elvira-tasks", "tasks": tasks}), encoding="utf-8")
    return path


def test_task_file_round_trip(tmp_path: Path) -> None:
    tasks = [Task("stack", (("on", "b3", "b4"),), 2.5), Task("go", (("robot-at", "p52"), ("hand-empty",)))]
    save_tasks(tmp_path / "tasks.json", tasks)
    assert load_tasks(tmp_path / "tasks.json", WORLD) == tasks
    data = json.loads((tmp_path / "tasks.json").read_text(encoding="utf-8"))
    assert data["format"] == "elvira-tasks" and data["tasks"][0]["goal"] == ["(on b3 b4)"]


def test_frequency_defaults_to_one(tmp_path: Path) -> None:
    (task,) = load_tasks(write(tmp_path / "t.json", [{"name": "go", "goal": ["(robot-at p22)"]}]), WORLD)
    assert task.frequency == 1.0


@pytest.mark.parametrize(
    ("tasks", "message"),
    [
        ([{"name": "a", "goal": ["(robot-at p22)"]}, {"name": "a", "goal": ["(robot-at p11)"]}],
         "task 'a': duplicate task name"),
        ([{"name": "a", "goal": []}], "task 'a': empty goal"),
        ([{"name": "a", "goal": ["(robot-at p999)"]}], "task 'a': unknown place 'p999' in goal (robot-at p999)"),
        ([{"name": "a", "goal": "(robot-at p22)"}], "task 'a': 'goal' must be a list"),
        ([{"name": "a", "goal": ["(robot-at p22)"], "frequency": -1}], "task 'a': 'frequency' must be"),
        ([{"name": "a", "goal": ["(robot-at p22)"], "frequency": True}], "task 'a': 'frequency' must be"),
        ([{"goal": ["(robot-at p22)"]}], "tasks[0]: 'name' must be a non-empty string"),
        (["(robot-at p22)"], "tasks[0]: expected an object"),
        ([{"name": "a", "goal": ["(robot-at p22)"]}, {"name": "b", "goal": ["(robot-at p22)"]}],
         "task 'b': same goal as task 'a'"),
        ({"a": 1}, "'tasks' must be a list"),
    ],
)
def test_bad_task_files(tmp_path: Path, tasks: object, message: str) -> None:
    path = write(tmp_path / "bad.json", tasks)
    with pytest.raises(BadInput) as info:
        load_tasks(path, WORLD)
    assert message in str(info.value) and str(path) in str(info.value)


def test_unreadable_task_files(tmp_path: Path) -> None:
    with pytest.raises(BadInput, match="cannot read"):
        load_tasks(tmp_path / "missing.json", WORLD)
    (tmp_path / "x.json").write_text("{oops", encoding="utf-8")
    with pytest.raises(BadInput, match="not valid JSON"):
        load_tasks(tmp_path / "x.json", WORLD)
    (tmp_path / "y.json").write_text('{"format": "elvira-world"}', encoding="utf-8")
    with pytest.raises(BadInput, match="not a task file"):
        load_tasks(tmp_path / "y.json", WORLD)


# --------------------------------------------------------------------- random tasks
def test_random_tasks_are_seeded_distinct_and_valid(tmp_path: Path) -> None:
    tasks = random_tasks(WORLD, 12, np.random.default_rng(7))
    assert tasks == random_tasks(WORLD, 12, np.random.default_rng(7))
    assert tasks != random_tasks(WORLD, 12, np.random.default_rng(8))
    assert len({t.key for t in tasks}) == 12 and len({t.name for t in tasks}) == 12
    assert all(0.2 <= t.frequency <= 1.0 for t in tasks)
    save_tasks(tmp_path / "t.json", tasks)
    assert load_tasks(tmp_path / "t.json", WORLD) == tasks
    assert {t.goal[0][0] for t in tasks} == {"on", "box-at", "robot-at"}
    assert not any(goal_holds(WORLD, t.goal) for t in tasks)


def _room_distance(world: World, source: str, room: str) -> float:
    dist = nx.single_source_dijkstra_path_length(to_networkx(world.graph()), source, weight="length")
    return min(d for p, d in dist.items() if world.places[p].room == room)


def test_random_tasks_pick_far_rooms_and_other_rooms() -> None:
    room = {p.id: p.room for p in WORLD.places.values()}
    rooms = sorted({p.room for p in WORLD.places.values()})
    for t in random_tasks(WORLD, 30, np.random.default_rng(3)):
        (atom,) = t.goal
        if atom[0] == "on":
            box, under = atom[1], atom[2]
            source, target_room = WORLD.box_place(box), room[WORLD.box_place(under)]
        elif atom[0] == "box-at":
            box = atom[1]
            source, target_room = WORLD.box_place(box), room[atom[2]]
            covered = {b.on for b in WORLD.boxes.values()}
            assert box in covered  # a buried box is preferred
        else:
            source, target_room = WORLD.robot, room[atom[1]]
        assert target_room != room[source], t
        others = [r for r in rooms if r != room[source]]
        if atom[0] == "on":  # only rooms with another box are candidates
            others = sorted({room[WORLD.box_place(b)] for b in WORLD.boxes} - {room[source]})
        ranked = sorted(others, key=lambda r: (_room_distance(WORLD, source, r), r))
        assert target_room in ranked[len(ranked) // 2:], t


def test_random_tasks_in_small_worlds() -> None:
    no_boxes = chain_world(3, boxes=False)
    tasks = random_tasks(no_boxes, 2, np.random.default_rng(0))
    assert all(t.goal[0][0] == "robot-at" for t in tasks)
    with pytest.raises(BadInput, match="allows only"):
        random_tasks(no_boxes, 10, np.random.default_rng(0))
    single = World.from_dict({"robot": "p", "places": [{"id": "p", "x": 0, "y": 0, "room": "A"}],
                              "connections": []})
    with pytest.raises(BadInput, match="allows no random task"):
        random_tasks(single, 1, np.random.default_rng(0))
    assert random_tasks(single, 0, np.random.default_rng(0)) == []


def test_random_tasks_skip_unreachable_places() -> None:
    data = chain_world(4).to_dict()
    data["places"].append({"id": "island", "x": 99, "y": 99, "room": "r9"})
    data["boxes"].append({"id": "lost", "colour": "red", "at": "island"})
    world = World.from_dict(data)
    for t in random_tasks(world, 15, np.random.default_rng(1)):
        assert not any(x in ("island", "lost") for x in t.goal[0][1:])
