"""Multi-box tasks: drawing them, the search portfolio that solves them, plan improvement, stacking pairs.

Plans are checked independently: pyperplan on the PDDL of the problem they solve (the full ground export for a
world's plan), a direct simulation in world ids from the world JSON (``independent.py``) and unified-planning's
validator, never only with our own simulator.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from elvira_pddl import searches as searches_module
from elvira_pddl.atoms import placed_boxes
from elvira_pddl.campus import generate_campus
from elvira_pddl.cli import main
from elvira_pddl.domains.compile import (
    LevelState,
    compile_ground,
    compile_level,
    relevant_boxes,
    stack_hubs,
    stacking_pairs,
)
from elvira_pddl.domains.improve import eliminate_actions, improve_plan, metric_cost, shorten_routes
from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.domains.semantics import simulate
from elvira_pddl.domains.validate import validate_with_up
from elvira_pddl.errors import BadInput, UsageError
from elvira_pddl.generator import generate_world
from elvira_pddl.graphs import Graph
from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy, site_hierarchy
from elvira_pddl.history import read_history
from elvira_pddl.hpwa.cache import engine_key
from elvira_pddl.hpwa.refine import KEEP_ORDER_ABOVE
from elvira_pddl.methods import plan_task
from elvira_pddl.planner.base import Engine, PlanResult, PlanStatus, engine_for_task
from elvira_pddl.planner.inprocess_engine import MAX_MEMORY_MB, InProcessEngine
from elvira_pddl.plans.records import PlanMethod, Refinement
from elvira_pddl.searches import (
    GREEDY_BUDGET_MB,
    MEMORY_SAFETY,
    WASTAR_BUDGET_MB,
    PortfolioEngine,
    Stage,
    make_engine,
)
from elvira_pddl.taskgen import TaskKind, random_tasks
from elvira_pddl.tasks import goal_holds, load_tasks
from elvira_pddl.world import World, save_world

if str(Path(__file__).parent) not in sys.path:
    sys.path.insert(0, str(Path(__file__).parent))
import independent as ind

OFFICE = generate_world(12, seed=21, n_boxes=16)


# --------------------------------------------------------------------- random multi-box tasks
def test_multi_box_tasks_are_seeded_and_well_formed() -> None:
    tasks = random_tasks(OFFICE, 20, np.random.default_rng(4), max_boxes=6, kinds=list(TaskKind))
    assert tasks == random_tasks(OFFICE, 20, np.random.default_rng(4), max_boxes=6, kinds=list(TaskKind))
    kinds = {t.name.split("-")[1].rstrip("0123456789") for t in tasks}
    assert {"move", "tower"} <= kinds
    room = {p.id: p.room for p in OFFICE.places.values()}
    for t in tasks:
        assert not goal_holds(OFFICE, t.goal)
        kind = t.name.split("-")[1]
        if kind.startswith("move"):
            boxes = [a[1] for a in t.goal]
            assert all(a[0] == "box-at" for a in t.goal) and 2 <= len(set(boxes)) == len(boxes) <= 6
            assert all(room[a[2]] != room[OFFICE.box_place(a[1])] for a in t.goal)
        elif kind.startswith("tower"):
            assert all(a[0] == "on" for a in t.goal) and 1 <= len(t.goal) <= 5
            assert all(up[2] == down[1] for down, up in zip(t.goal, t.goal[1:]))  # a chain: each on the last
        elif kind.startswith("clear"):
            source = {room[OFFICE.box_place(a[1])] for a in t.goal}
            target = {room[a[2]] for a in t.goal}
            inside = [b for b in OFFICE.boxes if room[OFFICE.box_place(b)] in source]
            assert len(source) == 1 and len(target) == 1 and source != target
            assert sorted(inside) == sorted(a[1] for a in t.goal)


def test_exactly_k_boxes_and_only_one_box_kinds_by_default() -> None:
    tasks = random_tasks(OFFICE, 6, np.random.default_rng(1), max_boxes=5, min_boxes=5, kinds=[TaskKind.MOVE])
    assert all(len(t.goal) == 5 for t in tasks)
    single = random_tasks(OFFICE, 12, np.random.default_rng(1))
    assert all(len(t.goal) == 1 for t in single)
    with pytest.raises(BadInput, match="max boxes must be in 1..10"):
        random_tasks(OFFICE, 1, np.random.default_rng(1), max_boxes=11)


def test_tasks_generate_and_history_max_boxes(tmp_path: Path, simulator_plans_checked: list) -> None:
    world = tmp_path / "w.json"
    save_world(OFFICE, world)
    out = tmp_path / "t.json"
    result = CliRunner().invoke(main, ["tasks", "generate", str(world), "--random", "4", "--max-boxes", "3",
                                       "--kind", "move", "--seed", "2", "--out", str(out)])
    assert result.exit_code == 0, result.output
    tasks = load_tasks(out, OFFICE)
    assert len(tasks) == 4 and all(2 <= len(t.goal) <= 3 for t in tasks)
    history = tmp_path / "h.jsonl"
    result = CliRunner().invoke(main, ["history", "generate", str(world), "--random-tasks", "4", "--max-boxes", "4",
                                       "--runs", "6", "--seed", "3", "--out", str(history)])
    assert result.exit_code == 0, result.output
    records = read_history(history).records
    assert len(records) == 6 and max(len(r.goal) for r in records) >= 2
    assert all(r.outcome == "success" for r in records)
    assert simulator_plans_checked, "the runs planned"


# --------------------------------------------------------------------- plan improvement
def _corridor() -> PlanningProblem:
    """Locations a-b-c-d in a row (100 each) and a shortcut a-d (150); box x at b, goal: x at d."""
    return PlanningProblem(
        name="corridor", locations=("a", "b", "c", "d"),
        edges=(("a", "b", 100), ("b", "c", 100), ("c", "d", 100), ("a", "d", 150)),
        boxes=("x", "y"), robot="a", on_floor=(("x", "b"), ("y", "c")), on=(), goal=(("box-at", "x", "d"),),
    )


def test_routes_become_shortest_and_useless_manipulations_go() -> None:
    problem = _corridor()
    plan = [("move", "a", "b"), ("pick-up", "x", "b"), ("move", "b", "c"), ("put-down", "x", "c"),
            ("pick-up", "y", "c"), ("put-down", "y", "c"), ("pick-up", "x", "c"), ("move", "c", "b"),
            ("move", "b", "a"), ("move", "a", "d"), ("put-down", "x", "d")]
    simulate(problem, plan)
    ind.check_problem_plan(problem, plan)
    better = improve_plan(problem, plan)
    simulate(problem, better)
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert better == [("move", "a", "b"), ("pick-up", "x", "b"), ("move", "b", "c"), ("move", "c", "d"),
                      ("put-down", "x", "d")]
    assert metric_cost(problem, better) < metric_cost(problem, plan)
    routes = shorten_routes(problem, [("move", "a", "b"), ("move", "b", "c"), ("move", "c", "d")])
    assert routes == [("move", "a", "d")]
    assert eliminate_actions(problem, better) == better  # nothing left to drop


def test_improvement_never_makes_a_plan_dearer_on_real_subproblems() -> None:
    rng = np.random.default_rng(9)
    engine = make_engine("fast", "lama-first")  # it ignores action costs: its routes leave room to improve
    before = after = 0
    for task in random_tasks(OFFICE, 4, rng, max_boxes=4, kinds=[TaskKind.MOVE, TaskKind.TOWER]):
        problem = compile_ground(OFFICE, task.goal, boxes=relevant_boxes(OFFICE, task.goal), prune_sites=True).problem
        result = engine.solve(problem, 60)
        assert result.solved
        ind.check_problem_plan(problem, result.plan)
        better = improve_plan(problem, result.plan)
        validate_with_up(problem, better)
        assert metric_cost(problem, better) <= metric_cost(problem, result.plan)
        before, after = before + metric_cost(problem, result.plan), after + metric_cost(problem, better)
    assert after < before


# --------------------------------------------------------------------- the portfolio
@dataclass
class _Scripted:
    """An engine that answers from a script and records the time limits it was given."""

    answers: list[PlanResult]
    name: str = "scripted"
    search: str = "x"
    limits: list[float | None] = field(default_factory=list)

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        self.limits.append(timeout)
        return self.answers.pop(0)


def _result(status: PlanStatus, plan=(), cpu: float = 0.1) -> PlanResult:
    return PlanResult(status, list(plan), None, 0.2, {"expanded": 5.0, "process_cpu_s": cpu / 2}, "", cpu)


def test_a_stage_that_does_not_finish_hands_on_and_the_cheaper_plan_wins() -> None:
    problem = _corridor()
    long = [("move", "a", "b"), ("pick-up", "x", "b"), ("move", "b", "c"), ("move", "c", "d"), ("put-down", "x", "d")]
    first = _Scripted([_result(PlanStatus.TIMEOUT)])
    second = _Scripted([_result(PlanStatus.SOLVED, long)])
    third = _Scripted([_result(PlanStatus.SOLVED, long[:3] + [("put-down", "x", "c"), ("pick-up", "x", "c")]
                               + long[3:])])
    portfolio = PortfolioEngine(((first,), (second, third)), (Stage(("a",), 0.5), Stage(("b", "c"), None, True)),
                                "test")
    result = portfolio.solve(problem, 10.0)
    assert result.solved and result.plan == long
    ind.check_problem_plan(problem, result.plan)
    assert result.stats["stage"] == 1.0 and result.stats["expanded"] == 15.0
    assert result.cpu_time_s == pytest.approx(0.3, abs=0.05)
    assert result.stats["process_cpu_s"] == pytest.approx(0.15)
    assert first.limits == [0.5] and second.limits[0] is not None and second.limits[0] <= 10.0
    assert result.planning_time_s >= 0.6


def test_a_stage_without_a_budget_shares_the_time_left() -> None:
    slow, fast = _Scripted([_result(PlanStatus.TIMEOUT)]), _Scripted([_result(PlanStatus.SOLVED, _corridor_plan())])
    portfolio = PortfolioEngine(((slow, fast),), (Stage(("a", "b")),), "test")
    answer = portfolio.solve(_corridor(), 8.0)
    assert answer.solved
    ind.check_problem_plan(_corridor(), answer.plan)
    assert slow.limits == [pytest.approx(4.0, abs=0.05)]
    assert fast.limits[0] == pytest.approx(8.0, abs=0.1)  # the last search of the stage gets all that is left


@dataclass
class _Capped(_Scripted):
    """A scripted engine with a memory cap that it applies to the problems ``caps`` says."""

    max_memory_mb: float = 1.0
    caps: bool = True

    def caps_memory(self, problem: PlanningProblem) -> bool:
        return self.caps


def test_a_memory_budget_replaces_the_stage_time_where_the_engine_caps_memory() -> None:
    capped = _Capped([_result(PlanStatus.ERROR)])
    handed_on = _Capped([_result(PlanStatus.SOLVED, _corridor_plan())], caps=False)
    plain = _Scripted([_result(PlanStatus.SOLVED, _corridor_plan())])
    portfolio = PortfolioEngine(((capped, handed_on, plain),), (Stage(("a", "b", "c"), 0.5, memory_mb=1.0),), "t")
    answer = portfolio.solve(_corridor(), 30.0)
    assert answer.solved
    ind.check_problem_plan(_corridor(), answer.plan)
    assert capped.limits == [pytest.approx(30.0, abs=0.1)]  # no time budget of its own: the memory is the budget
    assert handed_on.limits == [0.5 * MEMORY_SAFETY]  # a search the engine cannot cap: a generous time net
    assert plain.limits == [0.5]  # an engine without a memory cap: the stage's seconds
    unlimited = _Capped([_result(PlanStatus.SOLVED, _corridor_plan())])
    PortfolioEngine(((unlimited,),), (Stage(("a",), 0.5, memory_mb=1.0),), "t").solve(_corridor(), None)
    assert unlimited.limits == [None]


def test_the_in_process_engine_caps_memory_unless_it_hands_the_problem_on() -> None:
    problem = _corridor()
    assert InProcessEngine("greedy").caps_memory(problem)
    assert not InProcessEngine("lama-first").caps_memory(problem)  # Fast Downward plans it
    assert not InProcessEngine("wastar", max_actions=1).caps_memory(problem)


def _corridor_plan() -> list[tuple[str, ...]]:
    return [("move", "a", "b"), ("pick-up", "x", "b"), ("move", "b", "a"), ("move", "a", "d"), ("put-down", "x", "d")]


def test_unsolvable_is_final_and_a_portfolio_names_its_engine() -> None:
    stage1 = _Scripted([_result(PlanStatus.UNSOLVABLE)])
    later = _Scripted([])
    portfolio = PortfolioEngine(((stage1,), (later,)), (Stage(("a",), 1.0), Stage(("b",))), "test")
    assert portfolio.solve(_corridor(), None).status is PlanStatus.UNSOLVABLE
    assert later.limits == [] and portfolio.name == "scripted"


def test_make_engine_names() -> None:
    auto = make_engine("inprocess")
    assert isinstance(auto, PortfolioEngine) and auto.search == "auto"
    assert [[e.search for e in stage] for stage in auto.engines] == [  # type: ignore[attr-defined]
        ["wastar"], ["greedy"], ["lama-first"], ["lama-first", "greedy"]]
    # deterministic budgets: the first two stages are bounded by memory, the last by the time left
    assert auto.engines[0][0].max_memory_mb == WASTAR_BUDGET_MB  # type: ignore[attr-defined]
    assert [e.max_memory_mb for e in auto.engines[1]] == [GREEDY_BUDGET_MB]  # type: ignore[attr-defined]
    assert [e.max_memory_mb for e in auto.engines[3]] == [MAX_MEMORY_MB] * 2  # type: ignore[attr-defined]
    up = make_engine("up", "auto")
    assert isinstance(up, PortfolioEngine) and all(e.name == "up" for stage in up.engines for e in stage)
    assert not isinstance(make_engine("fast", "wastar"), PortfolioEngine)
    with pytest.raises(UsageError):
        make_engine("fast", "nonsense")


# --------------------------------------------------------------------- stacking pairs
def test_stacking_pairs_are_the_stacks_and_the_goal() -> None:
    state = LevelState(0, "p", {"a": "p", "c": "q"}, {"b": "a"})
    goal = (("on", "c", "b"), ("box-at", "a", "q"))
    assert stacking_pairs(state, goal, ["a", "b", "c"]) == {("b", "a"), ("c", "b")}
    assert stacking_pairs(state, goal, ["a", "c"]) == set()
    compiled = compile_ground(OFFICE, (("on", "b1", "b2"),), prune_sites=True)
    pairs = compiled.problem.stack_pairs
    assert pairs is not None and ("b1", "b2") in pairs
    assert compile_ground(OFFICE, (("on", "b1", "b2"),)).problem.stack_pairs is None
    full = replace(compiled.problem, stack_pairs=None)
    assert compiled.problem.ground_action_count() < full.ground_action_count()
    assert compiled.problem.key() != full.key()


# --------------------------------------------------------------------- HPWA on multi-box tasks
def test_a_tower_from_far_apart_gets_a_manipulation_site_between_its_boxes() -> None:
    # a star: three arms of 10, 10 and 30 m from the centre c; the tower's boxes stand at the arms' ends
    graph = Graph()
    for leaf, length in (("a", 10.0), ("b", 10.0), ("d", 30.0)):
        graph.add_edge("c", leaf, length=length)
    nodes = {"a", "b", "c", "d"}
    state = LevelState(0, "a", {"x": "a", "y": "b", "z": "d"}, {})
    tower = (("on", "y", "x"), ("on", "z", "y"))
    assert stack_hubs(graph, nodes, state, tower) == {"c"}
    # the goal fixes the tower's place, the boxes come from two nodes, or the centre is outside the problem
    assert stack_hubs(graph, nodes, state, tower + (("box-at", "x", "a"),)) == set()
    assert stack_hubs(graph, nodes, LevelState(0, "a", {"x": "a", "y": "b", "z": "b"}, {}), tower) == set()
    assert stack_hubs(graph, nodes - {"c"}, state, tower) == set()
    # a goal with a cycle of on atoms (unsolvable) has no tower to place
    assert stack_hubs(graph, nodes, state, tower + (("on", "x", "z"),)) == set()
    # the robot's node stands for the box in its hand
    assert stack_hubs(graph, nodes, LevelState(0, "d", {"x": "a", "y": "b"}, {}, holding="z"), tower) == {"c"}


def test_hpwa_improves_the_plan_it_stitched_and_says_by_how_much() -> None:
    world = World.from_dict(json.loads((Path(__file__).parents[1] / "problems" / "elvira-end.json").read_text()))
    hierarchy = rooms_hierarchy(world)
    tasks = random_tasks(world, 3, np.random.default_rng(3), max_boxes=5, min_boxes=5, kinds=[TaskKind.TOWER])
    engine = make_engine("inprocess")
    plain = PortfolioEngine(engine.engines, tuple(replace(s, improve=False) for s in engine.stages), "plain")
    gained = 0.0
    for task in tasks:
        result = plan_task(world, task.goal, engine, hierarchy, PlanMethod.HPWA, timeout=120, validate=True)
        assert result.solved and result.stats["validated"] == 1.0
        ind.check_world_plan(world, task.goal, result.plan, cost=result.cost)
        gained += result.stats["improved"]
        assert result.stats["improved"] >= 0.0
        unimproved = plan_task(world, task.goal, plain, hierarchy, PlanMethod.HPWA, timeout=120, validate=True)
        assert unimproved.stats["improved"] == 0.0  # no stage improves: neither does HPWA
        ind.check_world_plan(world, task.goal, unimproved.plan, cost=unimproved.cost)
        assert result.cost is not None and unimproved.cost is not None and result.cost <= unimproved.cost + 1e-6
    assert gained > 0.0


@pytest.mark.parametrize("kind", [TaskKind.MOVE, TaskKind.TOWER, TaskKind.CLEAR])
def test_hpwa_solves_multi_box_tasks_with_the_default_search(kind: TaskKind, tmp_path: Path) -> None:
    world = generate_campus(2, 2, 6, seed=8, n_boxes=24)
    tasks = random_tasks(world, 1, np.random.default_rng(3), max_boxes=5, min_boxes=4, kinds=[kind])
    engine = make_engine("fast")
    for hierarchy in (site_hierarchy(world), rooms_hierarchy(world)):
        result = plan_task(world, tasks[0].goal, engine, hierarchy, PlanMethod.HPWA, timeout=120, validate=True)
        assert result.solved, result.message
        assert result.stats["validated"] == 1.0
        ind.check_world_plan(world, tasks[0].goal, result.plan, cost=result.cost)


def test_the_default_search_solves_five_boxes_where_weighted_a_star_alone_does_not() -> None:
    """The top level of a 5-box task on a 53-room office: weighted A* does not finish in its budget, the
    portfolio's greedy stage does, and HPWA refines that into a valid ground plan."""
    world = World.from_dict(json.loads((Path(__file__).parents[1] / "problems" / "elvira-end.json").read_text()))
    task = random_tasks(world, 1, np.random.default_rng(11), max_boxes=5, min_boxes=5, kinds=[TaskKind.MOVE])[0]
    hierarchy = rooms_hierarchy(world)
    top = compile_level(world, hierarchy, hierarchy.top - 1, task.goal, boxes=relevant_boxes(world, task.goal),
                        prune_sites=True).problem
    assert make_engine("fast", "wastar").solve(top, 1.0).status is PlanStatus.TIMEOUT
    answer = make_engine("fast").solve(top, 60.0)
    assert answer.solved and answer.stats["stage"] == 1.0
    simulate(top, answer.plan)
    ind.check_problem_plan(top, answer.plan)
    result = plan_task(world, task.goal, make_engine("fast"), hierarchy, PlanMethod.HPWA, timeout=120, validate=True)
    assert result.solved, result.message
    ind.check_world_plan(world, task.goal, result.plan, cost=result.cost)


