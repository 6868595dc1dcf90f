"""HPWA on scene-graph PDDL: plans valid on the original, unpruned problem (unified-planning's validator)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import taskography
from toy import problem, write

from elvira_pddl.pddl.planning import Method, load, plan_loaded, pruned_problem
from elvira_pddl.pddl.validate import validate_pddl_plan
from elvira_pddl.planner.base import PlanStatus


@pytest.mark.parametrize("folder,index", [("tiny10", 5), ("medium10", 11), ("tiny1", 2), ("medium1", 9)])
def test_taskography_hpwa_plans_are_valid(folder: str, index: int) -> None:
    domain, prob = taskography(folder, index)
    loaded = load(domain, prob)
    assert loaded.graph is not None  # the built-in mapping applies
    result = plan_loaded(loaded, Method.HPWA, timeout=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.method == "hpwa" and len(result.calls) > 1
    validate_pddl_plan(domain, prob, result.plan)
    assert result.plan_text().splitlines()[-1] == f"; cost = {len(result.plan)} (unit cost)"


def test_taskography_flat_is_valid() -> None:
    domain, prob = taskography("tiny1", 7)
    result = plan_loaded(load(domain, prob), Method.FLAT, timeout=120)
    assert result.solved and result.method == "flat" and len(result.calls) == 1
    validate_pddl_plan(domain, prob, result.plan)


def test_pruned_problem_keeps_a_plan(tmp_path: Path) -> None:
    domain, prob = taskography("medium10", 4)
    loaded = load(domain, prob)
    pruned, _ = pruned_problem(loaded, timeout=60)
    assert len(pruned.objects) < len(loaded.problem.objects)
    assert set(pruned.goal_pos) == set(loaded.problem.goal_pos)
    from elvira_pddl.pddl.hpwa import plan_flat

    again = plan_flat(loaded.domain, pruned, timeout=120)
    assert again.solved
    validate_pddl_plan(domain, prob, again.plan)  # a plan of the pruned problem is one of the original


def test_toy_hpwa_with_a_mapping_file(tmp_path: Path) -> None:
    d, p, m = write(tmp_path, problem(6, 3, [(0, 1, 5, 2), (5, 1, 0, 2), (2, 2, 3, 1)], robot=(3, 1)))
    result = plan_loaded(load(d, p, m), Method.HPWA, timeout=60)
    assert result.solved and result.method == "hpwa"
    assert {c.level for c in result.calls} == {0, 1}
    validate_pddl_plan(d, p, result.plan)
    flat = plan_loaded(load(d, p, m), Method.FLAT, timeout=60)
    validate_pddl_plan(d, p, flat.plan)
    assert len(result.plan) <= 1.25 * len(flat.plan)


def test_widening_recovers_what_the_abstraction_loses(tmp_path: Path) -> None:
    """A second, sealed door of r2 makes the whole room look sealed once spots collapse: abstract planning fails,
    and HPWA still finds the plan (by widening down to the whole problem)."""
    text = problem(4, 3, [(0, 1, 3, 1)]).replace("(door s2_0)", "(door s2_0) (door s2_2) (sealed s2_2)")
    d, p, m = write(tmp_path, text)
    result = plan_loaded(load(d, p, m), Method.HPWA, timeout=60)
    assert result.solved, result.message
    assert any(c.status != "solved" for c in result.calls) and result.calls[-1].level == 0
    validate_pddl_plan(d, p, result.plan)


def test_unsolvable(tmp_path: Path) -> None:
    d, p, m = write(tmp_path, problem(3, 2, [(0, 1, 2, 1)], sealed=((2, 0),)))
    result = plan_loaded(load(d, p, m), Method.HPWA, timeout=60)
    assert result.status is PlanStatus.UNSOLVABLE and result.plan == []


def test_without_a_mapping_hpwa_plans_flat(tmp_path: Path) -> None:
    d, p, _ = write(tmp_path, problem(2, 2, [(0, 1, 1, 1)]))
    result = plan_loaded(load(d, p), Method.HPWA, timeout=60)
    assert result.solved and result.method == "flat" and "no scene mapping" in result.message
    validate_pddl_plan(d, p, result.plan)
