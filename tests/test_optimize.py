"""The optimizer wired to the real planner: fitness parts, baselines, checkpoint/resume, CLI.

The plans the fitness scores are checked independently (the ``evaluator_plans_checked`` fixture of conftest.py:
pyperplan on the full ground export and a simulation from the world JSON), as are the plans made here.
"""

from __future__ import annotations

import json

import independent as ind
import pytest
from click.testing import CliRunner
from worlds import saved_history

from elvira_pddl.cli import main
from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.generator import generate_world
from elvira_pddl.hierarchy.baselines import baseline_hierarchies, community_hierarchy
from elvira_pddl.hierarchy.builders import load_hierarchy
from elvira_pddl.hierarchy.ga.loop import GAConfig
from elvira_pddl.history import read_history
from elvira_pddl.methods import plan_task
from elvira_pddl.optimize.fitness import FitnessConfig, HierarchyEvaluator, effort_seconds
from elvira_pddl.optimize.run import OptimizeSettings, run_optimize, tasks_from_history
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.searches import make_engine
from elvira_pddl.world import load_world


@pytest.fixture(scope="module")
def setting(tmp_path_factory):
    """A 6-room world, its task history from the simulator, saved to files."""
    folder = tmp_path_factory.mktemp("opt")
    world, records = saved_history(folder, 6, 21, 3)
    return world, records, folder


def test_tasks_and_frequencies_from_history(setting):
    _, records, _ = setting
    tasks = tasks_from_history(records)
    assert 1 <= len(tasks) <= 3
    assert sum(t.frequency for t in tasks) == pytest.approx(1.0)
    counts = {}
    for r in records:
        counts[r.key] = counts.get(r.key, 0) + 1
    for t in tasks:
        assert t.frequency == pytest.approx(counts[t.goal] / len(records))


def test_fitness_parts_and_cost_kinds(setting, evaluator_plans_checked):
    world, records, _ = setting
    tasks = tasks_from_history(records)
    model = ExecutionCostModel.learn(records, world)
    maps = baseline_hierarchies(world)["rooms"].parent_maps()
    by_kind = {}
    for kind in ("time", "planning", "effort", "planning-effort"):
        evaluator = HierarchyEvaluator(world, tasks, model, FitnessConfig(cost=kind))
        ev = evaluator.evaluate(evaluator.hierarchy(maps))
        assert ev.extra["failures"] == 0
        assert ev.planning_s > 0 and ev.execution_s > 0
        by_kind[kind] = ev
    assert by_kind["time"].cost == pytest.approx(by_kind["time"].planning_s + by_kind["time"].execution_s)
    assert by_kind["planning"].cost == pytest.approx(by_kind["planning"].planning_s)
    assert by_kind["effort"].cost == pytest.approx(by_kind["effort"].planning_s + by_kind["effort"].execution_s)
    # planning-effort: the effort alone, the same effort as the effort kind's planning part
    assert by_kind["planning-effort"].cost == pytest.approx(by_kind["planning-effort"].planning_s)
    assert by_kind["planning-effort"].planning_s == pytest.approx(by_kind["effort"].planning_s)
    for ev in by_kind.values():  # every kind records both the effort and the measured planning time
        assert ev.extra["effort_s"] == pytest.approx(by_kind["effort"].planning_s)
        assert ev.extra["measured_s"] > 0
    assert by_kind["planning"].extra["measured_s"] == pytest.approx(by_kind["planning"].planning_s)
    # h is the cost model's estimate of the produced plans, weighted by frequency; the planner minimises the
    # estimated driving time (it plans on the learned world: same ids, effective lengths)
    config = evaluator.config  # the evaluator's engine and search, on a fresh engine without its cache
    engine = make_engine(config.engine, config.search)
    learned = model.learned_world()
    assert [c.a for c in learned.connections] == [c.a for c in world.connections]
    rooms = evaluator.hierarchy(maps)
    expected_h = 0.0
    expected_effort = 0.0
    for t in tasks:
        plan = plan_task(learned, t.goal, engine, rooms, "hpwa", refinement=config.refinement, window=config.window,
                         validate=False)
        assert plan.solved, plan.message
        ind.check_world_plan(learned, t.goal, plan.plan, cost=plan.cost)
        expected_h += t.frequency * model.estimate(plan.plan)
        expected_effort += t.frequency * effort_seconds(plan)
    assert by_kind["time"].execution_s == pytest.approx(expected_h)
    # effort is deterministic: the same on a second evaluation
    assert by_kind["effort"].planning_s == pytest.approx(expected_effort)
    assert evaluator_plans_checked, "the fitness planned"


