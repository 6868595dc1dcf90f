"""Both planner engines on small real boxnav problems: plans are checked by three independent validators."""

from __future__ import annotations

import dataclasses
import multiprocessing
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import pytest
from independent import check_problem_plan, validate_pyperplan

from elvira_pddl.domains.pddl import domain_pddl, problem_pddl
from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.domains.semantics import plan_cost, simulate
from elvira_pddl.domains.validate import validate_with_up
from elvira_pddl.errors import UsageError
from elvira_pddl.planner import PlanStatus
from elvira_pddl.planner.fast_engine import FastEngine
from elvira_pddl.planner.registry import ENGINE_NAMES, get_engine
from elvira_pddl.planner.up_engine import UpEngine
from elvira_pddl.planner.up_fd import PrivateSasFastDownward, PrivateSasFastDownwardOptimal

LOCATIONS = ("p1", "p2", "p3", "p4", "p5", "z")
#: a line p1-p2-p3-p4-p5 with a costly shortcut p1-p5; z is unreachable
EDGES = (("p1", "p2", 100), ("p2", "p3", 120), ("p3", "p4", 90), ("p4", "p5", 110), ("p1", "p5", 500))


def _problem(name: str, boxes=(), on_floor=(), on=(), goal=(), robot: str = "p1", holding: str | None = None,
             use_costs: bool = True) -> PlanningProblem:
    return PlanningProblem(name, LOCATIONS, EDGES, tuple(boxes), robot, tuple(on_floor), tuple(on), tuple(goal),
                           holding=holding, use_costs=use_costs)


SOLVABLE = {
    "navigation": _problem("navigation", goal=[("robot-at", "p4")]),
    # g is under a and b at p3; it has to end on the floor at p5
    "buried": _problem("buried", boxes=["g", "a", "b"], on_floor=[("g", "p3")], on=[("a", "g"), ("b", "a")],
                       goal=[("box-at", "g", "p5"), ("on-floor", "g"), ("robot-at", "p1")]),
    # three boxes on the floor in three places become the tower c (bottom), b, a at p2
    "stack": _problem("stack", boxes=["a", "b", "c"], on_floor=[("a", "p1"), ("b", "p4"), ("c", "p5")],
                      goal=[("on", "a", "b"), ("on", "b", "c"), ("box-at", "c", "p2")]),
    # the robot starts with a in its hand and must put it on b; the tower's box-at holds for a as well
    "holding": _problem("holding", boxes=["a", "b"], on_floor=[("b", "p3")], holding="a",
                        goal=[("on", "a", "b"), ("box-at", "a", "p3"), ("hand-empty",)]),
}
UNSOLVABLE = {
    "unreachable-place": _problem("unreachable", goal=[("robot-at", "z")]),
    "box-to-unreachable": _problem("box-z", boxes=["a"], on_floor=[("a", "p2")], goal=[("box-at", "a", "z")]),
    "box-on-itself": _problem("self", boxes=["a"], on_floor=[("a", "p2")], goal=[("on", "a", "a")]),
    "two-places-at-once": _problem("twice", goal=[("robot-at", "p2"), ("robot-at", "p3")]),
    "box-out-of-reach": _problem("reach", boxes=["a", "b"], on_floor=[("a", "p2"), ("b", "z")],
                                 goal=[("on", "a", "b")]),
}
ENGINES = {"fast": FastEngine, "up": UpEngine}


def _variant(problem: PlanningProblem, use_costs: bool) -> PlanningProblem:
    return dataclasses.replace(problem, use_costs=use_costs)


def hard_problem(boxes: int = 9, places: int = 8) -> PlanningProblem:
    """Reverse a tower of ``boxes`` and carry it across a complete graph: far beyond A*/LM-cut in 0.5 s."""
    locations = tuple(f"q{i}" for i in range(places))
    edges = tuple((locations[i], locations[j], 100 + i + j) for i in range(places) for j in range(i + 1, places))
    names = tuple(f"b{i}" for i in range(boxes))
    on = tuple((names[i + 1], names[i]) for i in range(boxes - 1))
    goal = tuple(("on", names[i], names[i + 1]) for i in range(boxes - 1)) + (("box-at", names[0], "q7"),)
    return PlanningProblem("hard", locations, edges, names, "q0", ((names[0], "q0"),), on, goal)


def _check_plan(problem: PlanningProblem, plan: list) -> None:
    simulate(problem, plan)
    validate_with_up(problem, plan)
    if not problem.use_costs:  # pyperplan ignores action costs
        validate_pyperplan(domain_pddl(False), problem_pddl(problem), plan)
    check_problem_plan(problem, plan, tarski=True)  # validity does not depend on costs: the STRIPS export