@dataclass
class _SlowError(_Scripted):
    """A stage that fails (as the in-process engine does at its memory cap) after using up the time."""

    seconds: float = 0.2

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        time.sleep(self.seconds)
        return super().solve(problem, timeout)


def test_a_portfolio_out_of_time_answers_timeout_not_a_stages_error() -> None:
    failing = _SlowError([_result(PlanStatus.ERROR)])
    later = _Scripted([])
    portfolio = PortfolioEngine(((failing,), (later,)), (Stage(("a",), 1.0), Stage(("b",))), "test")
    result = portfolio.solve(_corridor(), 0.1)
    assert result.status is PlanStatus.TIMEOUT and later.limits == []
    # with time left, the next stage runs after the error
    failing, later = _SlowError([_result(PlanStatus.ERROR)], seconds=0.0), _Scripted([_result(PlanStatus.SOLVED,
                                                                                              _corridor_plan())])
    portfolio = PortfolioEngine(((failing,), (later,)), (Stage(("a",), 1.0), Stage(("b",))), "test")
    answer = portfolio.solve(_corridor(), 10.0)
    assert answer.solved
    ind.check_problem_plan(_corridor(), answer.plan)


# --------------------------------------------------------------------- a portfolio started at a later stage
def test_a_portfolio_from_a_later_stage_skips_the_stages_before_and_counts_stages_as_before() -> None:
    first = _Scripted([])
    second = _Scripted([_result(PlanStatus.SOLVED, _corridor_plan())])
    portfolio = PortfolioEngine(((first,), (second,)), (Stage(("a",), 1.0), Stage(("b",))), "test")
    later = portfolio.from_stage(1)
    assert later is not portfolio and later.start == 1 and portfolio.start == 0
    answer = later.solve(_corridor(), 10.0)
    assert answer.solved and answer.stats["stage"] == 1.0 and first.limits == [] and len(second.limits) == 1
    ind.check_problem_plan(_corridor(), answer.plan)
    # never earlier than it starts, never past its last stage; its answers are cached apart from the whole one's
    assert later.from_stage(0) is later and later.from_stage(5).start == 1 and portfolio.from_stage(0) is portfolio
    assert engine_key(later) != engine_key(portfolio) and engine_key(portfolio) == "scripted:test"
    with pytest.raises(ValueError):
        PortfolioEngine(((first,),), (Stage(("a",)),), "test", start=1)