def test_planning_on_learned_costs_avoids_a_slow_corridor():
    """A loop of two routes; the short one has been driven very slowly: learned costs take the long one."""
    from elvira_pddl.history import ActionRecord, HistoryRecord
    from elvira_pddl.world import World

    places = [{"id": p, "x": x, "y": y, "room": "r", "kind": "place"} for p, x, y in
              (("a", 0, 0), ("b", 10, 0), ("c", 5, 3), ("d", 5, -1))]
    world = World.from_dict({"format": "elvira-world", "robot": "a", "places": places, "connections": [
        {"a": "a", "b": "d", "length": 5.5}, {"a": "d", "b": "b", "length": 5.5},
        {"a": "a", "b": "c", "length": 6.0}, {"a": "c", "b": "b", "length": 6.0}]})
    slow = [HistoryRecord(float(i), "go", (("robot-at", "b"),), (
        ActionRecord(("move", "a", "d"), 30.0), ActionRecord(("move", "d", "b"), 30.0)), "success")
        for i in range(3)] + [HistoryRecord(9.0 + i, "go", (("robot-at", "b"),), (
            ActionRecord(("move", "a", "c"), 12.0), ActionRecord(("move", "c", "b"), 12.0)), "success")
        for i in range(4)]
    model = ExecutionCostModel.learn(slow, world)
    goal = (("robot-at", "b"),)
    by_distance = plan_task(world, goal, get_engine("fast", "optimal"), method="flat")
    by_time = plan_task(model.learned_world(), goal, get_engine("fast", "optimal"), method="flat")
    assert [s[2] for s in by_distance.plan] == ["d", "b"]
    assert [s[2] for s in by_time.plan] == ["c", "b"]
    ind.check_world_plan(world, goal, by_distance.plan, cost=by_distance.cost)
    ind.check_world_plan(model.learned_world(), goal, by_time.plan, cost=by_time.cost)
    assert model.estimate(by_time.plan) < model.estimate(by_distance.plan)


def test_community_baseline_is_a_valid_multi_level_hierarchy():
    world = generate_world(20, 4, n_boxes=2)
    h = community_hierarchy(world)
    assert h.depth >= 3
    assert h.levels[1].graph.number_of_nodes() < len(world.places)


def _settings(tmp_path, generations, resume=False):
    return OptimizeSettings(
        generations=generations, seed=5, ga=GAConfig(population_size=6), fitness=FitnessConfig(cost="effort"),
        workers=1, out=tmp_path / "best.json", checkpoint=tmp_path / "ckpt.json", resume=resume,
    )


def test_resumed_run_continues_like_an_uninterrupted_one(setting, tmp_path, evaluator_plans_checked):
    world, records, _ = setting
    straight = run_optimize(world, records, _settings(tmp_path / "a", 4))
    first = run_optimize(world, records, _settings(tmp_path / "b", 2))
    assert len(first.records) == 2 and (tmp_path / "b" / "ckpt.json").exists()
    resumed = run_optimize(world, records, _settings(tmp_path / "b", 4, resume=True))
    assert [r.best_cost for r in resumed.records] == [r.best_cost for r in straight.records]
    assert resumed.best_evaluation.cost == straight.best_evaluation.cost
    # elitism: the best never gets worse, and never worse than the seeded rooms individual's evaluation allows
    bests = [r.best_cost for r in straight.records]
    assert bests == sorted(bests, reverse=True)
    # the written hierarchy is loadable and plans validly
    h = load_hierarchy(world, tmp_path / "a" / "best.json")
    goal = straight.tasks[0].goal
    result = plan_task(world, goal, get_engine("fast"), h, "hpwa")
    assert result.solved and result.stats.get("validated") == 1.0
    ind.check_world_plan(world, goal, result.plan, cost=result.cost)
    assert evaluator_plans_checked, "the GA planned"


