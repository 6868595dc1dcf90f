"""The simulator: preconditions, effects, true durations (JSON), and history generation."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from independent import check_world_plan, checked_planner
from worlds import two_rooms as _two_rooms

from elvira_pddl.domains.problem import Action, Atom
from elvira_pddl.edges import edge_key
from elvira_pddl.errors import BadInput, ElviraError, Unsolvable
from elvira_pddl.execution import (
    ExecutionError,
    TrueDurations,
    execute,
    generate_history,
    load_truth,
    save_truth,
)
from elvira_pddl.graphs import to_networkx
from elvira_pddl.history import read_history, task_frequencies, write_history
from elvira_pddl.tasks import Task, goal_holds
from elvira_pddl.world import World


def two_rooms() -> World:
    """Rooms A and B joined by a 10 m corridor a2-b1 and a 14 m detour through the hall h1.

    Boxes: x2 on x1 at a1, y1 at b2; the robot at a1.
    """
    return _two_rooms([
            {"id": "x1", "colour": "red", "at": "a1"}, {"id": "x2", "colour": "red", "on": "x1"},
            {"id": "y1", "colour": "green", "at": "b2"},
        ])


UNIT = TrueDurations(base_speed_mps=0.5, manipulation_s={"pick-up": 8, "put-down": 9, "stack": 11, "unstack": 12})
CARRY_X2 = [
    ("unstack", "x2", "x1", "a1"), ("move", "a1", "a2"), ("move", "a2", "b1"), ("move", "b1", "b2"),
    ("stack", "x2", "y1", "b2"),
]


def navigate(world: World, target: str) -> list[Action]:
    """Fewest-hops route from the robot's place to ``target``."""
    path = nx.shortest_path(to_networkx(world.graph()), world.robot, target)
    return [("move", a, b) for a, b in itertools.pairwise(path)]


def simple_planner(world: World, goal: tuple[Atom, ...]) -> list[Action]:
    """BFS navigation for ``(robot-at p)``; a hand-written plan to put a clear box on another for ``(on b u)``."""
    (atom,) = goal
    if atom[0] == "robot-at":
        return navigate(world, atom[1])
    if atom[0] != "on":
        raise Unsolvable(f"the test planner cannot do {atom}")
    box, under = atom[1], atom[2]
    here = world.box_place(box)
    below = world.boxes[box].on
    take: Action = ("pick-up", box, here) if below is None else ("unstack", box, below, here)
    plan = navigate(world, here) + [take]
    moved = world.with_changes(robot=here)
    return plan + navigate(moved, world.box_place(under)) + [("stack", box, under, world.box_place(under))]


# --------------------------------------------------------------------- effects
def test_navigation_moves_robot_and_times_moves_exactly() -> None:
    world = two_rooms()
    run = execute(world, navigate(world, "b2"), UNIT)
    assert run.world.robot == "b2" and world.robot == "a1"
    check_world_plan(world, [("robot-at", "b2")], navigate(world, "b2"))
    assert run.durations == pytest.approx([8.0, 20.0, 8.0])
    assert run.total_s == pytest.approx(36.0)
    assert run.world.version == world.version + 1


def test_edge_factor_slows_that_edge_in_both_directions() -> None:
    world = two_rooms()
    truth = TrueDurations(edge_factors={edge_key("b1", "a2"): 0.25})
    there = execute(world, [("move", "a1", "a2"), ("move", "a2", "b1")], truth)
    back = execute(there.world, [("move", "b1", "a2")], truth)
    assert there.durations == pytest.approx([8.0, 80.0])
    assert back.durations == pytest.approx([80.0])


