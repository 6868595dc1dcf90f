"""Generate a task history by simulation: draw tasks by frequency, plan, execute, log.

The world carries over from run to run (boxes stay where the last task left them, the robot starts where it
stopped). Per run: a task whose goal already holds is logged as a success with no actions; a planner that
raises ``Unsolvable``, ``PlannerTimeout`` or ``PlannerFailure`` gives an ``aborted`` record; an inapplicable
action gives a ``failure`` record with the actions completed before it; a plan that executes but leaves the goal
false is a ``failure`` too. Each record's ``t`` is the task's start; the clock then advances by the execution
time plus ``gap_s``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from elvira_pddl.atoms import Action, Atom
from elvira_pddl.errors import BadInput, PlannerFailure, PlannerTimeout, Unsolvable
from elvira_pddl.execution.simulator import Execution, ExecutionError, execute
from elvira_pddl.execution.truth import TrueDurations
from elvira_pddl.history import ActionRecord, HistoryRecord
from elvira_pddl.tasks import Task, goal_holds
from elvira_pddl.world import World

#: A planner: (world, goal atoms in world ids) -> ground plan in world ids.
Planner = Callable[[World, tuple[Atom, ...]], list[Action]]


def generate_history(
    world: World,
    tasks: list[Task],
    runs: int,
    rng: np.random.Generator,
    planner: Planner,
    truth: TrueDurations,
    start_t: float = 0.0,
    gap_s: float = 300.0,
    on_run: Callable[[HistoryRecord], None] | None = None,
) -> list[HistoryRecord]:
    """Simulate ``runs`` task requests drawn with probability proportional to ``Task.frequency``; ``on_run`` is
    called with each record as soon as its run is done."""
    if runs < 0:
        raise BadInput(f"runs must be >= 0, got {runs}")
    if runs == 0:
        return []
    weights = np.array([t.frequency for t in tasks], dtype=float)
    if not tasks or weights.sum() <= 0:
        raise BadInput("no task with a frequency > 0 to draw from")
    probabilities = weights / weights.sum()
    records: list[HistoryRecord] = []
    t = start_t
    for _ in range(runs):
        task = tasks[int(rng.choice(len(tasks), p=probabilities))]
        outcome, execution = _run(world, task, planner, truth, rng)
        steps = tuple(ActionRecord(a, d) for a, d in zip(execution.actions, execution.durations))
        records.append(HistoryRecord(t, task.name, task.goal, steps, outcome, world.version))
        if on_run is not None:
            on_run(records[-1])
        world = execution.world
        t += execution.total_s + gap_s
    return records


def _run(
    world: World, task: Task, planner: Planner, truth: TrueDurations, rng: np.random.Generator
) -> tuple[str, Execution]:
    """Plan and execute one task; the outcome and what was executed."""
    if goal_holds(world, task.goal):
        return "success", Execution(world, [], [])
    try:
        plan = planner(world, task.goal)
    except (Unsolvable, PlannerTimeout, PlannerFailure):
        return "aborted", Execution(world, [], [])
    try:
        execution = execute(world, plan, truth, rng)
    except ExecutionError as exc:
        return "failure", exc.execution
    return ("success" if goal_holds(execution.world, task.goal) else "failure"), execution