def test_planning_effort_runs_repeat_exactly_and_count_no_execution(setting, tmp_path, evaluator_plans_checked):
    """The GA on ``planning-effort``: two runs of one seed are the same run, no individual is measured again,
    and the best's cost is its planning effort alone, while its measured planning time is recorded beside."""
    world, records, _ = setting

    def settings(sub):
        return OptimizeSettings(generations=3, seed=7, ga=GAConfig(population_size=6, remeasure=2),
                                fitness=FitnessConfig(cost="planning-effort"), workers=1,
                                out=tmp_path / sub / "best.json", checkpoint=tmp_path / sub / "ckpt.json")

    a = run_optimize(world, records, settings("a"))
    b = run_optimize(world, records, settings("b"))
    assert [r.best_cost for r in a.records] == [r.best_cost for r in b.records]
    assert a.best_individual.to_obj() == b.best_individual.to_obj()
    best = a.best_evaluation
    assert best.cost == pytest.approx(best.extra["effort_s"]) and best.cost == pytest.approx(best.planning_s)
    assert best.execution_s > 0 and best.cost < best.execution_s  # h is estimated, not added
    assert "measurements" not in best.extra and best.extra["measured_s"] > 0
    assert a.reference is None  # nothing measured beside the best: the effort is exact
    assert evaluator_plans_checked, "the GA planned"


def test_history_cost_adds_execution_or_a_penalty_per_failure_as_the_kind_says():
    from elvira_pddl.optimize.fitness import FAILURE_PENALTY_S, history_cost
    from elvira_pddl.optimize.kinds import CostKind

    assert history_cost(CostKind.TIME, 0.5, 100.0, 0) == 100.5
    assert history_cost(CostKind.EFFORT, 0.5, 100.0, 1) == 100.5  # a failure's penalty is in its execution part
    assert history_cost(CostKind.PLANNING, 0.5, 100.0, 0) == 0.5
    assert history_cost(CostKind.PLANNING_EFFORT, 0.5, 100.0, 2) == 0.5 + 2 * FAILURE_PENALTY_S
    assert history_cost(CostKind.PLANNING, float("nan"), 0.0, 0) == float("inf")


def test_optimize_returns_a_baseline_that_costs_less_than_the_gas_best(setting, tmp_path, evaluator_plans_checked):
    """One generation of two random individuals (no seeded baselines), exact effort: the cheapest baseline
    costs less than the GA's best, and ``optimize`` returns it, written to ``--out``, with the GA's own best
    kept beside it."""
    world, records, _ = setting
    settings = OptimizeSettings(generations=1, seed=3, ga=GAConfig(population_size=2),
                                fitness=FitnessConfig(cost="planning-effort"), workers=1, seed_baselines=False,
                                out=tmp_path / "best.json", checkpoint=tmp_path / "ckpt.json")
    result = run_optimize(world, records, settings)
    cheapest = min(result.baselines, key=lambda n: result.baselines[n].cost)
    assert result.ga_best is not None
    assert result.baselines[cheapest].cost < result.ga_evaluation.cost  # the random individuals lost
    assert result.kept_baseline == cheapest
    assert result.best_evaluation.cost == result.baselines[cheapest].cost
    assert result.best_evaluation.extra["kept_baseline"] == cheapest
    built = baseline_hierarchies(world, settings.seed)[cheapest]
    assert result.best.parent_maps() == built.parent_maps()
    assert load_hierarchy(world, tmp_path / "best.json").parent_maps() == built.parent_maps()
    assert result.to_json()["kept_baseline"]["name"] == cheapest
    goal = result.tasks[0].goal
    plan = plan_task(world, goal, get_engine("fast"), result.best, "hpwa")
    assert plan.solved
    ind.check_world_plan(world, goal, plan.plan, cost=plan.cost)
    assert evaluator_plans_checked, "the GA planned"