def test_stacking_plan_moves_boxes() -> None:
    world = two_rooms()
    run = execute(world, CARRY_X2, UNIT)
    boxes = run.world.boxes
    assert boxes["x2"].on == "y1" and boxes["x2"].at is None
    assert boxes["x1"].at == "a1" and boxes["y1"].at == "b2"
    assert run.world.box_place("x2") == "b2" and run.world.robot == "b2"
    assert world.boxes["x2"].on == "x1"  # the input world is untouched
    assert run.durations[0] == 12.0 and run.durations[-1] == 11.0
    assert goal_holds(run.world, [("on", "x2", "y1"), ("clear", "x1"), ("robot-at", "b2")])
    check_world_plan(world, [("on", "x2", "y1"), ("clear", "x1"), ("robot-at", "b2")], CARRY_X2)


def test_pick_up_and_put_down() -> None:
    plan = CARRY_X2[:1] + [("put-down", "x2", "a1"), ("pick-up", "x1", "a1"), ("move", "a1", "a2"),
                           ("put-down", "x1", "a2")]
    run = execute(two_rooms(), plan, UNIT)
    assert run.world.boxes["x1"].at == "a2" and run.world.boxes["x2"].at == "a1"
    check_world_plan(two_rooms(), [("box-at", "x1", "a2"), ("box-at", "x2", "a1"), ("on-floor", "x2")], plan)
    assert run.world.boxes["x2"].on is None and run.durations == pytest.approx([12.0, 9.0, 8.0, 8.0, 9.0])


def test_empty_plan_returns_the_world_unchanged() -> None:
    world = two_rooms()
    run = execute(world, [], UNIT)
    assert run.world is world and run.durations == [] and run.total_s == 0


def test_noise_is_seeded_and_optional() -> None:
    world = two_rooms()
    noisy = TrueDurations(noise=0.2)
    plan = navigate(world, "b2")
    a = execute(world, plan, noisy, np.random.default_rng(3)).durations
    b = execute(world, plan, noisy, np.random.default_rng(3)).durations
    assert a == b
    assert a != pytest.approx([8.0, 20.0, 8.0])
    assert execute(world, plan, noisy).durations == pytest.approx([8.0, 20.0, 8.0])
    assert all(d > 0 for d in a)


# --------------------------------------------------------------------- preconditions
@pytest.mark.parametrize(
    ("plan", "step", "reason"),
    [
        ([("move", "a2", "b1")], 0, "the robot is at 'a1', not 'a2'"),
        ([("move", "a1", "b1")], 0, "no connection between 'a1' and 'b1'"),
        ([("pick-up", "x1", "a1")], 0, "box 'x1' is under 'x2'"),
        ([("pick-up", "x2", "a1")], 0, "box 'x2' is not on the floor at 'a1'"),
        ([("unstack", "x2", "x1", "a1"), ("unstack", "x1", "x2", "a1")], 1, "the hand holds 'x2'"),
        ([("unstack", "x1", "x2", "a1")], 0, "box 'x1' is not on 'x2'"),
        ([("stack", "x2", "x1", "a1")], 0, "the robot does not hold 'x2'"),
        ([("put-down", "x2", "a1")], 0, "the robot does not hold 'x2'"),
        ([("unstack", "x2", "x1", "a1"), ("stack", "x2", "y1", "a1")], 1, "box 'y1' is not at 'a1'"),
        ([("unstack", "x2", "x1", "a1"), ("put-down", "x2", "a1"), ("pick-up", "x1", "a1"),
          ("stack", "x1", "x1", "a1")], 3, "box 'x1' cannot go on itself"),
        ([("move", "a1", "a2"), ("pick-up", "x2", "a1")], 1, "the robot is at 'a2', not 'a1'"),
        ([("fly", "a1", "b2")], 0, "unknown action"),
        ([("move", "a1")], 0, "move takes 2 arguments (location location), got 1"),
        ([("move", "a1", "zz")], 0, "unknown place 'zz'"),
        ([("pick-up", "a1", "a1")], 0, "unknown box 'a1'"),
    ],
)
def test_inapplicable_action_raises(plan: list[Action], step: int, reason: str) -> None:
    with pytest.raises(ExecutionError) as info:
        execute(two_rooms(), plan, UNIT)
    message = str(info.value)
    assert reason in message and f"step {step + 1} " in message and "\n" not in message
    assert info.value.step == step
    assert len(info.value.execution.actions) == step
    assert isinstance(info.value, ElviraError)


