"""``validate_with_up``: unified-planning's sequential plan validator on the boxnav model."""

from __future__ import annotations

import dataclasses

import pytest

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.domains.semantics import InvalidPlan
from elvira_pddl.domains.validate import validate_with_up

PROBLEM = PlanningProblem(
    "v", ("p1", "p2", "p3"), (("p1", "p2", 100), ("p2", "p3", 50)), ("a", "b"), "p1",
    (("a", "p2"),), (("b", "a"),), (("box-at", "a", "p3"), ("on-floor", "a")),
)
PLAN = [
    ("move", "p1", "p2"), ("unstack", "b", "a", "p2"), ("put-down", "b", "p2"), ("pick-up", "a", "p2"),
    ("move", "p2", "p3"), ("put-down", "a", "p3"),
]


@pytest.mark.parametrize("use_costs", [True, False])
def test_a_valid_plan_passes(use_costs):
    validate_with_up(dataclasses.replace(PROBLEM, use_costs=use_costs), PLAN)


def test_a_stacked_box_moves_with_its_stack():
    # box-at holds for b too, so b can be unstacked where the tower is, after carrying nothing
    problem = PlanningProblem("s", ("p1",), (), ("a", "b"), "p1", (("a", "p1"),), (("b", "a"),),
                              (("holding", "b"), ("clear", "a")))
    validate_with_up(problem, [("unstack", "b", "a", "p1")])


def test_an_inapplicable_step_is_reported_with_the_validators_reason():
    plan = [PLAN[0]] + PLAN[3:]  # b is still on a when a is picked up
    with pytest.raises(InvalidPlan, match=r"Preconditions \[clear\(a\)\] of 2-th action instance pick-up\(a, p2\)"):
        validate_with_up(PROBLEM, plan)


def test_a_move_along_a_missing_edge_is_rejected():
    with pytest.raises(InvalidPlan, match=r"move\(p1, p3\) creates an Invalid Action"):
        validate_with_up(PROBLEM, [("move", "p1", "p3")])


def test_an_unreached_goal_is_reported():
    with pytest.raises(InvalidPlan, match=r"Goals .*box-at\(a, p3\)"):
        validate_with_up(PROBLEM, PLAN[:-2])


@pytest.mark.parametrize("step", [("fly", "p1", "p2"), ("move", "p1", "nowhere"), ("move", "p1")])
def test_steps_outside_the_domain_are_rejected(step):
    with pytest.raises(InvalidPlan, match="1-th action .* is not an action of the domain"):
        validate_with_up(PROBLEM, [step])