def test_cost_kinds_say_what_they_count():
    from elvira_pddl.optimize.kinds import CostKind

    assert [k for k in CostKind if k.measured] == [CostKind.TIME, CostKind.PLANNING]
    assert [k for k in CostKind if k.with_execution] == [CostKind.TIME, CostKind.EFFORT]
    assert {k: k.measured_kind for k in CostKind} == {
        CostKind.TIME: CostKind.TIME, CostKind.PLANNING: CostKind.PLANNING,
        CostKind.EFFORT: CostKind.TIME, CostKind.PLANNING_EFFORT: CostKind.PLANNING}


def test_optimize_cli_json_plot_and_bad_history_lines(setting, tmp_path):
    _, _, folder = setting
    history = tmp_path / "h.jsonl"
    history.write_text((folder / "h.jsonl").read_text() + '{"t": 1, "task": "x"\n' + "not json\n")
    out = tmp_path / "best.json"
    result = CliRunner().invoke(main, [
        "optimize", str(folder / "w.json"), "--history", str(history), "--generations", "2", "--population", "4",
        "--cost", "effort", "--workers", "1", "--seed", "2", "--out", str(out), "--plot", str(tmp_path / "f.png"),
        "--json",
    ])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data["baselines"]) == {"flat", "rooms", "groups", "community"}
    assert len(data["generations"]) == 2
    assert data["best_cost"] <= min(g["best_cost"] for g in data["generations"]) + 1e-12
    assert out.exists() and (tmp_path / "f.png").stat().st_size > 1000
    warnings = [line for line in result.stderr.splitlines() if "warning" in line]
    lines = len((folder / "h.jsonl").read_text().splitlines())
    assert any(f"h.jsonl:{lines + 1}:" in w for w in warnings)
    assert any(f"h.jsonl:{lines + 2}:" in w for w in warnings)
    again = CliRunner().invoke(main, ["plan", str(folder / "w.json"), "--hierarchy", str(out), "--goal",
                                      "(robot-at r1-c)", "--json"])
    assert again.exit_code == 0 and json.loads(again.stdout)["status"] == "solved"
    planned = json.loads(again.stdout)
    ind.check_world_plan(load_world(folder / "w.json"), (("robot-at", "r1-c"),), planned["plan"],
                         cost=planned["cost"])


def test_optimize_cli_errors(setting, tmp_path):
    _, _, folder = setting
    runner = CliRunner()
    missing = runner.invoke(main, ["optimize", str(folder / "w.json"), "--history", str(tmp_path / "none.jsonl")])
    assert missing.exit_code == 3 and missing.stderr.count("\n") == 1
    empty = tmp_path / "empty.jsonl"
    empty.write_text("garbage\n")
    result = runner.invoke(main, ["optimize", str(folder / "w.json"), "--history", str(empty), "--generations", "1"])
    assert result.exit_code == 3 and "no usable task record" in result.stderr
    resume = runner.invoke(main, ["optimize", str(folder / "w.json"), "--history", str(folder / "h.jsonl"),
                                  "--resume", "--out", str(tmp_path / "x.json")])
    assert resume.exit_code == 2 and "no checkpoint" in resume.stderr


