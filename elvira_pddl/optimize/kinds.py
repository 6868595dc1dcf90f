"""The closed sets of the optimizer's settings (a module of its own so that the CLI can name them cheaply)."""

from __future__ import annotations

import enum


class CostKind(enum.StrEnum):
    """What a hierarchy's cost counts: planning + execution time (eq. 11), planning time only, or a
    deterministic planning effort + execution time (see ``optimize.fitness``)."""

    TIME = "time"
    PLANNING = "planning"
    EFFORT = "effort"


class PlanCosts(enum.StrEnum):
    """What the planner minimises: the learned driving time, or the distance."""

    LEARNED = "learned"
    DISTANCE = "distance"