@dataclass
class _Counting:
    """An engine that forwards to ``inner`` and counts its calls."""

    inner: Engine
    calls: int = 0

    @property
    def name(self) -> str:
        return self.inner.name

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        self.calls += 1
        return self.inner.solve(problem, timeout)


@pytest.mark.parametrize("refinement", [Refinement.WHOLE, Refinement.WINDOW])
def test_hpwa_whole_starts_lower_levels_at_the_stage_that_answered_above(refinement: Refinement) -> None:
    """A 5-box task on a 53-room office: weighted A* does not solve its rooms level within its memory budget and
    greedy search does. With ``whole`` the places level starts at greedy search; ``window``'s chunks, smaller
    goals, run the whole portfolio."""
    world = World.from_dict(json.loads((Path(__file__).parents[1] / "problems" / "elvira-end.json").read_text()))
    task = random_tasks(world, 1, np.random.default_rng(11), max_boxes=5, min_boxes=5, kinds=[TaskKind.MOVE])[0]
    auto = make_engine("inprocess")
    assert isinstance(auto, PortfolioEngine)
    wastar = _Counting(auto.engines[0][0])
    # weighted A* for every task, as auto ran before it kept weighted A* for one-box tasks (the test below)
    portfolio = replace(auto, engines=((wastar,), *auto.engines[1:]),
                        stages=(replace(auto.stages[0], max_placed=None), *auto.stages[1:]))
    result = plan_task(world, task.goal, portfolio, rooms_hierarchy(world), PlanMethod.HPWA, timeout=120,
                       refinement=refinement, validate=True)
    assert result.solved, result.message
    ind.check_world_plan(world, task.goal, result.plan, cost=result.cost)
    top, places = result.levels[0], result.levels[-1]
    assert top.level == 1 and top.calls == 1 and places.level == 0
    if refinement is Refinement.WHOLE:
        assert places.calls == 1 and wastar.calls == 1  # the rooms level's call only
    else:
        assert wastar.calls == 1 + places.calls  # every chunk starts with weighted A*


