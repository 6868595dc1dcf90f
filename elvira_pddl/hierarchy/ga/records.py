"""Data records of the optimizer: an individual's evaluation and a generation's summary, JSON-ready.

Non-finite floats are written as the strings ``"inf"``, ``"-inf"`` and ``"nan"`` so the JSON stays strict.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from elvira_pddl.hierarchy.ga.encoding import Individual


def float_to_json(x: float) -> float | str:
    """A float, or its name when it is not finite."""
    return float(x) if math.isfinite(x) else str(float(x))


def float_from_json(x: float | str) -> float:
    """Inverse of ``float_to_json``."""
    return float(x)


@dataclass
class Evaluation:
    """Cost of one individual (the denominator of eq. 11: sum over tasks of freq * (planning + execution)),
    with its planning and execution parts and anything else the evaluator wants to keep (JSON-ready)."""

    cost: float
    planning_s: float = 0.0
    execution_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def rank_cost(self) -> float:
        """The cost used for ranking and selection (NaN counts as inf)."""
        return math.inf if math.isnan(self.cost) else self.cost

    def to_obj(self) -> dict[str, Any]:
        return {
            "cost": float_to_json(self.cost),
            "planning_s": float_to_json(self.planning_s),
            "execution_s": float_to_json(self.execution_s),
            "extra": self.extra,
        }

    @classmethod
    def from_obj(cls, obj: dict[str, Any]) -> Evaluation:
        return cls(
            float_from_json(obj["cost"]),
            float_from_json(obj["planning_s"]),
            float_from_json(obj["execution_s"]),
            dict(obj.get("extra", {})),
        )


@dataclass(frozen=True)
class GenerationRecord:
    """Summary of one evaluated generation; ``evaluations`` counts all evaluations so far."""

    generation: int
    best_cost: float
    mean_cost: float
    best_individual: Individual
    best_planning_s: float
    best_execution_s: float
    seconds: float
    evaluations: int
    new_evaluations: int

    def to_obj(self) -> dict[str, Any]:
        return {
            "generation": self.generation,
            "best_cost": float_to_json(self.best_cost),
            "mean_cost": float_to_json(self.mean_cost),
            "best_individual": self.best_individual.to_obj(),
            "best_planning_s": float_to_json(self.best_planning_s),
            "best_execution_s": float_to_json(self.best_execution_s),
            "seconds": self.seconds,
            "evaluations": self.evaluations,
            "new_evaluations": self.new_evaluations,
        }

    @classmethod
    def from_obj(cls, obj: dict[str, Any]) -> GenerationRecord:
        return cls(
            generation=int(obj["generation"]),
            best_cost=float_from_json(obj["best_cost"]),
            mean_cost=float_from_json(obj["mean_cost"]),
            best_individual=Individual.from_obj(obj["best_individual"]),
            best_planning_s=float_from_json(obj["best_planning_s"]),
            best_execution_s=float_from_json(obj["best_execution_s"]),
            seconds=float(obj["seconds"]),
            evaluations=int(obj["evaluations"]),
            new_evaluations=int(obj["new_evaluations"]),
        )


def rng_state_to_json(rng: np.random.Generator) -> dict[str, Any]:
    """The generator's bit-generator state with arrays as lists."""

    def plain(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, np.integer):
            return int(value)
        return value

    return plain(rng.bit_generator.state)


def rng_from_json(state: dict[str, Any]) -> np.random.Generator:
    """A generator in exactly the saved state."""
    kinds = {k.__name__: k for k in (np.random.PCG64, np.random.PCG64DXSM, np.random.MT19937,
                                     np.random.Philox, np.random.SFC64)}
    name = state.get("bit_generator")
    if name not in kinds:
        raise ValueError(f"unknown bit generator {name!r}")
    bit_generator = kinds[name]()
    bit_generator.state = cast(Any, state)
    return np.random.Generator(bit_generator)