@pytest.mark.parametrize("use_costs", [False, True], ids=["unit", "costs"])
@pytest.mark.parametrize("search", ["lama-first", "optimal"])
@pytest.mark.parametrize("problem_name", list(SOLVABLE))
@pytest.mark.parametrize("engine_name", list(ENGINES))
def test_engines_solve_with_valid_plans(engine_name, problem_name, search, use_costs):
    problem = _variant(SOLVABLE[problem_name], use_costs)
    result = ENGINES[engine_name](search).solve(problem, timeout=60)
    assert result.status is PlanStatus.SOLVED, result.message
    _check_plan(problem, result.plan)
    expected_cost = plan_cost(problem, result.plan) if use_costs else len(result.plan)
    assert result.planner_cost == expected_cost
    assert result.stats["expanded"] >= 0 and result.stats["search_time_s"] >= 0
    assert result.planning_time_s > 0


@pytest.mark.parametrize("use_costs", [False, True], ids=["unit", "costs"])
@pytest.mark.parametrize("problem_name", list(SOLVABLE))
def test_optimal_search_gives_the_same_cost_from_both_engines(problem_name, use_costs):
    problem = _variant(SOLVABLE[problem_name], use_costs)
    fast = FastEngine("optimal").solve(problem, timeout=60)
    up = UpEngine("optimal").solve(problem, timeout=60)
    assert fast.solved and up.solved
    assert fast.planner_cost == up.planner_cost
    check_problem_plan(problem, fast.plan)
    check_problem_plan(problem, up.plan)


def _optimal_cost(problem: PlanningProblem) -> float | None:
    """The optimal search's cost, once its plan is checked independently."""
    result = FastEngine("optimal").solve(problem)
    check_problem_plan(problem, result.plan)
    return result.planner_cost


def test_optimal_costs_are_the_known_optima():
    # buried: 2 unstacks, 2 put-downs, pick-up and put-down of g; walk p1-p3, p3-p5, back along the line
    # (220 + 200 + 420) with costs, back by the shortcut (2 + 2 + 1 moves) without
    assert _optimal_cost(SOLVABLE["buried"]) == 6 + 840
    assert _optimal_cost(_variant(SOLVABLE["buried"], False)) == 6 + 5
    # the shortcut p1-p5 (500) is dearer than the line (420) with costs, cheaper in steps without
    assert _optimal_cost(_problem("n", goal=[("robot-at", "p5")])) == 420
    assert _optimal_cost(_problem("n", goal=[("robot-at", "p5")], use_costs=False)) == 1


@pytest.mark.parametrize("problem_name", list(UNSOLVABLE))
@pytest.mark.parametrize("search", ["lama-first", "optimal"])
@pytest.mark.parametrize("engine_name", list(ENGINES))
def test_unsolvable_problems_are_reported(engine_name, search, problem_name):
    result = ENGINES[engine_name](search).solve(UNSOLVABLE[problem_name], timeout=60)
    assert result.status is PlanStatus.UNSOLVABLE, result.message
    assert result.plan == []


def _watch_children(stop: threading.Event, seen: dict) -> None:
    import psutil

    me = psutil.Process()
    while not stop.is_set():
        for child in me.children(recursive=True):
            try:
                seen[child.pid] = child
            except psutil.Error:
                pass
        time.sleep(0.005)


@pytest.mark.parametrize("engine_name", list(ENGINES))
def test_tiny_timeout_on_a_hard_problem_stops_the_planner(engine_name):
    psutil = pytest.importorskip("psutil")
    # A limited call first: the up engine's fork server (long-lived by design, as multiprocessing's resource
    # tracker) is then running and ready, so the call below meets the limit in the planner, not while the
    # server is still loading (a call that starts after its limit is stopped later, once it has started).
    warm = ENGINES[engine_name]("optimal").solve(SOLVABLE["navigation"], timeout=60)
    assert warm.solved
    check_problem_plan(SOLVABLE["navigation"], warm.plan)
    before = {child.pid for child in psutil.Process().children(recursive=True)}  # e.g. multiprocessing's tracker
    seen: dict = {}
    stop = threading.Event()
    watcher = threading.Thread(target=_watch_children, args=(stop, seen))
    watcher.start()
    start = time.perf_counter()
    try:
        result = ENGINES[engine_name]("optimal").solve(hard_problem(), timeout=0.5)
    finally:
        elapsed = time.perf_counter() - start
        stop.set()
        watcher.join()
    assert result.status is PlanStatus.TIMEOUT
    assert elapsed < 10
    seen = {pid: proc for pid, proc in seen.items() if pid not in before}
    assert seen, "the planner process was never seen"
    def running(proc) -> bool:
        try:
            return proc.is_running() and proc.status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False

    for proc in seen.values():
        # killed, but a SIGKILL takes effect asynchronously: a loaded machine may show it for a moment longer
        grace = time.monotonic() + 2.0
        while running(proc) and time.monotonic() < grace:
            time.sleep(0.01)
        assert not running(proc), f"planner process {proc.pid} still running 2 s after the call returned"
    assert {child.pid for child in psutil.Process().children()} <= before, "a planner process was left unreaped"


@pytest.mark.parametrize("engine_name", list(ENGINES))
def test_concurrent_calls_from_threads(engine_name):
    problems = [_variant(p, costs) for p in SOLVABLE.values() for costs in (False, True)]
    engine = ENGINES[engine_name]("optimal")
    expected = [FastEngine("optimal").solve(p).planner_cost for p in problems]
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda p: engine.solve(p, timeout=60), problems))
    assert [r.status for r in results] == [PlanStatus.SOLVED] * len(problems)
    assert [r.planner_cost for r in results] == expected
    for problem, result in zip(problems, results):
        simulate(problem, result.plan)
        check_problem_plan(problem, result.plan)


