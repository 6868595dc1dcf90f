"""The robot's missions: segments, re-planning when an action vanished, and the operator's restore.

The missions' planners are wrapped by ``independent.checked_planner``: every plan a mission is given is checked
independently on the world and goal it was made for.
"""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from independent import checked_planner
from worlds import two_rooms as _two_rooms

from elvira_pddl.domains.problem import Action, Atom
from elvira_pddl.execution.truth import TrueDurations
from elvira_pddl.graphs import to_networkx
from elvira_pddl.hierarchy.builders import flat_hierarchy
from elvira_pddl.lifelong.events import MoveBox, RemoveConnection, apply_event, apply_events
from elvira_pddl.lifelong.robot import MAX_PLANS, Mission, advance, restore_events, segment_length, vanished
from elvira_pddl.methods import plan_task
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.tasks import Task, goal_holds
from elvira_pddl.world import World


def two_rooms() -> World:
    """Rooms A and B joined by a 10 m corridor a2-b1 and a 14 m detour through the hall h1; x2 on x1 at a1."""
    return _two_rooms([{"id": "x1", "colour": "red", "at": "a1"}, {"id": "x2", "colour": "red", "on": "x1"},
                  {"id": "y1", "colour": "green", "at": "b2"}])


def _shortest_route(world: World, goal: tuple[Atom, ...]) -> list[Action] | None:
    """A navigation-only planner: the shortest path to the goal's place."""
    path = nx.shortest_path(to_networkx(world.graph()), world.robot, goal[0][1], weight="length")
    return [("move", a, b) for a, b in itertools.pairwise(path)]


def _fast_downward(world: World, goal: tuple[Atom, ...]) -> list[Action] | None:
    result = plan_task(world, goal, get_engine("fast"), flat_hierarchy(world), "flat", validate=False)
    return result.plan if result.solved else None


shortest_route = checked_planner(_shortest_route)
fast_downward = checked_planner(_fast_downward)


TRUTH = TrueDurations()  # 0.5 m/s everywhere, 10 s per manipulation, no noise


def run(mission: Mission, world: World, planner, events_after_first: list | None = None) -> tuple[str, World]:
    """Advance the mission to its end, applying ``events_after_first`` after the first segment as the
    simulation's anchoring loop would (marking the mission when its plan lost something)."""
    rng = np.random.default_rng(0)
    for step in itertools.count():
        result = advance(mission, world, planner, TRUTH, rng)
        world = result.world
        if result.outcome is not None:
            return result.outcome, world
        if step == 0 and events_after_first:
            world = apply_events(world, events_after_first)
            mission.needs_replan = vanished(world, mission.plan)
    raise AssertionError


def test_segments_are_single_moves_or_whole_manipulations() -> None:
    plan = [("move", "a", "b"), ("unstack", "x2", "x1", "b"), ("move", "b", "c"), ("put-down", "x2", "c"),
            ("pick-up", "x1", "c"), ("stack", "x1", "y1", "c")]
    assert segment_length(plan) == 1
    assert segment_length(plan[1:]) == 3
    assert segment_length(plan[4:]) == 2


def test_vanished_actions(line_world: World) -> None:
    plan = [("move", "p1", "p2"), ("move", "p2", "p3"), ("pick-up", "b3", "p1")]
    assert not vanished(line_world, plan)
    assert vanished(apply_event(line_world, RemoveConnection("p2", "p3")), plan)
    assert vanished(line_world, [("move", "p1", "p9")])


