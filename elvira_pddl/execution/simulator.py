"""Execute a plan of world ids on a world: check each action's preconditions, move boxes and robot, time it.

The world cannot represent a box in the robot's hand, so when execution stops with a box in the hand (a failing
step, or a plan that ends holding a box) an operator puts it down at the robot's place, as in the paper's
experiments where failures were recovered by hand; ``ExecutionError.execution`` is that recovered state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elvira_pddl.atoms import ACTION_SIGNATURES, Action
from elvira_pddl.errors import ElviraError
from elvira_pddl.execution.truth import TrueDurations
from elvira_pddl.world import Box, World


@dataclass
class Execution:
    """What executing (a prefix of) a plan did: the world afterwards and each executed action's duration."""

    world: World
    actions: list[Action]
    durations: list[float]

    @property
    def total_s(self) -> float:
        """The execution time of all executed actions."""
        return sum(self.durations)


class ExecutionError(ElviraError):
    """An action of the plan is not applicable (or the plan ends holding a box).

    ``step`` is the index of the failing action (``len(plan)`` when the plan ends holding a box); ``execution``
    holds the actions executed before it and the world after them.
    """

    def __init__(self, message: str, step: int, execution: Execution) -> None:
        super().__init__(message)
        self.step = step
        self.execution = execution


class _State:
    """The mutable box-world state of one execution."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.robot = world.robot
        self.at = {b.id: b.at for b in world.boxes.values() if b.at is not None}
        self.on = {b.id: b.on for b in world.boxes.values() if b.on is not None}
        self.hand: str | None = None

    def place_of(self, box: str) -> str | None:
        """Where the box's stack stands (None while it is in the hand)."""
        while box in self.on:
            box = self.on[box]
        return self.at.get(box)

    def top_of(self, box: str) -> str | None:
        """The box directly on ``box``, if any."""
        return next((b for b, under in self.on.items() if under == box), None)

    def world_after(self) -> World:
        """The world for this state, a box still in the hand put down at the robot's place."""
        if self.hand is not None:
            self.at[self.hand] = self.robot
            self.hand = None
        boxes = {
            b.id: Box(b.id, b.colour, at=self.at.get(b.id), on=self.on.get(b.id)) for b in self.world.boxes.values()
        }
        return self.world.with_changes(boxes=boxes, robot=self.robot)


def execute(
    world: World, plan: list[Action], truth: TrueDurations, rng: np.random.Generator | None = None
) -> Execution:
    """Apply ``plan`` to ``world`` and measure each action with ``truth`` (noise only when ``rng`` is given).

    Raises ``ExecutionError`` with a one-line reason on the first inapplicable action. An empty plan returns the
    world unchanged; otherwise the returned world has its version bumped once.
    """
    if not plan:
        return Execution(world, [], [])
    state = _State(world)
    done: list[Action] = []
    durations: list[float] = []
    for index, action in enumerate(plan):
        try:
            mean_s = _apply(state, tuple(action), truth)
        except _NotApplicable as exc:
            text = "(" + " ".join(str(x) for x in action) + ")"
            raise ExecutionError(f"step {index + 1} {text}: {exc}", index, _stop(state, done, durations)) from None
        done.append(tuple(action))
        durations.append(truth.sample(mean_s, rng))
    if state.hand is not None:
        box = state.hand
        raise ExecutionError(
            f"the plan ends holding box {box!r} (a world cannot hold a box in the hand)",
            len(plan),
            _stop(state, done, durations),
        )
    return Execution(state.world_after(), done, durations)


def _stop(state: _State, done: list[Action], durations: list[float]) -> Execution:
    world = state.world_after() if done else state.world
    return Execution(world, done, durations)


class _NotApplicable(Exception):
    """Internal: why an action cannot be applied."""


def _apply(state: _State, action: Action, truth: TrueDurations) -> float:
    """Apply one action to ``state``; return its true mean duration. Raises ``_NotApplicable``."""
    if not action or action[0] not in ACTION_SIGNATURES:
        raise _NotApplicable(f"unknown action (known: {', '.join(ACTION_SIGNATURES)})")
    name, args = action[0], action[1:]
    kinds = ACTION_SIGNATURES[name]
    if len(args) != len(kinds):
        raise _NotApplicable(f"{name} takes {len(kinds)} arguments ({' '.join(kinds)}), got {len(args)}")
    for arg, kind in zip(args, kinds):
        known = state.world.boxes if kind == "box" else state.world.places
        if arg not in known:
            raise _NotApplicable(f"unknown {'box' if kind == 'box' else 'place'} {arg!r}")
    if name == "move":
        a, b = args
        _need(state.robot == a, f"the robot is at {state.robot!r}, not {a!r}")
        graph = state.world.graph()
        _need(graph.has_edge(a, b), f"no connection between {a!r} and {b!r}")
        state.robot = b
        return truth.move_seconds(a, b, float(graph.edges[a, b]["length"]))
    box, place = args[0], args[-1]
    _need(state.robot == place, f"the robot is at {state.robot!r}, not {place!r}")
    if name == "pick-up":
        _need(state.hand is None, f"the hand holds {state.hand!r}")
        _need(state.at.get(box) == place, f"box {box!r} is not on the floor at {place!r}")
        _clear(state, box)
        del state.at[box]
        state.hand = box
    elif name == "put-down":
        _need(state.hand == box, f"the robot does not hold {box!r}")
        state.at[box] = place
        state.hand = None
    elif name == "stack":
        under = args[1]
        _need(state.hand == box, f"the robot does not hold {box!r}")
        _need(under != box, f"box {box!r} cannot go on itself")
        _need(state.place_of(under) == place, f"box {under!r} is not at {place!r}")
        _clear(state, under)
        state.on[box] = under
        state.hand = None
    else:  # unstack
        under = args[1]
        _need(state.hand is None, f"the hand holds {state.hand!r}")
        _need(state.on.get(box) == under, f"box {box!r} is not on {under!r}")
        _need(state.place_of(box) == place, f"box {box!r} is not at {place!r}")
        _clear(state, box)
        del state.on[box]
        state.hand = box
    return truth.manipulation_s[name]


def _need(condition: bool, reason: str) -> None:
    if not condition:
        raise _NotApplicable(reason)


def _clear(state: _State, box: str) -> None:
    top = state.top_of(box)
    _need(top is None, f"box {box!r} is under {top!r}")
