"""Search configurations above the engines: a name is one engine search, or a portfolio of several.

``make_engine(engine, search)`` is how the commands, HPWA's callers and the optimizer get an engine: a search
name of the engine itself ("wastar", "lama-first", ...) gives that engine; a portfolio name (``PORTFOLIOS``)
gives a ``PortfolioEngine`` that runs its stages on the same engine one after the other, each within its own
budget, and answers with the first stage that solves the problem or proves it unsolvable.

The default, ``auto`` (``bench/searches.py`` compares the candidates; bench/RESULTS.md, "Campus scale and
multi-box tasks", has ``auto`` against eight other configurations on 5- and 10-box tasks): for a task that
places at most one box, lazy weighted A* first, which finds the cheapest plans on one-box subproblems within a
fraction of a second; when it has not finished within ``WASTAR_BUDGET_S``, and from the start for a task that
places several boxes (on which weighted A* rarely finishes, and a failed attempt cost most of the task's planning
time; ``PortfolioEngine.for_goal``), lazy greedy search on FF, which solves the large multi-box problems that
weighted A* cannot, within ``GREEDY_BUDGET_S``, its plan made cheaper by ``domains.improve`` (shortest routes,
action elimination, the manipulations reordered); when it does not finish in time, lama-first (greedy search can
stray into a plateau that lama-first's landmarks avoid, and the other way round) within the same budget, improved
the same way; when neither finishes, both again, sharing the time left. Lama-first used to run beside greedy
search, the cheaper plan kept; with the reordering its plans were cheaper on 6 of 30 multi-box tasks by 0.3-3.4%
and dearer on 10 by up to 25%, for up to 2 s of CPU a task (bench/RESULTS.md), so it now runs only when greedy
search fails.

On an engine with a memory cap (the in-process engine) the first two stages are bounded by the memory their
searches fill (``WASTAR_BUDGET_MB``, ``GREEDY_BUDGET_MB``), not by seconds: which stage answers, and with which
plan, is then the same on a quiet and on a loaded machine, so that effort-scored runs (``--cost effort``) repeat
exactly. Lama-first, which Fast Downward runs, has ``GREEDY_BUDGET_S`` times ``MEMORY_SAFETY`` seconds there (a
search the engine cannot cap); the last stage, reached when both fail, runs on time.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

from elvira_pddl.atoms import placed_boxes
from elvira_pddl.domains.improve import edge_costs, improve_plan, metric_cost
from elvira_pddl.domains.problem import Action, Atom, PlanningProblem
from elvira_pddl.errors import UnknownSearch, UsageError
from elvira_pddl.planner.base import Engine, PlanResult, PlanStatus
from elvira_pddl.planner.registry import get_engine

#: The memory (MB) the first stage of ``auto`` (weighted A*) may fill before the greedy stage takes over, on
#: engines with a memory cap (the in-process engine: about 3,400 states a MB on box-domain tasks): a budget
#: that does not depend on the machine's load, so that a run scored by effort is the same run every time.
WASTAR_BUDGET_MB = 1.0
#: The seconds the first stage may take on engines without a memory cap.
WASTAR_BUDGET_S = 0.25
#: On engines with a memory cap that hand a problem to a search they cannot cap (``PortfolioEngine._limit``), a
#: memory-budgeted stage's time budget is this many times ``budget_s``: only a safety net.
MEMORY_SAFETY = 8.0
#: The seconds greedy search (second stage) and lama-first (third stage) may take each; the last stage shares
#: what is left.
GREEDY_BUDGET_S = 2.0
#: The memory (MB) each greedy search of the second stage may fill on engines with a memory cap: what the
#: in-process greedy search fills in about ``GREEDY_BUDGET_S`` (measured on the campus-s history's multi-box
#: subproblems: 40,000-50,000 states a CPU second, 7,000-8,200 states a MB). A search Fast Downward runs for
#: the in-process engine (lama-first) has the time budget times ``MEMORY_SAFETY``.
GREEDY_BUDGET_MB = 12.0
#: Fast Downward's lazy greedy search on FF with unit costs: the "greedy" of engines that do not name it.
GREEDY_FD = ("let(hff,eval_modify_costs(ff(),cost_type=one),"
             "lazy_greedy([hff],preferred=[hff],cost_type=one,reopen_closed=false))")


@dataclass(frozen=True)
class Stage:
    """Searches run one after the other on the same problem, each within ``budget_s`` seconds (None: an equal
    share of the time left, among this stage's searches still to run) or, when ``memory_mb`` is set and the
    engine caps search memory (a field ``max_memory_mb``, a method ``caps_memory``), within that memory
    (``PortfolioEngine._limit``); the cheapest plan found wins, improved by ``domains.improve`` when
    ``improve`` (with its reordering of the manipulations unless not ``reorder``)."""

    searches: tuple[str, ...]
    budget_s: float | None = None
    improve: bool = False
    memory_mb: float | None = None
    reorder: bool = True
    #: the stage runs only for tasks whose goal places at most this many boxes (``atoms.placed_boxes``; None:
    #: for every task): ``PortfolioEngine.for_goal`` starts the portfolio after the leading stages that do not
    #: run for a task (a later stage runs whatever its ``max_placed``)
    max_placed: int | None = None

    def runs_for(self, goal: tuple[Atom, ...]) -> bool:
        """Whether this stage runs for a task of ``goal`` (see ``max_placed``)."""
        return self.max_placed is None or len(placed_boxes(goal)) <= self.max_placed


#: Portfolio name -> its stages, in order.
PORTFOLIOS: dict[str, tuple[Stage, ...]] = {
    "auto": (
        Stage(("wastar",), WASTAR_BUDGET_S, memory_mb=WASTAR_BUDGET_MB, max_placed=1),
        Stage(("greedy",), GREEDY_BUDGET_S, improve=True, memory_mb=GREEDY_BUDGET_MB),
        Stage(("lama-first",), GREEDY_BUDGET_S, improve=True, memory_mb=GREEDY_BUDGET_MB),
        Stage(("lama-first", "greedy"), None, improve=True),
    ),
}
#: The search every command uses unless told otherwise.
DEFAULT_SEARCH = "auto"


@dataclass
class _Tally:
    """Time and effort of the calls a portfolio made so far."""

    wall: float = 0.0
    cpu: float = 0.0
    process: float = 0.0
    expanded: float = 0.0
    work: float = 0.0
    measured: bool = True

    def add(self, result: PlanResult) -> None:
        self.wall += result.planning_time_s
        self.cpu += result.cpu_s
        self.expanded += result.stats.get("expanded", 0.0)
        self.work += result.stats.get("work", 0.0)
        if result.cpu_time_s is None or "process_cpu_s" not in result.stats:
            self.measured = False
        else:
            self.process += result.stats["process_cpu_s"]


@dataclass
class PortfolioEngine:
    """``Engine`` running ``stages`` on engines of one kind until a stage solves or proves unsolvable.

    ``engines[i][j]`` runs search j of stage i. The result is the answering stage's cheapest plan, with the
    time, CPU time and effort of every call made added up, ``stats["stage"]`` (0-based) telling which stage
    answered and ``stats["improved"]`` by how much the improvement lowered the plan's cost. A stage whose calls
    all time out or fail hands on to the next; when none answers, the last call's outcome is returned.
    """

    engines: tuple[tuple[Engine, ...], ...]
    stages: tuple[Stage, ...]
    search: str
    #: the first stage run (``from_stage``): the stages before it are skipped
    start: int = 0
    #: whether the improving stages reorder the manipulations (``without_reordering``)
    reorder: bool = True
    name: str = field(init=False)

    def __post_init__(self) -> None:
        if not self.stages or len(self.stages) != len(self.engines) or not all(self.engines):
            raise ValueError("a portfolio needs at least one stage, and engines for every search of each stage")
        if not 0 <= self.start < len(self.stages):
            raise ValueError(f"a portfolio of {len(self.stages)} stages has no stage {self.start}")
        self.name = self.engines[0][0].name

    @property
    def cache_key(self) -> str:
        """What tells this portfolio's answers from another's in a subproblem cache: its search, the stage it
        starts at, and whether it reorders."""
        key = self.search if self.start == 0 else f"{self.search}@{self.start}"
        return key if self.reorder else f"{key}/no-reorder"

    def without_reordering(self) -> PortfolioEngine:
        """This portfolio with its improving stages keeping the order of the manipulations (routes and action
        elimination only): for the levels above level 1 of HPWA's ``whole`` refinement, where the order of a plan
        is not kept (the level below plans the whole task again, over the children of the nodes the plan used),
        so that reordering it costs time and changes little (``hpwa.refine``; bench/RESULTS.md, "Abstract plans
        not reordered")."""
        return self if not self.reorder else dataclasses.replace(self, reorder=False)

    def from_stage(self, stage: int) -> PortfolioEngine:
        """This portfolio starting at ``stage`` (0-based, as ``stats["stage"]`` counts; never earlier than it
        starts now): for a caller that knows the stages before it would fail on its next problem, as HPWA's
        ``whole`` refinement does below a level that an earlier stage did not solve (``hpwa.refine``)."""
        stage = min(max(stage, self.start), len(self.stages) - 1)
        return self if stage == self.start else dataclasses.replace(self, start=stage)

    def for_goal(self, goal: tuple[Atom, ...]) -> PortfolioEngine:
        """This portfolio for the problems of a task of ``goal`` (world ids): starting at its first stage that
        runs for such a task (``Stage.max_placed``), or at its last. Callers that plan a task through several
        problems (HPWA's levels and chunks) ask once, for the task's goal, not for each problem's goal: a chunk of
        a one-box task can have to put down a box that was in the way."""
        first = next((i for i, stage in enumerate(self.stages) if i >= self.start and stage.runs_for(goal)),
                     len(self.stages) - 1)
        return self.from_stage(first)

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        start = time.perf_counter()
        tally = _Tally()
        last = PlanResult(PlanStatus.TIMEOUT, message="no stage ran")
        for index, (stage, engines) in enumerate(zip(self.stages, self.engines)):
            if index < self.start:
                continue
            solved: list[PlanResult] = []
            for position, engine in enumerate(engines):
                left = None if timeout is None else timeout - (time.perf_counter() - start)
                if left is not None and left <= 0.0:  # out of time: that is the answer, not a stage's error
                    last = PlanResult(PlanStatus.TIMEOUT, message="time limit reached")
                    break
                limit = self._limit(stage, engine, problem, left, len(engines) - position)
                last = engine.solve(problem, limit)
                tally.add(last)
                if last.status is PlanStatus.SOLVED:
                    solved.append(last)
                elif last.status is PlanStatus.UNSOLVABLE:
                    return self._answer(last, tally, index, 0.0)
            if solved:
                return self._best(problem, solved, stage, tally, index)
        return self._answer(last, tally, len(self.stages) - 1, 0.0)

    def improve(self, problem: PlanningProblem, plan: list[Action]) -> tuple[list[Action], float]:
        """``plan`` (valid for ``problem``) improved as this portfolio's improving stages improve their plans, and
        the cost saved; unchanged (saved 0) when no stage improves. HPWA improves its stitched plan with it."""
        improving = [s for s in self.stages if s.improve]
        if not improving:
            return list(plan), 0.0
        costs = edge_costs(problem)
        better = improve_plan(problem, plan, self.reorder and any(s.reorder for s in improving))
        return better, float(metric_cost(problem, plan, costs) - metric_cost(problem, better, costs))

    @staticmethod
    def _limit(stage: Stage, engine: Engine, problem: PlanningProblem, left: float | None,
               to_run: int) -> float | None:
        """The time limit of ``engine``'s call in ``stage`` with ``left`` seconds left and ``to_run`` searches of
        the stage still to run (this one included).

        A stage with a memory budget, on an engine that caps this problem's search memory (``caps_memory``), has
        no time limit of its own: the memory is the budget, so the call does the same work, and answers the
        same, on a quiet and on a loaded machine. Where the engine hands the problem to a search it cannot cap
        (Fast Downward for lama-first), the stage's seconds times ``MEMORY_SAFETY``: rarely reached."""
        budget = stage.budget_s
        caps = getattr(engine, "caps_memory", None) if stage.memory_mb is not None else None
        if caps is not None:
            if caps(problem):
                return left
            if budget is not None:
                budget *= MEMORY_SAFETY
        if budget is None:
            return None if left is None else left / to_run
        return budget if left is None else min(budget, left)

    def _best(self, problem: PlanningProblem, solved: list[PlanResult], stage: Stage, tally: _Tally,
              index: int) -> PlanResult:
        begin, cpu_begin = time.perf_counter(), time.thread_time()
        options = []
        for result in solved:
            plan = (improve_plan(problem, result.plan, stage.reorder and self.reorder) if stage.improve
                    else list(result.plan))
            options.append((metric_cost(problem, plan), plan, result))
        cost, plan, result = min(options, key=lambda o: o[0])
        before = min(metric_cost(problem, r.plan) for r in solved)
        tally.wall += time.perf_counter() - begin
        tally.cpu += time.thread_time() - cpu_begin
        best = PlanResult(PlanStatus.SOLVED, plan, cost, 0.0, dict(result.stats), result.message)
        return self._answer(best, tally, index, float(before - cost))

    @staticmethod
    def _answer(result: PlanResult, tally: _Tally, stage: int, improved: float) -> PlanResult:
        stats = dict(result.stats)
        stats.update(expanded=tally.expanded, work=tally.work, stage=float(stage), improved=improved)
        if tally.measured:
            stats["process_cpu_s"] = tally.process
        else:
            stats.pop("process_cpu_s", None)
        return PlanResult(result.status, result.plan, result.planner_cost, tally.wall, stats, result.message,
                          tally.cpu if tally.measured else None)


def _stage_engine(engine: str, search: str, memory_mb: float | None = None) -> Engine | None:
    """``search`` on ``engine`` (with its memory cap set to ``memory_mb`` when it has one), or None when the
    engine does not run it; "greedy" is Fast Downward's lazy greedy string where the engine has no search of that
    name but takes search strings."""
    for name in (search, GREEDY_FD) if search == "greedy" else (search,):
        try:
            made = get_engine(engine, name)
        except UnknownSearch:  # the engine does not run it
            continue
        if memory_mb is not None and dataclasses.is_dataclass(made) and hasattr(made, "max_memory_mb"):
            made = dataclasses.replace(made, max_memory_mb=memory_mb)  # type: ignore[type-var]
        return made
    return None


def make_engine(engine: str, search: str = DEFAULT_SEARCH) -> Engine:
    """The engine called ``engine`` running ``search``: a portfolio of ``PORTFOLIOS`` (each stage keeping the
    searches the engine runs) or one of the engine's own searches (``UsageError`` for unknown names, from the
    engine registry)."""
    stages = PORTFOLIOS.get(search)
    if stages is None:
        try:
            return get_engine(engine, search)
        except UnknownSearch as exc:  # the engine knows its own searches; the portfolios are ours
            raise UnknownSearch(search, (*PORTFOLIOS, *exc.names), exc.strings, exc.where) from None
    return portfolio_engine(engine, stages, search)


def portfolio_engine(engine: str, stages: tuple[Stage, ...], name: str) -> PortfolioEngine:
    """The portfolio of ``stages`` on ``engine``, each stage keeping the searches the engine runs."""
    kept: list[tuple[Stage, tuple[Engine, ...]]] = []
    for stage in stages:
        engines = tuple(e for e in (_stage_engine(engine, s, stage.memory_mb) for s in stage.searches)
                        if e is not None)
        if engines:
            kept.append((stage, engines))
    if not kept:
        get_engine(engine)  # an unknown engine name: the registry's error
        raise UsageError(f"engine {engine!r} runs none of the searches of {name!r}")
    return PortfolioEngine(tuple(e for _, e in kept), tuple(s for s, _ in kept), name)