@pytest.mark.parametrize("refinement", [Refinement.WHOLE, Refinement.WINDOW])
def test_hpwa_whole_improves_plans_above_level_one_without_reordering(refinement: Refinement, monkeypatch) -> None:
    """With ``whole`` the plans above level 1 only choose the clusters planned below, so their improvement keeps
    their order (the portfolio's ``without_reordering``, cached apart); level 1's plan, which chooses the places,
    the places level's and the final plan are reordered. ``window`` refines the abstract plan in its order: every
    level is reordered."""
    world = World.from_dict(json.loads((Path(__file__).parents[1] / "problems" / "elvira-end.json").read_text()))
    task = random_tasks(world, 1, np.random.default_rng(11), max_boxes=5, min_boxes=5, kinds=[TaskKind.MOVE])[0]
    hierarchy = groups_hierarchy(world)
    assert hierarchy.top >= 3
    level_of = {node: level for level in range(hierarchy.top) for node in hierarchy.levels[level].graph.nodes}
    calls: list[tuple[int, bool]] = []  # (the problem's level, reordered)
    real = searches_module.improve_plan

    def recording(problem: PlanningProblem, plan: list, reorder: bool = True) -> list:
        levels = {level_of[x] for x in problem.locations}
        assert len(levels) == 1
        calls.append((levels.pop(), reorder))
        return real(problem, plan, reorder)

    monkeypatch.setattr(searches_module, "improve_plan", recording)
    engine = make_engine("inprocess")
    assert isinstance(engine, PortfolioEngine)
    kept = engine.without_reordering()
    assert not kept.reorder and kept.without_reordering() is kept and engine.reorder
    assert engine_key(kept) != engine_key(engine) and engine_key(kept.from_stage(1)) != engine_key(engine.from_stage(1))
    result = plan_task(world, task.goal, engine, hierarchy, PlanMethod.HPWA, timeout=120, refinement=refinement,
                       validate=True)
    assert result.solved, result.message
    ind.check_world_plan(world, task.goal, result.plan, cost=result.cost)
    assert {level for level, _ in calls} >= {0, 1, 2}
    for level, reordered in calls:
        assert reordered is (refinement is Refinement.WINDOW or level <= KEEP_ORDER_ABOVE), (level, reordered)


