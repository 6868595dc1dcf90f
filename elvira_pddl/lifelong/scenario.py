"""Scenarios: the building, its exploration schedule, the task schedule and the hidden truth, from a config.

``elvira`` follows the paper's 8-hour experiment: a 53-room office building of 384 places and 40 boxes (the
generator's settings of ``problems/elvira-end.json``; seed 0 is that very building), of which the robot knows
20 rooms and 5 boxes at the start; the other rooms are revealed over 5 hours, boxes with their rooms or later.
Three tasks are set from the start (two manipulation tasks and a navigation task, the paper's Task 3), three
manipulation tasks after 40 minutes. ``dynamics`` adds, during the exploration, a box moved by someone, a
closed door, a removed place and a box that disappears (never things a task needs). ``small`` is a 10-room
version for tests and demos. Everything is a deterministic function of the config (seed included).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, cast

import numpy as np

from elvira_pddl.errors import UsageError
from elvira_pddl.execution.truth import TrueDurations
from elvira_pddl.generator import generate_world
from elvira_pddl.graphs import Graph, is_connected
from elvira_pddl.lifelong.events import Event, MoveBox, RemoveBox, RemoveConnection, RemovePlace
from elvira_pddl.lifelong.exploration import Batch, plan_exploration, scene_at
from elvira_pddl.lifelong.paper_tasks import paper_tasks
from elvira_pddl.optimize.kinds import CostKind
from elvira_pddl.tasks import Task
from elvira_pddl.world import World

#: The seed of the shipped example worlds (``problems/generate.py``): scenario seed S builds building 2026 + S.
BUILDING_SEED = 2026


@dataclass(frozen=True)
class ScenarioConfig:
    """Everything that defines a run (times in seconds); ``hours`` may be raised when resuming."""

    name: str = "elvira"
    rooms: int = 53
    places: int = 384
    boxes: int = 40
    initial_rooms: int = 20
    initial_boxes: int = 5
    reveal_s: float = 5 * 3600.0
    reveal_power: float = 1.5
    late_boxes: float = 0.3
    start_manipulation: int = 2
    later_tasks_s: float = 2400.0
    later_manipulation: int = 3
    dynamics: bool = True
    hours: float = 8.0
    anchoring_period_s: float = 10.0
    optimizer_period_s: float = 60.0
    tasks_period_s: float = 300.0
    cost: str = "time"
    population: int = 15
    frequency_prior: float = 1.0
    seed: int = 0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ScenarioConfig:
        """The config ``to_dict`` wrote; ``ValueError`` naming the field whose value is not of its type (a number
        finite and >= 0): a checkpoint edited by hand fails here, not deep in a run."""
        values: dict[str, Any] = {}
        for f in fields(cls):
            if f.name not in data:
                continue
            value: Any = data[f.name]
            kind: type = type(f.default)
            if kind is float and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            if type(value) is not kind or (kind in (int, float) and not 0 <= cast(float, value) < math.inf):
                raise ValueError(f"config field {f.name!r} must be {_KINDS[kind]}, got {value!r}"[:200])
            if f.name == "cost" and value not in COST_KINDS:
                raise ValueError(f"config field 'cost' must be one of {', '.join(COST_KINDS)}, got {value!r}"[:200])
            values[f.name] = value
        return cls(**values)


COST_KINDS = tuple(kind.value for kind in CostKind)
_KINDS = {int: "an integer >= 0", float: "a finite number >= 0", bool: "true or false", str: "a string"}


SCENARIOS: dict[str, ScenarioConfig] = {
    "elvira": ScenarioConfig(),
    "small": ScenarioConfig(
        name="small", rooms=10, places=60, boxes=16, initial_rooms=5, initial_boxes=4, reveal_s=1800.0,
        later_tasks_s=600.0, later_manipulation=1, hours=0.5,
    ),
}


def scenario_config(name: str, **overrides: Any) -> ScenarioConfig:
    """A preset with some fields replaced (None values are ignored)."""
    if name not in SCENARIOS:
        raise UsageError(f"unknown scenario {name!r} (scenarios: {', '.join(SCENARIOS)})")
    return replace(SCENARIOS[name], **{k: v for k, v in overrides.items() if v is not None})


@dataclass(frozen=True)
class TaskRelease:
    """Tasks added to the robot's task set at simulated time ``t``."""

    t: float
    tasks: tuple[Task, ...]


@dataclass(frozen=True)
class Scenario:
    """A built scenario: the full building, what the robot knows at the start, and the schedules."""

    config: ScenarioConfig
    building: World
    initial: World
    dock: str
    batches: tuple[Batch, ...]
    releases: tuple[TaskRelease, ...]
    truth: TrueDurations