def test_a_plan_in_flight_is_replanned_when_its_corridor_vanished() -> None:
    world = two_rooms()
    task = Task("go-b2", (("robot-at", "b2"),))
    undisturbed = Mission(task, 0.0, world.version)
    outcome, _ = run(undisturbed, world, shortest_route)
    assert outcome == "success" and undisturbed.plans == 1
    assert [a[2] for a in (r.action for r in undisturbed.done)] == ["a2", "b1", "b2"]

    mission = Mission(task, 0.0, world.version)
    outcome, end = run(mission, world, shortest_route, [RemoveConnection("a2", "b1")])
    assert outcome == "success" and end.robot == "b2"
    assert mission.plans == 2, "re-planned once"
    assert [r.action for r in mission.done] == [("move", "a1", "a2"), ("move", "a2", "h1"), ("move", "h1", "b1"),
                                                ("move", "b1", "b2")]
    assert mission.record(outcome).duration_s == pytest.approx((4 + 7 + 7 + 4) / 0.5)


def test_an_inapplicable_segment_is_replanned_and_the_mission_succeeds() -> None:
    world = World.from_dict({**two_rooms().to_dict(), "robot": "b2"})
    task = Task("stack", (("on", "x1", "y1"),))
    mission = Mission(task, 0.0, world.version)
    first = advance(mission, world, fast_downward, TRUTH, np.random.default_rng(0))
    assert first.outcome is None and mission.plans == 1
    assert [r.action[0] for r in mission.done] == ["pick-up", "move", "move", "move", "put-down"]
    assert mission.plan[0] == ("unstack", "x2", "x1", "a1")
    # someone takes x2 (on x1) away to room B: the planned unstack no longer applies, though nothing the plan
    # names has vanished
    moved = apply_event(first.world, MoveBox("x2", at="b2"))
    assert not vanished(moved, mission.plan)
    outcome, end = run(mission, moved, fast_downward)
    assert outcome == "success" and goal_holds(end, task.goal)
    assert mission.plans == 2


def test_a_mission_gives_up_after_max_plans() -> None:
    world = two_rooms()
    mission = Mission(Task("go-b2", (("robot-at", "b2"),)), 0.0, world.version, plans=MAX_PLANS)
    assert advance(mission, world, shortest_route, TRUTH, np.random.default_rng(0)).outcome == "failure"
    assert Mission(mission.task, 0.0, 0).record("aborted").outcome == "aborted"
    never = Mission(mission.task, 0.0, world.version)
    assert advance(never, world, lambda w, g: None, TRUTH, np.random.default_rng(0)).outcome == "aborted"


def test_mission_json_round_trip() -> None:
    world = two_rooms()
    mission = Mission(Task("go-b2", (("robot-at", "b2"),), 0.5), 12.0, 3)
    advance(mission, world, shortest_route, TRUTH, np.random.default_rng(0))
    assert Mission.from_dict(mission.to_dict()) == mission


@pytest.mark.parametrize("seed", range(6))
def test_restore_puts_every_box_back(seed: int) -> None:
    scene = World.from_dict({
        "name": "store", "robot": "p1",
        "places": [{"id": f"p{i}", "x": float(i), "y": 0.0, "room": "r"} for i in range(1, 4)],
        "connections": [{"a": "p1", "b": "p2"}, {"a": "p2", "b": "p3"}],
        "boxes": [{"id": "b1", "colour": "red", "at": "p1"}, {"id": "b2", "colour": "red", "on": "b1"},
                  {"id": "b3", "colour": "red", "on": "b2"}, {"id": "b4", "colour": "red", "at": "p3"},
                  {"id": "b5", "colour": "red", "on": "b4"}],
    })
    rng = np.random.default_rng(seed)
    world = scene
    for _ in range(8):  # random clear-box moves: what a robot might leave behind
        covered = {b.on for b in world.boxes.values() if b.on is not None}
        clear = sorted(set(world.boxes) - covered)
        box = clear[int(rng.integers(len(clear)))]
        targets = [b for b in clear if b != box]
        if targets and rng.random() < 0.5:
            world = apply_event(world, MoveBox(box, on=targets[int(rng.integers(len(targets)))]))
        else:
            world = apply_event(world, MoveBox(box, at=f"p{int(rng.integers(1, 4))}"))
    events = restore_events(world, scene)
    restored = apply_events(world, events)
    assert restored.boxes == scene.boxes
    assert restore_events(scene, scene) == []
