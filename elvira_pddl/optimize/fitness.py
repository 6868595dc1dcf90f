"""Fitness of a hierarchy, the paper's eq. 11: 1 / sum over tasks of freq(t) * (p(t) + h(t)).

``p(t)`` is the HPWA planning time for the task on that hierarchy (CPU time: ours plus the planner process's,
so that a loaded machine does not make one hierarchy look slower than another scored at a quieter moment);
``h(t)`` the execution time of the plan it
produces, estimated by the execution-cost model learned from the task history. Costs are in seconds, the p and
h sums are always reported apart. Four cost kinds:

- ``time``: measured planning time plus estimated execution time (the paper's choice; the default);
- ``planning``: measured planning time only;
- ``effort``: a deterministic stand-in for planning time (per planner call, ground action and expanded state,
  scaled to seconds with constants measured for the fast engine) plus estimated execution time: for tests and
  reproducible runs;
- ``planning-effort``: that stand-in alone, the deterministic counterpart of ``planning``: a GA ranking by it is
  not misled by the machine's drifting speed, which moves measured planning times by more than the differences
  between good hierarchies (bench/RESULTS.md).

Every evaluation records the measured planning time in ``extra["measured_s"]`` and the effort in
``extra["effort_s"]``, whatever the kind, so that the two can be compared over a run.

With ``plan_costs="learned"`` (the default) the planner minimises the estimated driving time: it plans on the
cost model's ``learned_world`` (same places and connections, effective lengths), so a corridor the robot has
found slow looks long; ``"distance"`` plans on the metres of the world file.

Planning time counts cached subproblems at the time they took when they were solved, so the cache speeds the
optimizer up without making any hierarchy look cheaper than it is.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.ahgraph import Hierarchy, build_hierarchy
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.methods import plan_task
from elvira_pddl.optimize.kinds import CostKind, PlanCosts
from elvira_pddl.planner.base import Engine, PlanStatus
from elvira_pddl.planner.registry import DEFAULT_ENGINE, EngineName
from elvira_pddl.plans.records import PlanMethod, Refinement, TaskPlan
from elvira_pddl.searches import DEFAULT_SEARCH, make_engine
from elvira_pddl.tasks import Task
from elvira_pddl.world import World

#: Effort model of one fast-engine call (seconds): process start, per ground action, per expanded state.
EFFORT_CALL_S = 0.008
EFFORT_ACTION_S = 2.0e-5
EFFORT_STATE_S = 5.0e-5
#: What a task that the hierarchy fails to plan costs on top of the time spent (seconds).
FAILURE_PENALTY_S = 3600.0
#: The shortest time limit a task gets under a cap.
MIN_TASK_LIMIT_S = 0.05


@dataclass(frozen=True)
class FitnessConfig:
    """How hierarchies are scored: cost kind and the HPWA settings used to plan each task."""

    cost: CostKind = CostKind.TIME
    refinement: Refinement = Refinement.WHOLE
    window: int = 2
    timeout_s: float = 60.0
    engine: EngineName = DEFAULT_ENGINE
    search: str = DEFAULT_SEARCH
    plan_costs: PlanCosts = PlanCosts.LEARNED
    #: an evaluation stops once its cost passes this many times the best cost known (None: never; see
    #: ``HierarchyEvaluator.evaluate``)
    cap_factor: float | None = None

    def __post_init__(self) -> None:
        """Names given as strings become the enums (``ValueError`` for an unknown one)."""
        object.__setattr__(self, "cost", CostKind(self.cost))
        object.__setattr__(self, "refinement", Refinement(self.refinement))
        object.__setattr__(self, "plan_costs", PlanCosts(self.plan_costs))
        object.__setattr__(self, "engine", EngineName(self.engine))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: enums as their names."""
        return {k: v.value if isinstance(v, enum.Enum) else v for k, v in asdict(self).items()}


