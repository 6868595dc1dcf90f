"""World events: application, versioning, JSON form, the event log, and the exploration schedule."""

from __future__ import annotations

import json

import pytest

from elvira_pddl.errors import BadInput
from elvira_pddl.lifelong.events import (
    AddBox,
    AddConnection,
    AddPlace,
    EventError,
    LoggedEvent,
    MoveBox,
    RemoveBox,
    RemoveConnection,
    RemovePlace,
    append_logged,
    apply_event,
    apply_events,
    event_from_dict,
    event_to_dict,
    is_ground_event,
    read_event_log,
    truncate_event_log,
)
from elvira_pddl.lifelong.exploration import door_partners, scene_at
from elvira_pddl.lifelong.scenario import build_scenario, scenario_config
from elvira_pddl.world import World

ALL_EVENTS = [
    AddPlace("p5", 7.0, 0.0, "rb", "place"), AddConnection("p4", "p5", 2.0), RemoveConnection("p4", "p5"),
    RemovePlace("p5"), AddBox("b9", "red", on="b2"), MoveBox("b9", at="p1"), RemoveBox("b9"),
]


def test_each_event_bumps_the_version_once_and_changes_the_world(line_world: World) -> None:
    world = line_world
    for event in ALL_EVENTS:
        before = world.version
        world = apply_event(world, event)
        assert world.version == before + 1
    assert set(world.places) == set(line_world.places)
    assert world.boxes == line_world.boxes
    assert world.connections == line_world.connections
    assert line_world.version == 0, "the original world is never modified"


def test_effects(line_world: World) -> None:
    w = apply_events(line_world, [AddPlace("p5", 8.0, 4.0, "rb"), AddConnection("p4", "p5")])
    assert w.graph().edges["p4", "p5"]["length"] == pytest.approx(5.0)
    assert w.places["p5"].kind == "place"
    w = apply_event(w, RemovePlace("p5"))
    assert "p5" not in w.places and not w.graph().has_edge("p4", "p5")
    w = apply_event(w, MoveBox("b2", on="b3"))
    assert w.boxes["b2"].on == "b3" and w.box_place("b2") == "p1"
    w = apply_event(w, RemoveBox("b2"))
    assert "b2" not in w.boxes
    w = apply_event(w, RemoveConnection("p2", "p3"))
    assert not w.graph().has_edge("p3", "p2")


@pytest.mark.parametrize("event, reason", [
    (AddPlace("p1", 0, 0, "ra"), "taken"),
    (AddPlace("b1", 0, 0, "ra"), "taken"),
    (AddPlace("q", 0, 0, "ra", "hall"), "bad place"),
    (AddConnection("p1", "p9"), "two known places"),
    (AddConnection("p1", "p2"), "exists"),
    (RemoveConnection("p1", "p4"), "no such"),
    (RemovePlace("p1"), "robot"),
    (RemovePlace("p4"), "box"),
    (RemovePlace("p9"), "unknown"),
    (AddBox("b9", "red", on="b1"), "not clear"),
    (AddBox("b9", "red"), "exactly one"),
    (AddBox("b9", "red", at="p9"), "unknown place"),
    (MoveBox("b1", at="p2"), "not clear"),
    (MoveBox("b2", on="b2"), "cannot go on"),
    (MoveBox("b7", at="p2"), "unknown box"),
    (RemoveBox("b1"), "not clear"),
])
def test_inapplicable_events_raise_and_change_nothing(line_world: World, event, reason: str) -> None:
    with pytest.raises(EventError, match=reason):
        apply_event(line_world, event)
    assert line_world.version == 0


def test_json_round_trip_and_kinds() -> None:
    for event in ALL_EVENTS:
        data = json.loads(json.dumps(event_to_dict(event)))
        assert event_from_dict(data) == event
    assert [is_ground_event(e) for e in ALL_EVENTS] == [True] * 4 + [False] * 3
    with pytest.raises(BadInput, match="not a world event"):
        event_from_dict({"type": "teleport"})


def test_the_log_replays_to_the_same_world(line_world: World, tmp_path) -> None:
    world, entries = line_world, []
    for i, event in enumerate(ALL_EVENTS[:2] + [MoveBox("b2", at="p2")]):
        world = apply_event(world, event)
        entries.append(LoggedEvent(10.0 * i, world.version, "anchoring", event))
    log = tmp_path / "events.jsonl"
    append_logged(log, entries[:1])
    append_logged(log, entries[1:])
    read = read_event_log(log)
    assert read == entries
    replayed = apply_events(line_world, [e.event for e in read])
    assert replayed.to_dict() == world.to_dict()
    truncate_event_log(log, 1)
    assert read_event_log(log) == entries[:1]


def test_exploration_reveals_rooms_with_their_doors_and_applies_cleanly() -> None:
    scenario = build_scenario(scenario_config("small", seed=2))
    initial, building = scenario.initial, scenario.building
    partners = door_partners(building)
    known_rooms = set(initial.rooms())
    assert len(known_rooms) == scenario.config.initial_rooms
    assert all(partners[p] in known_rooms for p in initial.places if p in partners), "no door into the unknown"
    assert len(initial.boxes) <= scenario.config.initial_boxes
    times = [b.t for b in scenario.batches]
    assert times == sorted(times) and times[-1] <= scenario.config.reveal_s
    final = scene_at(initial, scenario.batches, scenario.config.reveal_s)
    removed = {e.id for b in scenario.batches for e in b.events if isinstance(e, RemovePlace)}
    assert set(final.places) == set(building.places) - removed
    assert len(final.boxes) == len(building.boxes) - sum(
        isinstance(e, RemoveBox) for b in scenario.batches for e in b.events)
    for release in scenario.releases:
        scene = scene_at(initial, scenario.batches, release.t)
        for task in release.tasks:
            assert all(x in scene.places or x in scene.boxes for atom in task.goal for x in atom[1:]), (
                "tasks only use revealed places and boxes")
