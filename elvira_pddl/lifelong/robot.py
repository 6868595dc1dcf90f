"""The robot's side of the tasks loop: a mission executed segment by segment, re-planned when it must be.

A plan is executed in **segments** with the hand empty at both ends: a single move, or a manipulation from the
pick-up/unstack to the put-down/stack that ends it (the moves carrying the box included). A segment is applied
to the world when it starts (``sim.execute`` with the true durations) and takes its measured time; world events
arriving meanwhile only affect the segments after it. Before each segment the mission is **re-planned** from the
current world when a world event removed a place, connection or box that the rest of the plan needs
(``needs_replan``, set by the simulation), when the next segment is no longer applicable, or when the plan ran
out before the goal holds. After a task, an operator puts the boxes back where the scene has them
(``restore_events``), as in the paper, where a person did the manipulation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

import numpy as np

from elvira_pddl.atoms import Action, Atom
from elvira_pddl.execution.simulator import ExecutionError, execute
from elvira_pddl.execution.truth import TrueDurations
from elvira_pddl.history import ActionRecord, HistoryRecord
from elvira_pddl.lifelong.events import MoveBox, apply_event
from elvira_pddl.tasks import Task, goal_holds
from elvira_pddl.world import World

#: (world, goal) -> a plan of world ids, or None when the planner finds none.
GoalPlanner = Callable[[World, tuple[Atom, ...]], list[Action] | None]
#: Plans made for one task at most (the first one and the re-plans).
MAX_PLANS = 4
_ENDS_MANIPULATION = ("put-down", "stack")


def segment_length(plan: list[Action]) -> int:
    """How many actions the first segment of ``plan`` has (a move, or a whole manipulation)."""
    if plan[0][0] == "move":
        return 1
    for i, action in enumerate(plan):
        if action[0] in _ENDS_MANIPULATION:
            return i + 1
    return len(plan)


def vanished(world: World, plan: list[Action]) -> bool:
    """Whether an action of ``plan`` needs a place, box or connection the world no longer has."""
    graph = world.graph()
    for action in plan:
        args = action[1:]
        if any(a not in world.places and a not in world.boxes for a in args):
            return True
        if action[0] == "move" and not graph.has_edge(*args):
            return True
    return False


@dataclass
class Mission:
    """A task being executed: its remaining plan and what has been executed so far."""

    task: Task
    start_t: float
    start_version: int
    plan: list[Action] = field(default_factory=list)
    done: list[ActionRecord] = field(default_factory=list)
    plans: int = 0
    needs_replan: bool = True

    def record(self, outcome: str) -> HistoryRecord:
        """The history record of the finished mission."""
        return HistoryRecord(self.start_t, self.task.name, self.task.goal, tuple(self.done), outcome,
                             self.start_version)

    def to_dict(self) -> dict[str, Any]:
        return {
            "task": {"name": self.task.name, "goal": [list(a) for a in self.task.goal],
                     "frequency": self.task.frequency},
            "start_t": self.start_t, "start_version": self.start_version,
            "plan": [list(a) for a in self.plan],
            "done": [[list(r.action), r.duration_s] for r in self.done],
            "plans": self.plans, "needs_replan": self.needs_replan,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Mission:
        task = data["task"]
        return cls(
            Task(task["name"], tuple(tuple(a) for a in task["goal"]), float(task["frequency"])),
            float(data["start_t"]), int(data["start_version"]),
            [tuple(a) for a in data["plan"]],
            [ActionRecord(tuple(a), float(d)) for a, d in data["done"]],
            int(data["plans"]), bool(data["needs_replan"]),
        )


@dataclass
class Advance:
    """What one call of ``advance`` did: the world after it, the simulated seconds it took and, when the
    mission ended, its outcome."""

    world: World
    seconds: float
    outcome: str | None = None


def advance(mission: Mission, world: World, planner: GoalPlanner, truth: TrueDurations,
            rng: np.random.Generator) -> Advance:
    """Re-plan if needed, then execute the next segment of the mission (or end it)."""
    goal = mission.task.goal
    if mission.needs_replan or vanished(world, mission.plan) or not mission.plan:
        if goal_holds(world, goal):
            return Advance(world, 0.0, "success")
        if mission.plans >= MAX_PLANS:
            return Advance(world, 0.0, "failure")
        plan = planner(world, goal)
        mission.plans += 1
        mission.needs_replan = False
        if plan is None:
            return Advance(world, 0.0, "failure" if mission.done else "aborted")
        mission.plan = list(plan)
        if not plan:
            return Advance(world, 0.0, "success" if goal_holds(world, goal) else "failure")
    segment = mission.plan[:segment_length(mission.plan)]
    try:
        execution = execute(world, segment, truth, rng)
    except ExecutionError as exc:
        execution = exc.execution
        mission.needs_replan = True
    mission.done += [ActionRecord(a, d) for a, d in zip(execution.actions, execution.durations)]
    mission.plan = [] if mission.needs_replan else mission.plan[len(segment):]
    return Advance(execution.world, execution.total_s)


def restore_events(world: World, scene: World) -> list[MoveBox]:
    """Moves that put every box of ``world`` back as in ``scene`` (same boxes): first each misplaced box, top
    down, to the floor at its scene place, then the scene's stacks rebuilt bottom up."""
    events: list[MoveBox] = []

    def move(box: str, at: str | None = None, on: str | None = None) -> None:
        nonlocal world
        event = MoveBox(box, at=at, on=on)
        world = apply_event(world, event)
        events.append(event)

    def correct(box: str) -> bool:
        now, home = world.boxes[box], scene.boxes[box]
        return (now.at, now.on) == (home.at, home.on) and (home.on is None or correct(home.on))

    floored: set[str] = set()
    while True:
        covered = {b.on for b in world.boxes.values() if b.on is not None}
        todo = sorted(b for b in world.boxes if b not in covered and b not in floored and not correct(b))
        if not todo:
            break
        box, home = todo[0], scene.box_place(todo[0])
        if world.boxes[box].at != home:
            move(box, at=home)
        floored.add(box)
    for stack in scene.stacks():
        for below, box in pairwise(stack):
            if world.boxes[box].on != below:
                move(box, on=below)
    return events