def effort_seconds(plan: TaskPlan) -> float:
    """The deterministic planning effort of a planned task, in seconds (see the module docstring)."""
    total = 0.0
    for record in plan.levels:
        for sub in record.subproblems:
            total += EFFORT_CALL_S + EFFORT_ACTION_S * sub.actions + EFFORT_STATE_S * sub.expanded
    return total


def planning_seconds(plan: TaskPlan) -> float:
    """Measured planning time: the CPU time of planning (this process and the planner's), cached subproblems
    counted at the time they took when first solved; wall time when the engine could not measure CPU time."""
    if plan.cpu_time_s is not None:
        return plan.cpu_time_s + plan.cached_cpu_s
    return plan.planning_time_s + plan.cached_time_s


def history_cost(kind: CostKind, planning: float, execution: float, failures: int) -> float:
    """A hierarchy's cost from its frequency-weighted planning and execution parts and its failed tasks: the
    execution part counts where the kind adds it (a failed task's is ``FAILURE_PENALTY_S``); where it does not,
    each failed task adds ``FAILURE_PENALTY_S``."""
    cost = planning + execution if kind.with_execution else planning + FAILURE_PENALTY_S * failures
    return cost if math.isfinite(cost) else math.inf


@dataclass(frozen=True)
class TaskScore:
    """One task planned on a hierarchy: its planning part (the measured time or the effort, as the cost kind
    says), the estimated execution time, both planning figures, and how it ended (``failed``: not solved;
    ``cut``: stopped by a limit shorter than the configuration's, so its cost is a lower bound)."""

    planning_s: float
    execution_s: float
    effort_s: float
    measured_s: float
    failed: bool
    cut: bool
    plan: TaskPlan


@dataclass
class _Tally:
    """One hierarchy's evaluation under way: the frequency-weighted parts so far, its tasks, and the capped
    evaluation once its cost has passed the cap."""

    hierarchy: Hierarchy
    planning: float = 0.0
    execution: float = 0.0
    effort: float = 0.0
    measured: float = 0.0
    failures: int = 0
    per_task: list[dict[str, Any]] = field(default_factory=list)
    capped: Evaluation | None = None

    def cost_so_far(self, kind: CostKind) -> float:
        return self.planning + self.execution if kind.with_execution else self.planning

    def _common(self) -> dict[str, Any]:
        return {"effort_s": self.effort, "measured_s": self.measured, "levels": self.hierarchy.depth,
                "sizes": [lv.graph.number_of_nodes() for lv in self.hierarchy.levels]}

    def add(self, kind: CostKind, task: Task, score: TaskScore, cap: float | None) -> None:
        self.effort += task.frequency * score.effort_s
        self.measured += task.frequency * score.measured_s
        self.failures += score.failed
        self.planning += task.frequency * score.planning_s
        self.execution += task.frequency * score.execution_s
        if cap is not None and (score.cut or self.cost_so_far(kind) > cap):
            self.capped = Evaluation(cap, self.planning, self.execution, {
                "capped": True, "cap": cap, "tasks_planned": len(self.per_task) + 1, **self._common()})
            return
        result = score.plan
        self.per_task.append({
            "task": task.name, "status": result.status.value, "p_s": round(score.planning_s, 6),
            "h_s": round(score.execution_s, 3), "calls": result.calls, "expanded": result.expanded,
            "plan_length": len(result.plan),
        })

    def evaluation(self, kind: CostKind) -> Evaluation:
        if self.capped is not None:
            return self.capped
        return Evaluation(history_cost(kind, self.planning, self.execution, self.failures), self.planning,
                          self.execution, {"tasks": self.per_task, "failures": self.failures, **self._common()})