# --------------------------------------------------------------------- weighted A* for one-box tasks only
def test_placed_boxes_are_the_boxes_whose_end_the_goal_says() -> None:
    goal = (("on", "b1", "b2"), ("box-at", "b3", "p"), ("on-floor", "b4"), ("holding", "b5"), ("clear", "b6"),
            ("robot-at", "p"), ("hand-empty",), ("on", "b2", "b7"))
    assert placed_boxes(goal) == {"b1", "b2", "b3", "b4", "b5"}
    assert placed_boxes((("on", "b1", "b2"),)) == {"b1"} and placed_boxes((("robot-at", "p"),)) == frozenset()


def test_a_stage_for_one_box_tasks_is_skipped_for_the_problems_of_a_multi_box_task() -> None:
    first = _Scripted([_result(PlanStatus.SOLVED, _corridor_plan())])
    second = _Scripted([_result(PlanStatus.SOLVED, _corridor_plan())])
    portfolio = PortfolioEngine(((first,), (second,)), (Stage(("a",), 1.0, max_placed=1), Stage(("b",))), "test")
    assert portfolio.for_goal((("on", "b1", "b2"),)) is portfolio  # one box placed: from the first stage
    assert portfolio.for_goal((("robot-at", "p"),)) is portfolio
    multi = portfolio.for_goal((("box-at", "b1", "p"), ("box-at", "b2", "q")))
    assert multi.start == 1 and engine_key(multi) != engine_key(portfolio)
    answer = multi.solve(_corridor(), 10.0)
    assert answer.solved and answer.stats["stage"] == 1.0 and first.limits == [] and len(second.limits) == 1
    # a stage for no task at all leaves the last stage
    only = PortfolioEngine(((first,), (second,)), (Stage(("a",), max_placed=0), Stage(("b",), max_placed=0)), "t")
    assert only.for_goal((("on", "b1", "b2"),)).start == 1
    assert engine_for_task(first, (("box-at", "b1", "p"), ("box-at", "b2", "q"))) is first  # not a portfolio