def _tagged_problem(tag: str) -> PlanningProblem:
    """A small stack task whose every name starts with ``tag`` (so a plan for another task cannot pass)."""
    places = tuple(f"{tag}{i}" for i in range(5))
    edges = tuple((places[i], places[i + 1], 10 + i) for i in range(4))
    return PlanningProblem(tag, places, edges, (f"{tag}a", f"{tag}b"), places[0], ((f"{tag}a", places[2]),),
                           ((f"{tag}b", f"{tag}a"),), (("on", f"{tag}a", f"{tag}b"), ("robot-at", places[4])))


def _solve_in_process(args: tuple[str, PlanningProblem]) -> tuple[str, list]:
    engine_name, problem = args
    result = get_engine(engine_name, "optimal").solve(problem, timeout=60)
    if not result.solved:
        return f"{result.status.value}: {result.message}", []
    simulate(problem, result.plan)
    return "ok", [tuple(step) for step in result.plan]


@pytest.mark.parametrize("engine_name", list(ENGINES))
def test_parallel_calls_in_separate_processes(engine_name):
    """Processes planning at once from the same working directory do not see each other's files."""
    problems = [_tagged_problem(tag) for tag in ("u", "v", "w") * 4]
    with ProcessPoolExecutor(max_workers=3, mp_context=multiprocessing.get_context("spawn")) as pool:
        results = list(pool.map(_solve_in_process, [(engine_name, p) for p in problems]))
    assert [verdict for verdict, _ in results] == ["ok"] * len(problems)
    for problem, (_, plan) in zip(problems, results):  # each plan solves its own task (names are tagged)
        check_problem_plan(problem, plan)


@pytest.mark.parametrize("planner", [PrivateSasFastDownward, PrivateSasFastDownwardOptimal])
def test_up_planners_keep_the_translator_output_in_their_temporary_directory(planner):
    cmd = planner()._get_cmd("/tmp/up1/domain.pddl", "/tmp/up1/problem.pddl", "/tmp/up1/plan.txt")
    assert cmd[cmd.index("--sas-file") + 1] == "/tmp/up1/output.sas"


def test_registry_names_and_errors():
    assert ENGINE_NAMES == ("inprocess", "fast", "up")
    assert isinstance(get_engine("fast"), FastEngine)
    assert isinstance(get_engine("up", "optimal"), UpEngine)
    blind = get_engine("fast", "astar(blind())").solve(SOLVABLE["stack"])
    assert blind.solved
    check_problem_plan(SOLVABLE["stack"], blind.plan)
    with pytest.raises(UsageError, match="unknown engine 'ff'"):
        get_engine("ff")
    with pytest.raises(UsageError, match="unknown search"):
        get_engine("fast", "lama")
    with pytest.raises(UsageError, match="unknown search"):
        get_engine("up", "astar(blind())")


def test_a_search_string_fast_downward_cannot_parse_is_a_usage_error():
    with pytest.raises(UsageError, match="no_such_search") as info:
        FastEngine("no_such_search()").solve(SOLVABLE["navigation"])
    assert "\n" not in str(info.value)


def test_fast_engine_measures_the_cpu_time_of_the_planner_process():
    # the planner searches for about a second before its limit: that is CPU time of its own process (far more
    # than its start-up's few milliseconds, even when the machine's other jobs leave it a fraction of a core)
    result = FastEngine("optimal").solve(hard_problem(), timeout=1.0)
    assert result.status is PlanStatus.TIMEOUT
    process = result.stats["process_cpu_s"]
    assert 0.1 <= process <= result.planning_time_s + 0.05
    assert result.cpu_time_s is not None and result.cpu_time_s >= process
    solved = FastEngine().solve(SOLVABLE["buried"], timeout=60)
    assert solved.solved and 0 < solved.stats["process_cpu_s"] <= solved.cpu_s
    check_problem_plan(SOLVABLE["buried"], solved.plan)
    # the UP engine runs its planner out of our sight: its CPU figure falls back to the wall time
    up = UpEngine().solve(SOLVABLE["navigation"], timeout=60)
    assert up.cpu_time_s is None and up.cpu_s == up.planning_time_s
    check_problem_plan(SOLVABLE["navigation"], up.plan)


def test_without_a_pidfd_the_planner_still_runs_and_stops(monkeypatch):
    def unsupported(pid: int) -> int:
        raise OSError(38, "Function not implemented")

    monkeypatch.setattr("os.pidfd_open", unsupported)
    solved = FastEngine().solve(SOLVABLE["buried"], timeout=60)
    assert solved.solved and solved.cpu_time_s is None and "process_cpu_s" not in solved.stats
    _check_plan(SOLVABLE["buried"], solved.plan)
    stopped = FastEngine("optimal").solve(hard_problem(), timeout=0.3)
    assert stopped.status is PlanStatus.TIMEOUT and stopped.planning_time_s < 5
