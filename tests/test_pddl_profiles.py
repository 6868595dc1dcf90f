"""Every PDDL export profile read by every PDDL tool in the test environment, at every level of two hierarchies
over four worlds (including one whose ids need sanitising), with a plan checked wherever the tool can check one.

What each tool must do with each profile (README, "PDDL profiles"):

| tool                     | costs                        | fixed-costs              | strips              |
|--------------------------|------------------------------|--------------------------|---------------------|
| unified-planning         | reads (no validator: UNDEFINED_INITIAL_NUMERIC) | reads, validates with costs | reads, validates |
| tarski                   | reads                        | reads                    | reads, validates    |
| the ``pddl`` package     | rejects (needs :numeric-fluents) | reads                | reads               |
| pyperplan                | -                            | -                        | reads, validates    |
| Fast Downward            | solves                       | solves, same cost        | solves              |
| PDDLGym (if installed)   | -                            | -                        | reads               |

The plan checked is Fast Downward's (our ``fast`` engine) for the level's problem, in the profile's actions.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
import warnings
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

from elvira_pddl.atoms import MANIPULATION_COST
from elvira_pddl.domains.compile import compile_level
from elvira_pddl.domains.pddl import PddlProfile, export_pddl, plan_from_profile
from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.generator import generate_world
from elvira_pddl.hierarchy.builders import resolve_hierarchy
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.tasks import load_tasks, parse_atom
from elvira_pddl.world import World, load_world

if str(Path(__file__).parent) not in sys.path:
    sys.path.insert(0, str(Path(__file__).parent))
import independent as ind
from worlds import ODD

ROOT = Path(__file__).resolve().parents[1]


@cache
def world(name: str) -> World:
    if name == "odd":
        return World.from_dict(ODD, "odd")
    if name == "generated":
        return generate_world(6, 103, 26, 4)
    return load_world(ROOT / "problems" / f"{name}.json")


def goals(name: str) -> dict[str, tuple]:
    w = world(name)
    if name == "odd":
        return {"fetch": (("box-at", "Box 1", "at"),), "goto": (("robot-at", "Lab(1) centre"),)}
    if name == "generated":
        return {"stack": (parse_atom("(on b4 b1)", w),)}
    tasks = load_tasks(ROOT / "problems" / f"{name}-tasks.json", w)
    return {t.name.split("-")[0]: t.goal for t in tasks}


def _cases() -> list[tuple[str, str, int, str]]:
    """Every level of both hierarchies over each world, each with one of the world's tasks in turn (the
    largest world: the rooms hierarchy only)."""
    cases = []
    for name in ("tiny", "odd", "generated", "elvira-start"):
        names = list(goals(name))
        for spec in ("rooms",) if name == "elvira-start" else ("rooms", "groups"):
            depth = resolve_hierarchy(world(name), spec).depth
            for level in range(depth):
                cases.append((name, spec, level, names[(level + len(cases)) % len(names)]))
    return cases


CASES = _cases()


@dataclass(frozen=True)
class Export:
    problem: PlanningProblem
    plan: list[tuple[str, ...]]
    cost: int
    texts: dict[PddlProfile, tuple[str, str]]

    def profile_plan(self, profile: PddlProfile) -> list[tuple[str, ...]]:
        """The plan in the actions of ``profile`` (fixed-costs moves are named by their cost)."""
        if profile is not PddlProfile.FIXED_COSTS:
            return self.plan
        cost = {}
        for a, b, c in self.problem.edges:
            cost[(a, b)] = cost[(b, a)] = c
        return [(f"move-{cost[s[1], s[2]]}", *s[1:]) if s[0] == "move" else s for s in self.plan]


@cache
def export(case: tuple[str, str, int, str]) -> Export:
    name, spec, level, goal = case
    w = world(name)
    compiled = compile_level(w, resolve_hierarchy(w, spec), level, goals(name)[goal], use_costs=True)
    result = get_engine("fast").solve(compiled.problem, 120)
    assert result.solved, (case, result.message)
    cost = {}
    for a, b, c in compiled.problem.edges:
        cost[(a, b)] = cost[(b, a)] = c
    total = sum(cost[s[1], s[2]] if s[0] == "move" else MANIPULATION_COST for s in result.plan)
    texts = {p: export_pddl(compiled.problem, p) for p in PddlProfile}
    return Export(compiled.problem, list(result.plan), total, texts)


def case_id(case: tuple[str, str, int, str]) -> str:
    return "{}-{}-L{}-{}".format(*case)


# --------------------------------------------------------------------------- unified-planning
def _up_problem(domain: str, problem: str):
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import get_environment

    get_environment().credits_stream = None
    return PDDLReader().parse_problem_string(domain, problem)


def _up_validate(model, steps: list[tuple[str, ...]]):
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.plans import ActionInstance, SequentialPlan
    from unified_planning.shortcuts import PlanValidator

    actions = [ActionInstance(model.action(s[0]), tuple(model.object(x) for x in s[1:])) for s in steps]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "cannot establish whether ... can validate" would be a failure
        with PlanValidator(problem_kind=model.kind) as validator:
            result = validator.validate(model, SequentialPlan(actions))
    assert result.status is ValidationResultStatus.VALID, [m.message for m in result.log_messages or ()]
    return result


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_unified_planning_reads_every_profile_and_validates_two(case):
    ex = export(case)
    for profile, (domain, problem) in ex.texts.items():
        model = _up_problem(domain, problem)
        assert {o.name for o in model.all_objects} == set(ex.problem.locations) | set(ex.problem.boxes)
        if profile is PddlProfile.COSTS:
            # why the costs profile cannot be validated: distance is undefined between unconnected locations
            assert "UNDEFINED_INITIAL_NUMERIC" in model.kind.features
            continue
        result = _up_validate(model, ex.profile_plan(profile))
        if profile is PddlProfile.FIXED_COSTS:
            assert list(result.metric_evaluations.values()) == [ex.cost]  # the same cost as the costs profile
        else:
            assert not model.quality_metrics


# --------------------------------------------------------------------------- tarski, pyperplan, pddl, PDDLGym
@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_tarski_reads_every_profile_and_validates_strips(case):
    from tarski.io import PDDLReader

    ex = export(case)
    for profile, (domain, problem) in ex.texts.items():
        reader = PDDLReader(raise_on_error=True)
        reader.parse_domain_string(domain)
        parsed = reader.parse_instance_string(problem)
        assert (parsed.plan_metric is None) == (profile is PddlProfile.STRIPS)
    ind.validate_tarski(*ex.texts[PddlProfile.STRIPS], ex.plan)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_pyperplan_reads_and_validates_strips(case):
    ex = export(case)
    ind.validate_pyperplan(*ex.texts[PddlProfile.STRIPS], ex.plan)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_the_pddl_package_reads_fixed_costs_and_strips(case):
    from pddl.exceptions import PDDLValidationError
    from pddl.parser.domain import DomainParser
    from pddl.parser.problem import ProblemParser

    ex = export(case)
    for profile, (domain, problem) in ex.texts.items():
        if profile is PddlProfile.COSTS:
            with pytest.raises(PDDLValidationError, match="numeric-fluents"):
                DomainParser()(domain)
            continue
        parsed_domain = DomainParser()(domain)
        parsed = ProblemParser()(problem)
        moves = {a.name for a in parsed_domain.actions if a.name.startswith("move")}
        expected = {"move"} if profile is PddlProfile.STRIPS else {f"move-{c}" for _, _, c in ex.problem.edges}
        assert moves == expected
        assert {o.name for o in parsed.objects} == set(ex.problem.locations) | set(ex.problem.boxes)


@pytest.mark.skipif(importlib.util.find_spec("pddlgym") is None, reason="PDDLGym is not installed")
@pytest.mark.parametrize("case", CASES[:6], ids=case_id)
def test_pddlgym_reads_strips(case, tmp_path):
    from pddlgym.parser import PDDLDomainParser, PDDLProblemParser

    ex = export(case)
    domain, problem = ex.texts[PddlProfile.STRIPS]
    (tmp_path / "domain.pddl").write_text(domain)
    (tmp_path / "problem.pddl").write_text(problem)
    parsed = PDDLDomainParser(str(tmp_path / "domain.pddl"), expect_action_preds=False, operators_as_actions=True)
    instance = PDDLProblemParser(str(tmp_path / "problem.pddl"), parsed.domain_name, parsed.types,
                                 parsed.predicates, parsed.actions)
    assert {o.name for o in instance.objects} == set(ex.problem.locations) | set(ex.problem.boxes)


# --------------------------------------------------------------------------- Fast Downward on the texts
def _fast_downward() -> Path | None:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        return None
    driver = Path(spec.submodule_search_locations[0]) / "downward" / "fast-downward.py"
    return driver if driver.is_file() else None


FD_CASES = [c for c in CASES if c[0] in ("tiny", "odd")]


@pytest.mark.skipif(_fast_downward() is None, reason="Fast Downward's driver (up-fast-downward) is not installed")
@pytest.mark.parametrize("case", FD_CASES, ids=case_id)
def test_fast_downward_solves_every_profile_at_the_same_optimal_cost(case, tmp_path):
    ex = export(case)
    costs = {}
    for profile, (domain, problem) in ex.texts.items():
        folder = tmp_path / profile.value
        folder.mkdir()
        (folder / "domain.pddl").write_text(domain)
        (folder / "problem.pddl").write_text(problem)
        run = subprocess.run([sys.executable, str(_fast_downward()), "domain.pddl", "problem.pddl", "--search",
                              "astar(lmcut())"], cwd=folder, capture_output=True, text=True, timeout=300,
                             check=False)
        assert run.returncode == 0, run.stdout[-2000:]
        steps = [tuple(line.strip()[1:-1].split()) for line in (folder / "sas_plan").read_text().splitlines()
                 if line.startswith("(")]
        plan = plan_from_profile(steps)
        ind.validate_pyperplan(*ex.texts[PddlProfile.STRIPS], plan)  # every profile's plan is a plan of the task
        cost = next(line for line in run.stdout.splitlines() if "Plan cost:" in line).split()[-1]
        costs[profile] = int(cost)
    assert costs[PddlProfile.COSTS] == costs[PddlProfile.FIXED_COSTS] <= ex.cost
    assert costs[PddlProfile.STRIPS] <= len(ex.plan)  # the shortest plan is no longer than ours


# --------------------------------------------------------------------------- the command line
def test_export_profile_option_and_its_conflict_with_no_costs(tmp_path):
    from click.testing import CliRunner

    from elvira_pddl.cli import main

    runner = CliRunner()
    for profile in PddlProfile:
        out = tmp_path / profile.value
        result = runner.invoke(main, ["export", str(ROOT / "problems" / "tiny.json"), "--goal", "(on b2 b1)",
                                      "--profile", profile.value, "--out", str(out)])
        assert result.exit_code == 0, result.stderr
        assert f"profile {profile.value}" in result.stdout
        domain = (out / "domain.pddl").read_text()
        assert (":action-costs" in domain) == (profile is not PddlProfile.STRIPS)
        assert ("(distance" in domain) == (profile is PddlProfile.COSTS)
        assert ("(:action move-" in domain) == (profile is PddlProfile.FIXED_COSTS)
        assert json.loads((out / "names.json").read_text())
    strips = (tmp_path / "strips" / "domain.pddl").read_text()
    no_costs = tmp_path / "no-costs"
    runner.invoke(main, ["export", str(ROOT / "problems" / "tiny.json"), "--no-costs", "--out", str(no_costs)])
    assert (no_costs / "domain.pddl").read_text() == strips
    bad = runner.invoke(main, ["export", str(ROOT / "problems" / "tiny.json"), "--no-costs", "--profile", "costs",
                               "--out", str(tmp_path / "bad")])
    assert bad.exit_code == 2 and "--no-costs" in bad.stderr and not (tmp_path / "bad").exists()