@pytest.mark.parametrize("method, refinement", [(PlanMethod.HPWA, Refinement.WHOLE),
                                                (PlanMethod.HPWA, Refinement.WINDOW), (PlanMethod.FLAT, None)])
def test_the_default_search_runs_weighted_a_star_for_one_box_tasks_only(method: PlanMethod,
                                                                        refinement: Refinement | None) -> None:
    """``auto``'s weighted A* plans one-box tasks (every subproblem of one, the chunks of ``window`` included, even
    when a chunk must put down a box that was in the way); a task that places several boxes starts at greedy
    search."""
    world = World.from_dict(json.loads((Path(__file__).parents[1] / "problems" / "elvira-end.json").read_text()))
    rng = np.random.default_rng(5)
    one = random_tasks(world, 3, rng, kinds=[TaskKind.STACK, TaskKind.FETCH])
    multi = random_tasks(world, 2, rng, max_boxes=3, min_boxes=2, kinds=[TaskKind.MOVE, TaskKind.TOWER])
    auto = make_engine("inprocess")
    assert isinstance(auto, PortfolioEngine)
    extra = {} if refinement is None else {"refinement": refinement, "hierarchy": rooms_hierarchy(world)}
    for task in one + multi:
        wastar = _Counting(auto.engines[0][0])
        portfolio = replace(auto, engines=((wastar,), *auto.engines[1:]))
        result = plan_task(world, task.goal, portfolio, extra.get("hierarchy"), method, timeout=120,
                           refinement=extra.get("refinement", Refinement.WINDOW), validate=True)
        assert result.solved, (task.name, result.message)
        ind.check_world_plan(world, task.goal, result.plan, cost=result.cost)
        calls = sum(level.calls - level.cached for level in result.levels)
        if len(placed_boxes(task.goal)) <= 1:
            assert wastar.calls == calls, task.name
        else:
            assert wastar.calls == 0 and calls >= 1, task.name
