"""The execution-cost model: defaults, averages, shrinkage, JSON, and learning a slow corridor."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from worlds import two_rooms as _two_rooms

from elvira_pddl.costmodel import (
    DEFAULT_MANIPULATION_S,
    DEFAULT_SECONDS_PER_METRE,
    ExecutionCostModel,
    load_cost_model,
    save_cost_model,
)
from elvira_pddl.domains.problem import Action, Atom
from elvira_pddl.edges import edge_key
from elvira_pddl.errors import BadInput, Unsolvable
from elvira_pddl.execution import TrueDurations, generate_history
from elvira_pddl.graphs import to_networkx
from elvira_pddl.history import ActionRecord, HistoryRecord
from elvira_pddl.tasks import Task
from elvira_pddl.world import World

DIRECT = [("move", "a2", "b1")]
DETOUR = [("move", "a2", "h1"), ("move", "h1", "b1")]


def two_rooms() -> World:
    """Rooms A and B joined by a 10 m corridor a2-b1 and a 14 m detour a2-h1-b1 through the hall."""
    return _two_rooms([{"id": "x1", "colour": "red", "at": "a1"}])


def record(*steps: tuple[Action, float], t: float = 0.0, outcome: str = "success") -> HistoryRecord:
    return HistoryRecord(t, "task", (("robot-at", "b2"),), tuple(ActionRecord(a, d) for a, d in steps), outcome)


def bfs_planner(world: World, goal: tuple[Atom, ...]) -> list[Action]:
    """Fewest-hops navigation (it always takes the direct corridor); nothing else."""
    (atom,) = goal
    if atom[0] != "robot-at":
        raise Unsolvable("navigation only")
    path = nx.shortest_path(to_networkx(world.graph()), world.robot, atom[1])
    return [("move", a, b) for a, b in itertools.pairwise(path)]


def test_defaults_without_data() -> None:
    model = ExecutionCostModel.learn([], two_rooms())
    assert model.seconds_per_metre == DEFAULT_SECONDS_PER_METRE == 2.0
    assert model.edge_seconds("a2", "b1") == pytest.approx(20.0)
    assert model.action_seconds(("pick-up", "x1", "a1")) == DEFAULT_MANIPULATION_S == 10.0
    assert model.estimate(DIRECT + [("stack", "x1", "x2", "b1")]) == pytest.approx(30.0)
    assert model.estimate(DIRECT) < model.estimate(DETOUR)  # by length alone the corridor wins


def test_manipulation_is_averaged_per_kind() -> None:
    records = [
        record((("pick-up", "x1", "a1"), 8.0), (("put-down", "x1", "a1"), 20.0)),
        record((("pick-up", "x1", "a1"), 12.0), outcome="failure"),
    ]
    model = ExecutionCostModel.learn(records, two_rooms())
    assert model.action_seconds(("pick-up", "x1", "a1")) == pytest.approx(10.0)
    assert model.action_seconds(("put-down", "x1", "a1")) == pytest.approx(20.0)
    assert model.action_seconds(("unstack", "x1", "x2", "a1")) == DEFAULT_MANIPULATION_S


def test_global_speed_is_a_robust_average_and_edges_are_shrunk() -> None:
    moves = [(("move", "a1", "a2"), 12.0)] * 5 + [(("move", "b2", "b1"), 12.0)] * 4  # 3 s/m
    slow = [(("move", "a2", "b1"), 100.0)]  # 10 s/m once
    model = ExecutionCostModel.learn([record(*moves, *slow)], two_rooms(), pseudo_count=3.0)
    assert model.seconds_per_metre == pytest.approx(3.0)  # the median ignores the outlier
    assert model.move_samples == 10
    assert model.edge_seconds("b1", "a2") == pytest.approx((1 * 100.0 + 3 * 30.0) / 4)
    assert model.edge_seconds("a2", "h1") == pytest.approx(21.0)  # never driven: the prior
    assert model.edge_seconds("a1", "a2") == pytest.approx((5 * 12.0 + 3 * 12.0) / 8)


def test_moves_off_the_world_are_ignored_and_counted() -> None:
    model = ExecutionCostModel.learn([record((("move", "a1", "zz"), 5.0), (("move", "a1", "a2"), 4.0))],
                                     two_rooms())
    assert model.ignored_moves == 1 and model.move_samples == 1
    assert model.seconds_per_metre == pytest.approx(1.0)


def test_zero_pseudo_count_uses_the_edge_average() -> None:
    model = ExecutionCostModel.learn([record((("move", "a2", "b1"), 70.0))], two_rooms(), pseudo_count=0)
    assert model.edge_seconds("a2", "b1") == pytest.approx(70.0)
    with pytest.raises(BadInput, match="pseudo-count"):
        ExecutionCostModel.learn([], two_rooms(), pseudo_count=-1)


@pytest.mark.parametrize(
    ("plan", "reason"),
    [
        ([("move", "a1", "b2")], "no connection between 'a1' and 'b2'"),
        ([("move", "a1")], "move takes 2 arguments"),
        ([("fly", "a1", "b2")], "unknown action 'fly'"),
    ],
)
def test_estimate_rejects_bad_plans(plan: list[Action], reason: str) -> None:
    with pytest.raises(BadInput) as info:
        ExecutionCostModel.learn([], two_rooms()).estimate(plan)
    assert reason in str(info.value)


def test_json_round_trip(tmp_path) -> None:
    world = two_rooms()
    model = ExecutionCostModel.learn(
        [record((("move", "a2", "b1"), 70.0), (("pick-up", "x1", "b1"), 9.0), (("move", "a1", "q"), 1.0))],
        world)
    again = ExecutionCostModel.from_dict(model.to_dict(), world)
    assert again == model
    save_cost_model(model, tmp_path / "cost.json")
    loaded = load_cost_model(tmp_path / "cost.json", world)
    assert loaded == model and loaded.estimate(DETOUR + DIRECT) == model.estimate(DETOUR + DIRECT)


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        ({"format": "nope"}, "not a cost model"),
        ({"format": "elvira-costmodel", "seconds_per_metre": -1}, "'seconds_per_metre' must be"),
        ({"format": "elvira-costmodel", "edges": [{"a": "a1", "b": "a2", "n": 0, "mean_s": 1}]}, "'n' must be"),
        ({"format": "elvira-costmodel", "edges": [{"a": "a1", "b": "a2", "n": 2}]}, "missing key 'mean_s'"),
        ({"format": "elvira-costmodel", "edges": [{"a": 3}]}, "needs string 'a' and 'b'"),
        ({"format": "elvira-costmodel", "manipulation": {"move": {"n": 1, "mean_s": 1}}}, "unknown manipulation"),
    ],
)
def test_bad_model_json_is_rejected(data: dict, reason: str) -> None:
    with pytest.raises(BadInput) as info:
        ExecutionCostModel.from_dict(data, two_rooms())
    assert reason in str(info.value)


def test_model_learns_a_slow_corridor_and_prefers_the_detour() -> None:
    world = two_rooms()
    truth = TrueDurations.random(world, np.random.default_rng(11), noise=0.1, slow_edges=0)
    corridor = edge_key("a2", "b1")
    truth.edge_factors[corridor] = 0.25  # four times slower than the base speed
    tasks = [
        Task("to-b2", (("robot-at", "b2"),), 1.0),
        Task("to-a1", (("robot-at", "a1"),), 1.0),
        Task("to-h1", (("robot-at", "h1"),), 0.4),
    ]
    records = generate_history(world, tasks, 80, np.random.default_rng(4), bfs_planner, truth)
    model = ExecutionCostModel.learn(records, world)

    true_corridor = truth.move_seconds("a2", "b1", 10.0)
    assert true_corridor == pytest.approx(80.0)
    assert model.edges[corridor].n >= 20
    assert model.edge_seconds("a2", "b1") == pytest.approx(true_corridor, rel=0.15)
    assert model.edge_seconds("b1", "a2") == model.edge_seconds("a2", "b1")
    true_detour = truth.move_seconds("a2", "h1", 7.0) + truth.move_seconds("h1", "b1", 7.0)
    assert model.estimate(DETOUR) == pytest.approx(true_detour, rel=0.3)
    assert model.estimate(DETOUR) < model.estimate(DIRECT)