@dataclass
class HierarchyEvaluator:
    """Scores hierarchies of one world on a weighted task set; keeps a warm engine and a subproblem cache."""

    world: World
    tasks: list[Task]
    cost_model: ExecutionCostModel
    config: FitnessConfig = field(default_factory=FitnessConfig)
    engine: Engine | None = None
    cache: SubproblemCache = field(default_factory=SubproblemCache)
    plan_world: World = field(init=False)

    def __post_init__(self) -> None:
        if self.engine is None:
            self.engine = make_engine(self.config.engine, self.config.search)
        self.plan_world = self.cost_model.learned_world() if self.config.plan_costs is PlanCosts.LEARNED else self.world

    def hierarchy(self, parent_maps: list[dict[str, str]], name: str = "candidate") -> Hierarchy:
        """The AH-graph of parent maps over the world the planner plans on."""
        return build_hierarchy(self.plan_world, parent_maps, name=name)

    def plan(self, hierarchy: Hierarchy, task: Task, timeout: float | None = None) -> TaskPlan:
        """Plan one task with HPWA on ``hierarchy`` (validated by the in-process simulator) within ``timeout``
        seconds (default: the configuration's)."""
        assert self.engine is not None
        return plan_task(
            self.plan_world, task.goal, self.engine, hierarchy, PlanMethod.HPWA,
            timeout=self.config.timeout_s if timeout is None else timeout,
            validate=False, refinement=self.config.refinement, window=self.config.window, cache=self.cache,
        )

    def score_task(self, hierarchy: Hierarchy, task: Task, limit: float | None = None) -> TaskScore:
        """Plan ``task`` on ``hierarchy`` within ``limit`` seconds (default: the configuration's) and score it
        (unweighted: the caller weighs by ``task.frequency``)."""
        limit = self.config.timeout_s if limit is None else limit
        result = self.plan(hierarchy, task, limit)
        effort, measured = effort_seconds(result), planning_seconds(result)
        cut = result.status is PlanStatus.TIMEOUT and limit < self.config.timeout_s
        if result.solved:
            h = self.cost_model.estimate(result.plan)
        else:
            h = 0.0 if cut else FAILURE_PENALTY_S
        return TaskScore(measured if self.config.cost.measured else effort, h, effort, measured,
                         failed=not result.solved and not cut, cut=cut, plan=result)

    def evaluate(self, hierarchy: Hierarchy, cap: float | None = None) -> Evaluation:
        """The eq. 11 denominator for ``hierarchy`` (built with ``self.hierarchy``) with its p and h parts.

        With a ``cap`` the evaluation stops as soon as the cost passes it (each task's time limit is what the
        cap leaves, when the cost is measured time): such a hierarchy is worse than the cap, its cost is the cap
        and ``extra["capped"]`` is set. A bad hierarchy then costs a few times the best one's time to score,
        not the time limit of every task."""
        return self.evaluate_together([hierarchy], cap, [self.cache])[0]

    def evaluate_together(self, hierarchies: Sequence[Hierarchy], cap: float | None = None,
                          caches: Sequence[SubproblemCache] | None = None) -> list[Evaluation]:
        """``evaluate`` of each of ``hierarchies``, task by task: every task is planned on each hierarchy, one
        after the other (the order reversed from one task to the next), each hierarchy with its own subproblem
        cache (``caches``; default: a new, empty one each). A hierarchy's measurements of one task then lie
        milliseconds from the others', so a change of the machine's speed falls on all of them alike."""
        kind = self.config.cost
        tallies = [_Tally(h) for h in hierarchies]
        own = [SubproblemCache() for _ in hierarchies] if caches is None else list(caches)
        warm = self.cache
        try:
            for t, task in enumerate(self.tasks):
                order = range(len(tallies)) if t % 2 == 0 else range(len(tallies) - 1, -1, -1)
                for i in order:
                    tally = tallies[i]
                    if tally.capped is not None:
                        continue
                    limit = self.config.timeout_s
                    if cap is not None and kind.measured and task.frequency > 0:
                        limit = min(limit, max(MIN_TASK_LIMIT_S, (cap - tally.cost_so_far(kind)) / task.frequency))
                    self.cache = own[i]
                    tally.add(kind, task, self.score_task(tally.hierarchy, task, limit), cap)
        finally:
            self.cache = warm
        return [tally.evaluation(kind) for tally in tallies]
