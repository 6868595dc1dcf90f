"""The optimizers of one life-long run: the repaired GA (ELVIRA), the GA restarted at every world change, and
the fixed rooms hierarchy, all scored on the same fitness context.

**Repair across a ground change** (``carry_over``): an individual is turned into its anchor form on the old
ground graph (every seed named by the ground place that anchors the node it denotes, ``references.py``) and
rebuilt from those anchors on the new one. A seed whose place vanished is dropped with everything that referred
to it (Fig. 8's delete); every other reference keeps pointing at the same cluster even though the positional
numbering of the levels moved. New places join the clustering as Fig. 4 does: the seed clusters grow into them
by BFS, and only those no seed reaches become unitary clusters.

**Invalidation**: when the ground graph changes, every cached fitness is dropped (all clusterings may change).
When only boxes, the task set, the task frequencies or the cost model change, the population is kept as it is but
every cached fitness is dropped too: eq. 11 is a weighted sum over all tasks, so no individual's cost survives
such a change. Re-scoring is cheap anyway: the subproblems of known hierarchies are in the evaluator's
subproblem cache (kept across world versions).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from elvira_pddl.hierarchy.ga.clustering import IndexedGraph
from elvira_pddl.hierarchy.ga.decode import decode_hierarchy
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.loop import GAConfig, GeneticOptimizer
from elvira_pddl.hierarchy.ga.records import Evaluation, GenerationRecord
from elvira_pddl.hierarchy.ga.references import from_anchor_form, to_anchor_form
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.evaluator import Evaluator
from elvira_pddl.optimize.jobs import Baseline


def carry_over(individual: Individual, old: IndexedGraph, new: IndexedGraph) -> Individual:
    """``individual`` (valid on ``old``) rebuilt on ``new`` through its anchors (see the module docstring)."""
    return from_anchor_form(to_anchor_form(decode_hierarchy(individual, old)), new)


def adopt_ground(optimizer: GeneticOptimizer, ground: IndexedGraph) -> None:
    """Carry the population over to a changed ground graph and drop every cached fitness."""
    old = optimizer.ground
    population = [carry_over(ind, old, ground) for ind in optimizer.population]
    optimizer.set_ground(ground)
    optimizer.population = population


@dataclass
class StepResult:
    """One optimizer step of both GA variants and the rooms hierarchy's cost in the same context."""

    repaired: GenerationRecord
    restart: GenerationRecord
    rooms: Evaluation
    restarted: bool


class LifelongOptimizers:
    """The repaired and the restarted GA over the evaluator's current context, plus the rooms baseline.

    Both GAs start from the same random population (seed ``[seed, 0]``), so they differ only in what they do
    at world changes; restart k draws its fresh population from seed ``[seed, k]``.
    """

    def __init__(self, evaluator: Evaluator, config: GAConfig, seed: int) -> None:
        self.evaluator = evaluator
        self.config = config
        self.seed = seed
        self.repaired: GeneticOptimizer | None = None
        self.restart: GeneticOptimizer | None = None
        self.restarts = 0
        self.rooms: Evaluation | None = None
        self.context_key: str | None = None
        self.ground_key: str | None = None

    def _fresh(self, ground: IndexedGraph, stream: int) -> GeneticOptimizer:
        return GeneticOptimizer(ground, self.evaluator.evaluate, np.random.default_rng([self.seed, stream]),
                                self.config)

    def step(self, context: FitnessContext, world_changed: bool) -> StepResult:
        """Adopt ``context`` (repair, restart, invalidate as needed), then one generation of each GA."""
        self.evaluator.set_context(context)
        restarted = False
        if self.repaired is None or self.restart is None:
            self.repaired, self.restart = self._fresh(context.ground, 0), self._fresh(context.ground, 0)
        else:
            if context.ground_key != self.ground_key:
                adopt_ground(self.repaired, context.ground)
            elif context.key != self.context_key:
                self.repaired.invalidate()
            if world_changed or context.ground_key != self.ground_key:
                self.restarts += 1
                self.restart = self._fresh(context.ground, self.restarts)
                restarted = True
            elif context.key != self.context_key:
                self.restart.invalidate()
        if context.key != self.context_key or self.rooms is None:
            self.rooms = self.evaluator.evaluate([Baseline("rooms")])[0]
        self.context_key, self.ground_key = context.key, context.ground_key
        with ThreadPoolExecutor(2) as threads:  # both generations' jobs share the evaluator
            repaired, restart = threads.map(GeneticOptimizer.step, (self.repaired, self.restart))
        for optimizer in (self.repaired, self.restart):
            del optimizer.history[:-1]
        return StepResult(repaired, restart, self.rooms, restarted)

    def best_individual(self) -> Individual | None:
        """The repaired GA's best individual of its last generation (what the robot plans with)."""
        if self.repaired is None or not self.repaired.history:
            return None
        return self.repaired.history[-1].best_individual

    # ----------------------------------------------------------------- checkpoints
    def to_state(self) -> dict[str, Any]:
        """JSON-ready state of both GAs, the restart count, the rooms cost and the context keys."""
        return {
            "repaired": None if self.repaired is None else self.repaired.to_state(),
            "restart": None if self.restart is None else self.restart.to_state(),
            "restarts": self.restarts,
            "rooms": None if self.rooms is None else self.rooms.to_obj(),
            "context_key": self.context_key,
            "ground_key": self.ground_key,
        }

    def load_state(self, state: dict[str, Any], ground: IndexedGraph) -> None:
        """Restore ``to_state`` output; ``ground`` is the place graph of the checkpointed context."""
        evaluate = self.evaluator.evaluate
        if state["repaired"] is not None:
            self.repaired = GeneticOptimizer.from_state(state["repaired"], ground, evaluate)
        if state["restart"] is not None:
            self.restart = GeneticOptimizer.from_state(state["restart"], ground, evaluate)
        self.restarts = int(state["restarts"])
        self.rooms = None if state["rooms"] is None else Evaluation.from_obj(state["rooms"])
        self.context_key, self.ground_key = state["context_key"], state["ground_key"]