def build_scenario(config: ScenarioConfig) -> Scenario:
    """Generate the building and every schedule of ``config``."""
    def rng(stream: int) -> np.random.Generator:
        return np.random.default_rng([config.seed, stream])

    building = generate_world(config.rooms, BUILDING_SEED + config.seed, config.places, config.boxes,
                              name=f"{config.name}-building-s{config.seed}")
    dock = building.robot
    plan = plan_exploration(building, config.initial_rooms, config.initial_boxes, config.reveal_s,
                            config.reveal_power, config.late_boxes, rng(1))
    task_rng = rng(2)
    start = paper_tasks(plan.initial, dock, config.start_manipulation, True, 1, task_rng, set())
    scene = scene_at(plan.initial, plan.batches, config.later_tasks_s)
    new_boxes = set(scene.boxes) - set(plan.initial.boxes)
    later = paper_tasks(scene, dock, config.later_manipulation, False, len(start) + 1, task_rng,
                        {t.key for t in start}, new_boxes)
    releases = (TaskRelease(0.0, tuple(start)), TaskRelease(config.later_tasks_s, tuple(later)))
    batches = list(plan.batches)
    if config.dynamics:
        batches += _dynamics(building, plan.initial, batches, [*start, *later], dock, config, rng(3))
        batches.sort(key=lambda b: b.t)
    truth = TrueDurations.random(building, rng(4))
    return Scenario(config, building, plan.initial, dock, tuple(batches), releases, truth)


def _dynamics(building: World, initial: World, batches: list[Batch], tasks: list[Task], dock: str,
              config: ScenarioConfig, rng: np.random.Generator) -> list[Batch]:
    """A box moved, a door closed, a place removed and a box gone, spread over the rest of the exploration."""
    task_objects = {x for t in tasks for atom in t.goal for x in atom[1:]}
    protected_boxes = {b for s in building.stacks() if task_objects & set(s) for b in s}
    protected_places = {dock} | task_objects | {b.at for b in building.boxes.values() if b.at is not None}
    final = building.graph().copy()
    span = config.reveal_s - config.later_tasks_s
    out: list[Batch] = []
    for fraction, kind in ((0.25, "move"), (0.45, "door"), (0.65, "place"), (0.85, "vanish")):
        t = config.later_tasks_s + fraction * span
        scene = scene_at(initial, [*batches, *out], t)
        event = _dynamic_event(kind, scene, final, protected_boxes, protected_places, rng)
        if event is None:
            continue
        if isinstance(event, RemoveConnection):
            final.remove_edge(event.a, event.b)
        elif isinstance(event, RemovePlace):
            final.remove_node(event.id)
        out.append(Batch(t, f"dynamics {kind}", (event,)))
    return out


def _shuffled(items: list[str], rng: np.random.Generator) -> list[str]:
    return [items[int(i)] for i in rng.permutation(len(items))]


def _dynamic_event(kind: str, scene: World, final: Graph, protected_boxes: set[str],
                   protected_places: set[str], rng: np.random.Generator) -> Event | None:
    """One event of ``kind`` that keeps the known and the final place graphs connected, or None."""
    graph = scene.graph()
    free_tops = [s[-1] for s in scene.stacks() if not protected_boxes & set(s)]
    if kind == "move":
        for box in _shuffled(free_tops, rng):
            here = scene.places[scene.box_place(box)].room
            spots = [p.id for p in scene.places.values() if p.kind != "door" and p.room != here]
            if spots:
                return MoveBox(box, at=_shuffled(sorted(spots), rng)[0])
        return None
    if kind == "vanish":
        return RemoveBox(_shuffled(free_tops, rng)[0]) if free_tops else None
    if kind == "door":
        doors = sorted((a, b) if a < b else (b, a) for a, b in graph.edges
                       if scene.places[a].room != scene.places[b].room)
        for a, b in (doors[int(i)] for i in rng.permutation(len(doors))):
            if _connected_without(graph, edge=(a, b)) and _connected_without(final, edge=(a, b)):
                return RemoveConnection(a, b)
        return None
    occupied = {b.at for b in scene.boxes.values() if b.at is not None}
    spots = sorted(p.id for p in scene.places.values()
                   if p.kind == "place" and p.id not in protected_places and p.id not in occupied)
    for place in _shuffled(spots, rng):
        if _connected_without(graph, node=place) and _connected_without(final, node=place):
            return RemovePlace(place)
    return None


def _connected_without(graph: Graph, edge: tuple[str, str] | None = None, node: str | None = None) -> bool:
    trial = graph.copy()
    if edge is not None:
        trial.remove_edge(*edge)
    if node is not None:
        trial.remove_node(node)
    return trial.number_of_nodes() > 0 and is_connected(trial)