def test_stack_onto_covered_box_fails() -> None:
    world = two_rooms()
    fetch_y1 = navigate(world, "b2") + [("pick-up", "y1", "b2")]
    back = [("move", "b2", "b1"), ("move", "b1", "a2"), ("move", "a2", "a1")]
    with pytest.raises(ExecutionError, match="step 8 .*box 'x1' is under 'x2'"):
        execute(world, fetch_y1 + back + [("stack", "y1", "x1", "a1")], UNIT)


def test_failure_keeps_the_executed_prefix_and_puts_the_held_box_down() -> None:
    plan = [("unstack", "x2", "x1", "a1"), ("move", "a1", "a2"), ("move", "a2", "b2")]
    with pytest.raises(ExecutionError) as info:
        execute(two_rooms(), plan, UNIT)
    done = info.value.execution
    assert done.actions == plan[:2] and done.durations == pytest.approx([12.0, 8.0])
    assert done.world.robot == "a2" and done.world.boxes["x2"].at == "a2"


def test_plan_ending_with_a_box_in_the_hand_is_an_error() -> None:
    with pytest.raises(ExecutionError, match="ends holding box 'x2'") as info:
        execute(two_rooms(), CARRY_X2[:2], UNIT)
    assert info.value.step == 2 and info.value.execution.world.boxes["x2"].at == "a2"


# --------------------------------------------------------------------- the truth
def test_random_truth_ranges_and_json_round_trip(tmp_path) -> None:
    world = two_rooms()
    truth = TrueDurations.random(world, np.random.default_rng(1), slow_edges=2)
    factors = sorted(truth.edge_factors.values())
    assert len(factors) == len(world.connections)
    assert all(0.2 <= f <= 0.3 for f in factors[:2]) and all(0.5 <= f <= 1.5 for f in factors[2:])
    assert all(8 <= s <= 15 for s in truth.manipulation_s.values()) and truth.base_speed_mps == 0.5
    assert TrueDurations.from_dict(truth.to_dict()) == truth
    save_truth(truth, tmp_path / "truth.json")
    assert load_truth(tmp_path / "truth.json") == truth
    assert TrueDurations.random(world, np.random.default_rng(1), slow_edges=2) == truth
    assert TrueDurations.random(world, np.random.default_rng(2), slow_edges=2) != truth


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        ({"format": "other"}, "not a truth file"),
        ({"format": "elvira-truth", "base_speed_mps": 0}, "base_speed_mps must be a finite number > 0"),
        ({"format": "elvira-truth", "noise": -1}, "'noise'"),
        ({"format": "elvira-truth", "manipulation_s": {"juggle": 3}}, "unknown manipulation 'juggle'"),
        ({"format": "elvira-truth", "edge_factors": [{"a": "p1", "b": "p2", "factor": -2}]}, "edge_factors[0]"),
        ({"format": "elvira-truth", "edge_factors": [{"a": "p1"}]}, "needs string 'a' and 'b'"),
    ],
)
def test_bad_truth_is_rejected(data: dict, reason: str) -> None:
    with pytest.raises(BadInput) as info:
        TrueDurations.from_dict(data)
    assert reason in str(info.value)


def test_load_truth_reports_unreadable_file(tmp_path) -> None:
    (tmp_path / "t.json").write_text("{", encoding="utf-8")
    with pytest.raises(BadInput, match="not valid JSON"):
        load_truth(tmp_path / "t.json")
    with pytest.raises(BadInput, match="cannot read"):
        load_truth(tmp_path / "missing.json")


