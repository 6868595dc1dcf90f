"""The life-long run: the three ELVIRA loops on one discrete-event scheduler, with checkpoints.

* **anchoring** (every ``anchoring_period_s``): the exploration batches that are due are applied to the world
  and to the *scene* (the world as the optimizer scores it: the robot at its dock, boxes where the operator
  keeps them) and logged; a batch that does not apply yet (the robot stands on a place being removed, or left a
  box there) waits for the next tick. A mission whose remaining plan lost a place, box or connection is marked
  for re-planning.
* **tasks** (every ``tasks_period_s``): due task releases join the task set; if the robot is idle it is
  commanded a task drawn with the tasks' true frequencies, planned with HPWA over the current best hierarchy
  (the rooms hierarchy before the first optimizer step) and executed in segments (``robot.py``) on the true
  durations; each finished task is appended to the history and the operator restores the boxes.
* **optimizer** (every ``optimizer_period_s``): the fitness context is rebuilt (scene, tasks weighted by
  ``(requests + frequency_prior)``, cost model learned from the history), one generation of each GA variant is
  run, a CSV row is written and the whole state is checkpointed (atomically).

At equal times the loops run in that order (anchoring, tasks, optimizer, robot). With an effort cost
(``effort``, ``planning-effort``) a run is deterministic for its seed, and a run resumed from a checkpoint writes the same rows as an uninterrupted one;
with ``time`` (the default) the measured planning times differ from run to run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from elvira_pddl.atoms import Action, Atom
from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import make_folder, read_json, structure_of, write_json_atomic
from elvira_pddl.hierarchy.ahgraph import Hierarchy, build_hierarchy
from elvira_pddl.hierarchy.builders import rooms_hierarchy
from elvira_pddl.hierarchy.ga.clustering import as_indexed
from elvira_pddl.hierarchy.ga.decode import decode_hierarchy, decode_world
from elvira_pddl.hierarchy.ga.loop import GAConfig
from elvira_pddl.hierarchy.ga.records import rng_from_json, rng_state_to_json
from elvira_pddl.history import HistoryRecord, append_record, read_history, write_history
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.lifelong.events import (
    EventError,
    LoggedEvent,
    append_logged,
    apply_event,
    truncate_event_log,
)
from elvira_pddl.lifelong.optimizers import LifelongOptimizers, carry_over
from elvira_pddl.lifelong.plots import plot_cost, plot_cost_per_place
from elvira_pddl.lifelong.report import result_line, step_row, summarize, write_csv
from elvira_pddl.lifelong.robot import Mission, advance, restore_events, vanished
from elvira_pddl.lifelong.scenario import Scenario, ScenarioConfig
from elvira_pddl.lifelong.scheduler import RealTimeClock, Scheduler, SimulatedClock
from elvira_pddl.methods import plan_task
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.evaluator import open_evaluator
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.kinds import CostKind, PlanCosts
from elvira_pddl.plans.records import PlanMethod, Refinement
from elvira_pddl.searches import make_engine
from elvira_pddl.tasks import Task
from elvira_pddl.world import World, save_world

CHECKPOINT_FORMAT = "elvira-lifelong-checkpoint"
FILES = {"checkpoint": "checkpoint.json", "csv": "steps.csv", "history": "history.jsonl", "events": "events.jsonl",
         "fig10": "fig10-cost.png", "fig11": "fig11-cost-per-place.png", "summary": "summary.json",
         "hierarchy": "hierarchy.json", "world": "world.json"}
PRIORITY = {"anchoring": 0, "tasks": 1, "optimizer": 2, "robot": 3}
PLAN_TIMEOUT_S = 60.0


@dataclass
class RunOptions:
    """How to run (not what): evaluation processes (or a Dask cluster's address), real-time speed-up, progress
    callback, early stop, and the format of the figures (``.png``, ``.svg`` or ``.pdf``)."""

    workers: int = 2
    cluster: str | None = None
    speedup: float | None = None
    progress: Callable[[dict[str, Any]], None] | None = None
    stop_after_steps: int | None = None
    figure_suffix: str = ".png"


def _round_trip(record: HistoryRecord) -> HistoryRecord:
    """The record as it reads back from the history file (durations rounded), so resumes see the same data."""
    return HistoryRecord.from_dict(record.to_dict())


def _task_dict(task: Task) -> dict[str, Any]:
    return {"name": task.name, "goal": [list(a) for a in task.goal], "frequency": task.frequency}


def _task_from(data: dict[str, Any]) -> Task:
    return Task(data["name"], tuple(tuple(a) for a in data["goal"]), float(data["frequency"]))


class Simulation:
    """One scenario run writing its outputs into ``out``; make it with ``fresh`` or ``resumed``."""

    def __init__(self, scenario: Scenario, out: Path, options: RunOptions) -> None:
        self.scenario, self.out, self.options = scenario, make_folder(out), options
        cfg = scenario.config
        self.world = World.from_dict(scenario.initial.to_dict(), "initial world")
        self.scene = self.world
        self.next_batch = self.released = self.events_logged = 0
        self.tasks: list[Task] = []
        self.requests: dict[str, int] = {}
        self.first_command: dict[str, float] = {}
        self.history: list[HistoryRecord] = []
        self.mission: Mission | None = None
        self.rows: list[dict[str, Any]] = []
        self.world_changed = False
        self.replanned = 0
        self.task_rng = np.random.default_rng([cfg.seed, 10])
        self.noise_rng = np.random.default_rng([cfg.seed, 11])
        self.wall_s = 0.0
        clock = RealTimeClock(options.speedup) if options.speedup else SimulatedClock()
        self.scheduler = Scheduler(clock)
        for name, period in (("anchoring", cfg.anchoring_period_s), ("tasks", cfg.tasks_period_s),
                             ("optimizer", cfg.optimizer_period_s)):
            self.scheduler.every(name, period, priority=PRIORITY[name])
        self.fitness = FitnessConfig(cost=CostKind(cfg.cost))
        self.evaluator = open_evaluator(self.fitness, options.workers, options.cluster)
        self.optimizers = LifelongOptimizers(self.evaluator, GAConfig(population_size=cfg.population), cfg.seed)
        self.engine = make_engine(self.fitness.engine, self.fitness.search)
        self.plan_cache = SubproblemCache(keep_across_versions=True)

    @classmethod
    def fresh(cls, scenario: Scenario, out: Path, options: RunOptions) -> Simulation:
        """A new run (history and event log left by an earlier run in ``out`` are emptied)."""
        simulation = cls(scenario, out, options)
        for key in ("history", "events"):
            simulation.path(key).write_text("", encoding="utf-8")
        return simulation

    @classmethod
    def resumed(cls, scenario: Scenario, out: Path, options: RunOptions, data: dict[str, Any]) -> Simulation:
        """The run of checkpoint ``data`` (see ``load``)."""
        simulation = cls(scenario, out, options)
        simulation.load(data)
        return simulation

    @classmethod
    def open(cls, scenario: Scenario, out: Path, options: RunOptions, data: dict[str, Any] | None) -> Simulation:
        """The run of checkpoint ``data``, or a new one when there is none (``read_checkpoint(out)``)."""
        return cls.fresh(scenario, out, options) if data is None else cls.resumed(scenario, out, options, data)

    def path(self, key: str) -> Path:
        return self.out / FILES[key]

    # ----------------------------------------------------------------- the loops
    def _anchoring(self, now: float) -> None:
        logged: list[LoggedEvent] = []
        batches = self.scenario.batches
        while self.next_batch < len(batches) and batches[self.next_batch].t <= now:
            world, scene = self.world, self.scene
            entries = []
            try:
                for event in batches[self.next_batch].events:
                    world = apply_event(world, event)
                    scene = apply_event(scene, event)
                    entries.append(LoggedEvent(now, world.version, "anchoring", event))
            except EventError:
                break
            self.world, self.scene = world, scene
            self.next_batch += 1
            self.world_changed = True
            logged += entries
        if logged and self.mission is not None and vanished(self.world, self.mission.plan):
            self.mission.needs_replan = True
        self._log(logged)

    def _log(self, entries: list[LoggedEvent]) -> None:
        append_logged(self.path("events"), entries)
        self.events_logged += len(entries)

    def _tasks(self, now: float) -> None:
        releases = self.scenario.releases
        while self.released < len(releases) and releases[self.released].t <= now:
            self.tasks += releases[self.released].tasks
            self.released += 1
        if self.mission is not None or not self.tasks:
            return
        weights = np.array([t.frequency for t in self.tasks])
        task = self.tasks[int(self.task_rng.choice(len(self.tasks), p=weights / weights.sum()))]
        self.requests[task.name] = self.requests.get(task.name, 0) + 1
        self.first_command.setdefault(task.name, now)
        self.mission = Mission(task, now, self.world.version)
        self.scheduler.at(now, "robot", PRIORITY["robot"])

    def _robot_hierarchy(self, world: World) -> Hierarchy:
        best = self.optimizers.best_individual()
        if best is None or self.optimizers.repaired is None:
            return rooms_hierarchy(world)
        ground = as_indexed(world.graph())
        individual = carry_over(best, self.optimizers.repaired.ground, ground)
        return build_hierarchy(world, decode_world(individual, ground), name="robot")

    def _plan(self, world: World, goal: tuple[Atom, ...]) -> list[Action] | None:
        """HPWA as the optimizer scores it: on the learned driving times unless ``plan_costs`` is distance."""
        if self.fitness.plan_costs is PlanCosts.LEARNED:
            world = ExecutionCostModel.learn(self.history, world).learned_world()
        result = plan_task(world, goal, self.engine, self._robot_hierarchy(world), PlanMethod.HPWA,
                           timeout=PLAN_TIMEOUT_S, validate=False, refinement=Refinement.WHOLE, cache=self.plan_cache)
        return result.plan if result.solved else None

    def _robot(self, now: float) -> None:
        mission = self.mission
        assert mission is not None
        step = advance(mission, self.world, self._plan, self.scenario.truth, self.noise_rng)
        self.world = step.world
        if step.outcome is None:
            self.scheduler.at(now + step.seconds, "robot", PRIORITY["robot"])
            return
        record = _round_trip(mission.record(step.outcome))
        self.replanned += int(mission.plans > 1)
        self.history.append(record)
        append_record(self.path("history"), record)
        entries = []
        for event in restore_events(self.world, self.scene):
            self.world = apply_event(self.world, event)
            entries.append(LoggedEvent(now, self.world.version, "operator", event))
        self._log(entries)
        self.mission = None

    def weighted_tasks(self) -> tuple[Task, ...]:
        """The task set with frequencies estimated as (requests + prior), normalised; zero weights left out."""
        prior = self.scenario.config.frequency_prior
        weights = {t.name: self.requests.get(t.name, 0) + prior for t in self.tasks}
        total = sum(weights.values())
        return tuple(Task(t.name, t.goal, weights[t.name] / total) for t in self.tasks if weights[t.name] > 0)

    def _optimizer(self, now: float) -> None:
        tasks = self.weighted_tasks()
        if not tasks:
            return
        model = ExecutionCostModel.learn(self.history, self.scene)
        context = FitnessContext.make(self.scene, tasks, model, self.fitness.plan_costs)
        result = self.optimizers.step(context, self.world_changed)
        levels = decode_hierarchy(result.repaired.best_individual, context.ground).sizes()
        row = step_row(len(self.rows), now, self.scene, self.world.version, len(tasks), self.world_changed,
                       result.restarted, result.repaired, result.restart, result.rooms, levels)
        self.rows.append(row)
        self.world_changed = False
        write_csv(self.rows, self.path("csv"))
        self._checkpoint(finished=False)
        if self.options.progress is not None:
            self.options.progress({**row, "wall_s": self._wall(), "end_s": self.scenario.config.hours * 3600.0})

    # ----------------------------------------------------------------- running
    def run(self) -> dict[str, Any] | None:
        """Run to the end of the scenario; the summary (None when stopped early by ``stop_after_steps``)."""
        self._session = time.perf_counter()
        end = self.scenario.config.hours * 3600.0
        handlers = {"anchoring": self._anchoring, "tasks": self._tasks, "optimizer": self._optimizer,
                    "robot": self._robot}
        steps = 0
        finished = False
        try:
            while (t := self.scheduler.peek_time()) is not None and t < end:
                entry = self.scheduler.pop()
                handlers[entry.name](entry.t)
                if entry.name == "optimizer":
                    steps += 1
                    if self.options.stop_after_steps is not None and steps >= self.options.stop_after_steps:
                        finished = True
                        return None
            summary = self._finish()
            finished = True
            return summary
        finally:
            self.evaluator.close(abandon=not finished)

    def _wall(self) -> float:
        return self.wall_s + time.perf_counter() - self._session

    def _finish(self) -> dict[str, Any]:
        if not self.rows:
            raise BadInput("the run ended before the first optimizer step: nothing to report")
        plot_cost(self.rows, self.first_command, self.path("fig10").with_suffix(self.options.figure_suffix))
        plot_cost_per_place(self.rows, self.path("fig11").with_suffix(self.options.figure_suffix))
        save_world(self.scene, self.path("world"))
        if self.optimizers.best_individual() is not None:
            write_json_atomic(self.path("hierarchy"), self._robot_hierarchy(self.scene).to_dict())
        summary = summarize(self.rows, self._wall())
        summary["result"] = result_line(summary)
        summary["first_command_s"] = self.first_command
        summary["missions"], summary["replanned_missions"] = len(self.history), self.replanned
        summary["tasks"] = [_task_dict(t) for t in self.tasks]
        write_json_atomic(self.path("summary"), summary)
        self._checkpoint(finished=True)
        return summary

    # ----------------------------------------------------------------- checkpoints
    def _checkpoint(self, finished: bool) -> None:
        data = {
            "format": CHECKPOINT_FORMAT, "version": 1, "finished": finished,
            "config": self.scenario.config.to_dict(), "scheduler": self.scheduler.to_state(),
            "world": self.world.to_dict(), "scene": self.scene.to_dict(),
            "next_batch": self.next_batch, "released": self.released, "events_logged": self.events_logged,
            "tasks": [_task_dict(t) for t in self.tasks], "requests": self.requests,
            "first_command": self.first_command, "history_count": len(self.history),
            "mission": None if self.mission is None else self.mission.to_dict(),
            "rngs": {"task": rng_state_to_json(self.task_rng), "noise": rng_state_to_json(self.noise_rng)},
            "optimizers": self.optimizers.to_state(), "rows": self.rows, "world_changed": self.world_changed,
            "replanned": self.replanned, "wall_s": self._wall(),
        }
        write_json_atomic(self.path("checkpoint"), data, indent=None)

    def load(self, data: dict[str, Any]) -> None:
        """Continue from checkpoint ``data``: state restored, history and event log cut back to it."""
        with structure_of(str(self.path("checkpoint")), "life-long checkpoint"):
            self._load(data)

    def _load(self, data: dict[str, Any]) -> None:
        self.world = World.from_dict(data["world"], "checkpoint world")
        self.scene = World.from_dict(data["scene"], "checkpoint scene")
        self.scheduler.load_state(data["scheduler"])
        self.next_batch, self.released = int(data["next_batch"]), int(data["released"])
        self.tasks = [_task_from(t) for t in data["tasks"]]
        self.requests = {k: int(v) for k, v in data["requests"].items()}
        self.first_command = {k: float(v) for k, v in data["first_command"].items()}
        history_count, self.events_logged = _count(data["history_count"]), _count(data["events_logged"])
        self.mission = None if data["mission"] is None else Mission.from_dict(data["mission"])
        self.task_rng, self.noise_rng = rng_from_json(data["rngs"]["task"]), rng_from_json(data["rngs"]["noise"])
        self.optimizers.load_state(data["optimizers"], as_indexed(self.scene.graph()))
        self.rows = list(data["rows"])
        if not all(isinstance(row, dict) for row in self.rows):
            raise ValueError("'rows' must be a list of objects")
        self.world_changed = bool(data["world_changed"])
        self.replanned = int(data["replanned"])
        self.wall_s = float(data["wall_s"])
        # the files are cut back to the checkpoint last, once all of it has been read: a checkpoint that is
        # not usable leaves the history and the event log as they were
        history = read_history(self.path("history")).records if self.path("history").exists() else []
        self.history = history[:history_count]
        write_history(self.path("history"), self.history)
        truncate_event_log(self.path("events"), self.events_logged)


def _count(value: Any) -> int:
    """A count of a checkpoint: an integer >= 0 (``ValueError`` otherwise)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"expected a count (an integer >= 0), got {value!r}"[:120])
    return value


def read_checkpoint(out: Path) -> dict[str, Any] | None:
    """The checkpoint in ``out`` (None when there is none); ``BadInput`` when it is unreadable."""
    path = out / FILES["checkpoint"]
    if not path.exists():
        return None
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise BadInput(f"{path}: not a life-long checkpoint")
    return data


def checkpoint_config(data: dict[str, Any], out: Path) -> ScenarioConfig:
    """The scenario config the checkpoint in ``out`` was made with; ``BadInput`` naming it when unusable."""
    with structure_of(str(out / FILES["checkpoint"]), "life-long checkpoint"):
        return ScenarioConfig.from_dict(data["config"])


def checkpoint_clock(data: dict[str, Any], out: Path) -> float:
    """The simulated time (seconds) the checkpoint in ``out`` was made at; ``BadInput`` naming it when unusable."""
    path = out / FILES["checkpoint"]
    with structure_of(str(path), "life-long checkpoint"):
        now = float(data["scheduler"]["now"])
    if not 0 <= now < math.inf:
        raise BadInput(f"{path}: not a usable life-long checkpoint (its clock is {now!r})")
    return now
