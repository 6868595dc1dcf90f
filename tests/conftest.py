"""Shared fixtures: small generated worlds and hand-made ones; the GA's fitness and the history simulator with
their plans checked independently (``independent.check_world_plan``)."""

from __future__ import annotations

import copy
from collections.abc import Iterator
from pathlib import Path

import independent as ind
import pytest

from elvira_pddl.generator import generate_world
from elvira_pddl.world import World

ROOT = Path(__file__).resolve().parents[1]
SHARED_MAPS = ROOT.parent / "shared" / "maps" / "ipa"


def line_world_dict() -> dict:
    """Four places in two rooms on a line, a stack b2 on b1 at p4, robot at p1."""
    return {
        "format": "elvira-world",
        "name": "line",
        "robot": "p1",
        "places": [
            {"id": "p1", "x": 0, "y": 0, "room": "ra", "kind": "room-centre"},
            {"id": "p2", "x": 2, "y": 0, "room": "ra", "kind": "door"},
            {"id": "p3", "x": 3, "y": 0, "room": "rb", "kind": "door"},
            {"id": "p4", "x": 5, "y": 0, "room": "rb", "kind": "room-centre"},
        ],
        "connections": [
            {"a": "p1", "b": "p2", "length": 2.0},
            {"a": "p2", "b": "p3", "length": 1.0},
            {"a": "p3", "b": "p4"},
        ],
        "boxes": [
            {"id": "b1", "colour": "red", "at": "p4"},
            {"id": "b2", "colour": "green", "on": "b1"},
            {"id": "b3", "colour": "green", "at": "p1"},
        ],
    }


@pytest.fixture
def line_dict() -> dict:
    return copy.deepcopy(line_world_dict())


@pytest.fixture
def line_world() -> World:
    return World.from_dict(line_world_dict())


@pytest.fixture(scope="session")
def small_world() -> World:
    """A generated 6-room office with 6 boxes."""
    return generate_world(6, seed=11, n_boxes=6)




@pytest.fixture
def evaluator_plans_checked(monkeypatch) -> Iterator[list]:
    """Every plan the GA's fitness (``HierarchyEvaluator.plan``) reports solved is checked independently on the
    world it planned on, up to ``EVALUATOR_CHECKS`` plans (the first ones: deterministic; a whole GA run
    plans far more, the same way); yields the list of checked plans."""
    from elvira_pddl.optimize.fitness import HierarchyEvaluator

    checked: list = []
    original = HierarchyEvaluator.plan

    def plan(self, hierarchy, task, timeout=None):
        result = original(self, hierarchy, task, timeout)
        if result.solved and len(checked) < EVALUATOR_CHECKS:
            ind.check_world_plan(self.plan_world, task.goal, result.plan, cost=result.cost)
            checked.append(result.plan)
        return result

    monkeypatch.setattr(HierarchyEvaluator, "plan", plan)
    yield checked


@pytest.fixture
def simulator_plans_checked(monkeypatch) -> Iterator[list]:
    """Every plan ``methods.make_planner``'s planners give (the planner of ``history generate``) is checked
    independently on the world and goal it was made for; yields the list of checked plans."""
    from elvira_pddl import methods

    checked: list = []
    original = methods.make_planner
    monkeypatch.setattr(methods, "make_planner",
                        lambda *args, **kwargs: ind.checked_planner(original(*args, **kwargs), checked))
    yield checked


#: how many of the GA's fitness plans ``evaluator_plans_checked`` checks per test
EVALUATOR_CHECKS = 40