def test_history_generate_cli(tmp_path, setting, simulator_plans_checked):
    _, _, folder = setting
    out = tmp_path / "gen.jsonl"
    truth = tmp_path / "truth.json"
    args = ["history", "generate", str(folder / "w.json"), "--random-tasks", "2", "--runs", "4", "--seed", "9",
            "--truth", str(truth), "--out", str(out)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    records = read_history(out)
    assert len(records.records) == 4 and not records.problems
    assert all(r.outcome == "success" for r in records.records)
    assert len(simulator_plans_checked) == sum(bool(r.actions) for r in records.records)
    assert truth.exists()
    bad = CliRunner().invoke(main, ["history", "generate", str(folder / "w.json"), "--runs", "1", "--seed", "1",
                                    "--out", str(out)])
    assert bad.exit_code == 2


def _local_pool(setting, cost: str):
    """A one-process evaluation pool with the setting's context set."""
    from elvira_pddl.optimize.context import FitnessContext
    from elvira_pddl.optimize.pool import EvaluationPool

    world, records, _ = setting
    config = FitnessConfig(cost=cost)
    pool = EvaluationPool(config, workers=1)
    pool.set_context(FitnessContext.make(world, tuple(tasks_from_history(records)),
                                         ExecutionCostModel.learn(records, world), config.plan_costs))
    return pool


def test_pool_remeasure_plans_again_and_keeps_the_warm_cache(setting, evaluator_plans_checked):
    from elvira_pddl.optimize.jobs import Baseline

    with _local_pool(setting, "planning") as pool:
        first = pool.evaluate([Baseline("rooms")])[0]
        assert pool.evaluate([Baseline("rooms")])[0] is first and pool.reused == 1
        assert pool._local is not None
        warm = len(pool._local.cache)
        hits = pool._local.cache.hits
        again = pool.remeasure([Baseline("rooms"), Baseline("flat")])
        assert len(again) == 2 and pool.jobs == 3
        assert again[0] is not first and again[0].planning_s > 0
        assert [t["plan_length"] for t in again[0].extra["tasks"]] == [t["plan_length"] for t in first.extra["tasks"]]
        assert len(pool._local.cache) == warm and pool._local.cache.hits == hits  # measured on a cache of its own
    assert evaluator_plans_checked


def test_pool_measures_a_pair_task_by_task_each_on_its_own_plans(setting, evaluator_plans_checked):
    """``remeasure_pairs``: the two of a pair scored in one job, task by task, each with its own plans and
    cache; with the exact effort, each the same as scoring it alone."""
    from elvira_pddl.optimize.jobs import Baseline

    with _local_pool(setting, "effort") as pool:
        rooms, flat = pool.evaluate([Baseline("rooms"), Baseline("flat")])
        pairs = pool.remeasure_pairs([(Baseline("rooms"), Baseline("flat")), (Baseline("flat"), Baseline("rooms"))])
        assert pool.jobs == 4
    assert [(a.cost, b.cost) for a, b in pairs] == [(rooms.cost, flat.cost), (flat.cost, rooms.cost)]
    assert rooms.cost != flat.cost  # the two hierarchies plan differently: no plan of one is taken for the other
    for a, b in pairs:
        assert a.extra["sizes"] != b.extra["sizes"] and a.extra["measured_s"] > 0 and b.extra["measured_s"] > 0
    assert evaluator_plans_checked


def test_optimize_remeasures_the_best_it_reports(setting, tmp_path, evaluator_plans_checked):
    world, records, _ = setting
    settings = OptimizeSettings(generations=3, seed=2, workers=1, ga=GAConfig(population_size=6, remeasure=2),
                                fitness=FitnessConfig(cost="planning"))
    result = run_optimize(world, records, settings)
    ga_best = result.ga_evaluation  # the GA's own best (see kept_baseline)
    assert len(ga_best.extra["measurements"]) == 3
    assert set(result.baselines) == {"flat", "rooms", "groups", "community"}
    # the cheapest baseline was measured beside the best when it was crowned
    assert result.reference == min(result.baselines, key=lambda n: (result.baselines[n].cost, n))
    beside = ga_best.extra["reference_cost"]
    assert beside > 0 and result.to_json()["reference"] == {"name": result.reference, "cost_beside_best": beside}
    # optimize returns that baseline exactly when it cost less beside the GA's best
    assert (result.kept_baseline == result.reference) == (beside < ga_best.cost)
    if result.kept_baseline is not None:
        assert result.best_evaluation.cost == beside
    assert evaluator_plans_checked


def test_a_capped_evaluation_stops_early_at_the_cap(setting, evaluator_plans_checked):
    world, records, _ = setting
    tasks = tasks_from_history(records)
    model = ExecutionCostModel.learn(records, world)
    evaluator = HierarchyEvaluator(world, tasks, model, FitnessConfig(cost="planning"))
    hierarchy = baseline_hierarchies(evaluator.plan_world)["rooms"]
    full = evaluator.evaluate(hierarchy)
    assert not full.extra.get("capped") and full.cost > 0
    assert len(evaluator_plans_checked) == sum(t["status"] == "solved" for t in full.extra["tasks"]) > 0
    assert not evaluator.evaluate(hierarchy, cap=100 * full.cost).extra.get("capped")
    cut = evaluator.evaluate(hierarchy, cap=full.cost / 1000)
    assert cut.extra["capped"] and cut.cost == full.cost / 1000
    assert cut.extra["tasks_planned"] < len(tasks) or len(tasks) == 1
