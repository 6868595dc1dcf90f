"""The simulator's hidden truth about how long actions take, as a seeded, JSON-serialisable value.

A move over an edge of length ``L`` takes ``L / (base_speed_mps * factor)`` seconds, with ``factor`` the edge's
speed factor (1 for an edge not listed); a manipulation takes its kind's seconds. With ``noise > 0`` and a
generator, every duration is multiplied by ``max(0.1, 1 + noise * N(0, 1))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from elvira_pddl.edges import EdgeKey, edge_key, read_edge_list
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_json, write_json_atomic
from elvira_pddl.world import World

FORMAT = "elvira-truth"
MANIPULATIONS = ("pick-up", "put-down", "stack", "unstack")
DEFAULT_SPEED_MPS = 0.5
DEFAULT_MANIPULATION_S = 10.0


def _default_manipulation() -> dict[str, float]:
    return {kind: DEFAULT_MANIPULATION_S for kind in MANIPULATIONS}


@dataclass
class TrueDurations:
    """Base speed, per-edge speed factors, per-kind manipulation seconds and relative Gaussian noise."""

    base_speed_mps: float = DEFAULT_SPEED_MPS
    edge_factors: dict[EdgeKey, float] = field(default_factory=dict)
    manipulation_s: dict[str, float] = field(default_factory=_default_manipulation)
    noise: float = 0.0

    @classmethod
    def random(
        cls, world: World, rng: np.random.Generator, noise: float = 0.1, slow_edges: int | None = None
    ) -> TrueDurations:
        """Speed factors uniform in [0.5, 1.5], ``slow_edges`` (default: one in 20, at least one) "slow corridors"
        with a factor in [0.2, 0.3], manipulations uniform in [8, 15] s."""
        keys = sorted({edge_key(c.a, c.b) for c in world.connections})
        factors = {k: round(float(rng.uniform(0.5, 1.5)), 3) for k in keys}
        count = max(1, len(keys) // 20) if slow_edges is None else slow_edges
        for i in sorted(int(i) for i in rng.permutation(len(keys))[: min(count, len(keys))]):
            factors[keys[i]] = round(float(rng.uniform(0.2, 0.3)), 3)
        manipulation = {kind: round(float(rng.uniform(8.0, 15.0)), 2) for kind in MANIPULATIONS}
        return cls(DEFAULT_SPEED_MPS, factors, manipulation, noise)

    def move_seconds(self, a: str, b: str, length: float) -> float:
        """The mean duration of driving ``length`` metres from ``a`` to ``b``."""
        return length / (self.base_speed_mps * self.edge_factors.get(edge_key(a, b), 1.0))

    def sample(self, mean_s: float, rng: np.random.Generator | None) -> float:
        """A measured duration around ``mean_s`` (exactly ``mean_s`` without noise or generator)."""
        if rng is None or self.noise <= 0:
            return mean_s
        return mean_s * max(0.1, 1.0 + self.noise * float(rng.standard_normal()))

    # ----------------------------------------------------------------- JSON
    def to_dict(self) -> dict[str, Any]:
        """The JSON form (the ``elvira-truth`` file)."""
        return {
            "format": FORMAT,
            "base_speed_mps": self.base_speed_mps,
            "noise": self.noise,
            "manipulation_s": dict(self.manipulation_s),
            "edge_factors": [{"a": a, "b": b, "factor": f} for (a, b), f in sorted(self.edge_factors.items())],
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "truth") -> TrueDurations:
        """Rebuild from ``to_dict`` output; ``BadInput`` with a one-line reason on anything malformed."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise BadInput(f"{source}: not a truth file (expected \"format\": \"{FORMAT}\")")
        speed = _positive(data.get("base_speed_mps", DEFAULT_SPEED_MPS), "base_speed_mps", source)
        noise = data.get("noise", 0.0)
        if not _is_number(noise) or not 0 <= noise < math.inf:
            raise BadInput(f"{source}: 'noise' must be a finite number >= 0")
        manipulation = _default_manipulation()
        given = data.get("manipulation_s", {})
        if not isinstance(given, dict):
            raise BadInput(f"{source}: 'manipulation_s' must be an object")
        for kind, seconds in given.items():
            if kind not in MANIPULATIONS:
                raise BadInput(f"{source}: unknown manipulation {kind!r} (known: {', '.join(MANIPULATIONS)})")
            manipulation[kind] = _positive(seconds, f"manipulation_s.{kind}", source)
        factors = read_edge_list(data, "edge_factors", source,
                                 lambda entry, where: _positive(entry.get("factor"), f"{where}.factor", source))
        return cls(speed, factors, manipulation, float(noise))


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _positive(value: Any, what: str, source: str) -> float:
    if not _is_number(value) or not 0 < value < math.inf:
        raise BadInput(f"{source}: {what} must be a finite number > 0")
    return float(value)


def check_truth_fits(truth: TrueDurations, world: World, source: str) -> None:
    """``BadInput`` unless every edge ``truth`` has a speed factor for is a connection of ``world`` (a truth file
    made for another world would silently drive at default speeds)."""
    edges = {edge_key(c.a, c.b) for c in world.connections}
    for a, b in truth.edge_factors:
        if (a, b) not in edges:
            raise BadInput(f"{source}: made for another world: {a}-{b} is not a connection of {world.name!r}")


def save_truth(truth: TrueDurations, path: str | Path) -> None:
    """Write the truth file atomically."""
    write_json_atomic(path, truth.to_dict())


def load_truth(path: str | Path) -> TrueDurations:
    """Read a truth file; ``BadInput`` when unreadable or malformed."""
    source = str(path)
    data = read_json(path)
    return TrueDurations.from_dict(data, source)
