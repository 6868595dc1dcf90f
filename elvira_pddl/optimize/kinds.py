"""The closed sets of the optimizer's settings (a module of its own so that the CLI can name them cheaply)."""

from __future__ import annotations

import enum


class CostKind(enum.StrEnum):
    """What a hierarchy's cost counts: planning + execution time (eq. 11), planning time only, a deterministic
    planning effort + execution time, or that effort alone (see ``optimize.fitness``)."""

    TIME = "time"
    PLANNING = "planning"
    EFFORT = "effort"
    PLANNING_EFFORT = "planning-effort"

    @property
    def measured(self) -> bool:
        """The planning part is a measured CPU time (noisy: the GA measures its head again), not the effort."""
        return self in (CostKind.TIME, CostKind.PLANNING)

    @property
    def with_execution(self) -> bool:
        """The cost adds the estimated execution time to the planning part (eq. 11)."""
        return self in (CostKind.TIME, CostKind.EFFORT)

    @property
    def measured_kind(self) -> CostKind:
        """The kind whose planning part is measured and that counts the same parts: an effort kind stands in
        for it, and it is what a benchmark judges the result by."""
        return {CostKind.EFFORT: CostKind.TIME, CostKind.PLANNING_EFFORT: CostKind.PLANNING}.get(self, self)


class PlanCosts(enum.StrEnum):
    """What the planner minimises: the learned driving time, or the distance."""

    LEARNED = "learned"
    DISTANCE = "distance"