# --------------------------------------------------------------------- history generation
TASKS = [
    Task("to-b2", (("robot-at", "b2"),), 2.0),
    Task("to-a1", (("robot-at", "a1"),), 2.0),
    Task("x2-on-y1", (("on", "x2", "y1"),), 1.0),
]


def test_generate_history_is_seeded_and_consistent(tmp_path) -> None:
    world, truth = two_rooms(), TrueDurations.random(two_rooms(), np.random.default_rng(5))
    checked: list = []  # every plan the runs execute, checked independently on the world it was made for
    records = generate_history(world, TASKS, 40, np.random.default_rng(9), checked_planner(simple_planner, checked),
                               truth, start_t=1000.0, gap_s=60.0)
    again = generate_history(world, TASKS, 40, np.random.default_rng(9), simple_planner, truth,
                             start_t=1000.0, gap_s=60.0)
    assert records == again and len(records) == 40
    assert records[0].t == 1000.0
    for before, after in itertools.pairwise(records):
        assert after.t == pytest.approx(before.t + before.duration_s + 60.0)
    assert {r.outcome for r in records} == {"success"}
    assert len(checked) == sum(bool(r.actions) for r in records) > 0
    stacked = [r for r in records if r.task == "x2-on-y1"]
    assert stacked[0].actions and [a.action[0] for a in stacked[0].actions][-1] == "stack"
    assert all(not r.actions for r in stacked[1:])  # the goal holds from then on
    frequencies = task_frequencies(records)
    assert frequencies[(("robot-at", "b2"),)] == pytest.approx(0.4, abs=0.2)
    write_history(tmp_path / "h.jsonl", records)
    read = read_history(tmp_path / "h.jsonl")
    assert read.problems == [] and [r.task for r in read.records] == [r.task for r in records]


def test_generate_history_follows_frequencies() -> None:
    tasks = [Task("often", (("robot-at", "b2"),), 9.0), Task("rare", (("robot-at", "a1"),), 1.0)]
    records = generate_history(two_rooms(), tasks, 200, np.random.default_rng(0), simple_planner, UNIT)
    share = sum(r.task == "often" for r in records) / len(records)
    assert 0.8 < share < 0.97


def test_generate_history_logs_aborted_and_failed_runs() -> None:
    tasks = [Task("cannot", (("clear", "x1"),)), Task("never", (("robot-at", "b2"),), 0.0)]
    records = generate_history(two_rooms(), tasks, 3, np.random.default_rng(0), simple_planner, UNIT)
    assert [r.outcome for r in records] == ["aborted"] * 3 and all(not r.actions for r in records)
    assert records[1].t == pytest.approx(300.0)

    def bad_planner(world: World, goal: tuple[Atom, ...]) -> list[Action]:
        return [("move", world.robot, "a2"), ("move", "a2", "b2")]

    (record,) = generate_history(two_rooms(), [TASKS[0]], 1, np.random.default_rng(0), bad_planner, UNIT)
    assert record.outcome == "failure" and [a.action for a in record.actions] == [("move", "a1", "a2")]

    def wrong_planner(world: World, goal: tuple[Atom, ...]) -> list[Action]:
        return [("move", "a1", "a2")]

    (record,) = generate_history(two_rooms(), [TASKS[0]], 1, np.random.default_rng(0), wrong_planner, UNIT)
    assert record.outcome == "failure" and len(record.actions) == 1


def test_generate_history_rejects_bad_arguments() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(BadInput, match="frequency > 0"):
        generate_history(two_rooms(), [Task("z", (("robot-at", "b2"),), 0.0)], 1, rng, simple_planner, UNIT)
    with pytest.raises(BadInput, match="runs must be >= 0"):
        generate_history(two_rooms(), TASKS, -1, rng, simple_planner, UNIT)
    assert generate_history(two_rooms(), [], 0, rng, simple_planner, UNIT) == []
