"""The execution-cost model h(t) of the fitness (paper eq. 11), learned from the task history.

* A move over an edge of length ``L`` is estimated as ``L * seconds_per_metre`` (the *prior*), where
  ``seconds_per_metre`` is the median of duration/length over every logged move on an edge of length > 0.
* An edge that has been driven ``n`` times with mean duration ``m`` is estimated as
  ``(n * m + k * prior) / (n + k)``: its own average, shrunk towards the prior by the pseudo-count ``k``.
* A manipulation is estimated as the average logged duration of its kind (the paper: "we average time
  consumption").

Without data the defaults hold: 0.5 m/s (2 s per metre) and 10 s per manipulation. Every logged action counts,
whatever the record's outcome (a record only lists actions that were completed).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from elvira_pddl.atoms import ACTION_SIGNATURES, Action
from elvira_pddl.edges import EdgeKey, edge_key, read_edge_list
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_json, write_json_atomic
from elvira_pddl.history import HistoryRecord
from elvira_pddl.world import World

FORMAT = "elvira-costmodel"
DEFAULT_SECONDS_PER_METRE = 2.0
DEFAULT_MANIPULATION_S = 10.0
DEFAULT_PSEUDO_COUNT = 3.0


@dataclass(frozen=True)
class Mean:
    """An average of ``n`` observed durations."""

    n: int
    mean_s: float


@dataclass
class ExecutionCostModel:
    """Learned seconds per metre, per-edge averages and per-kind manipulation averages, on ``world``'s edges."""

    world: World
    seconds_per_metre: float = DEFAULT_SECONDS_PER_METRE
    edges: dict[EdgeKey, Mean] = field(default_factory=dict)
    manipulation: dict[str, Mean] = field(default_factory=dict)
    pseudo_count: float = DEFAULT_PSEUDO_COUNT
    default_manipulation_s: float = DEFAULT_MANIPULATION_S
    move_samples: int = 0
    ignored_moves: int = 0

    @classmethod
    def learn(
        cls, records: Iterable[HistoryRecord], world: World, pseudo_count: float = DEFAULT_PSEUDO_COUNT
    ) -> ExecutionCostModel:
        """Fit the model to the logged actions; moves over edges ``world`` does not have are counted and ignored."""
        if not (isinstance(pseudo_count, (int, float)) and 0 <= pseudo_count < math.inf):
            raise BadInput(f"pseudo-count must be a finite number >= 0, got {pseudo_count!r}")
        graph = world.graph()
        ratios: list[float] = []
        edge_durations: dict[EdgeKey, list[float]] = {}
        kind_durations: dict[str, list[float]] = {}
        ignored = 0
        for record in records:
            for step in record.actions:
                name, args = step.action[0], step.action[1:]
                if name != "move":
                    kind_durations.setdefault(name, []).append(step.duration_s)
                elif graph.has_edge(*args):
                    edge_durations.setdefault(edge_key(*args), []).append(step.duration_s)
                    length = float(graph.edges[args[0], args[1]]["length"])
                    if length > 0:
                        ratios.append(step.duration_s / length)
                else:
                    ignored += 1
        return cls(
            world=world,
            seconds_per_metre=statistics.median(ratios) if ratios else DEFAULT_SECONDS_PER_METRE,
            edges={k: Mean(len(v), statistics.fmean(v)) for k, v in sorted(edge_durations.items())},
            manipulation={k: Mean(len(v), statistics.fmean(v)) for k, v in sorted(kind_durations.items())},
            pseudo_count=pseudo_count,
            move_samples=len(ratios),
            ignored_moves=ignored,
        )

    # ----------------------------------------------------------------- estimates
    def edge_seconds(self, a: str, b: str) -> float:
        """The estimated duration of a move from ``a`` to ``b``; ``BadInput`` when they are not connected."""
        graph = self.world.graph()
        if not graph.has_edge(a, b):
            raise BadInput(f"no connection between {a!r} and {b!r} in world {self.world.name!r}")
        prior = float(graph.edges[a, b]["length"]) * self.seconds_per_metre
        seen = self.edges.get(edge_key(a, b))
        if seen is None:
            return prior
        return (seen.n * seen.mean_s + self.pseudo_count * prior) / (seen.n + self.pseudo_count)

    def action_seconds(self, action: Action) -> float:
        """The estimated duration of one action of world ids."""
        name = action[0]
        if name == "move":
            if len(action) != 3:
                raise BadInput(f"move takes 2 arguments: {action!r}")
            return self.edge_seconds(action[1], action[2])
        if name not in ACTION_SIGNATURES:
            raise BadInput(f"unknown action {name!r} (known: {', '.join(ACTION_SIGNATURES)})")
        seen = self.manipulation.get(name)
        return self.default_manipulation_s if seen is None else seen.mean_s

    def estimate(self, plan: Iterable[Action]) -> float:
        """The estimated execution time in seconds of a plan of world ids."""
        return sum(self.action_seconds(tuple(step)) for step in plan)

    def learned_world(self) -> World:
        """The world with every connection's length replaced by its *effective* length: the estimated time to
        drive it times the nominal speed (``edge_seconds / seconds_per_metre``). Planning on it (same ids, same
        topology) minimises the estimated driving time instead of the distance; a slow corridor looks long."""
        from elvira_pddl.world import Connection

        connections = [Connection(c.a, c.b, self.edge_seconds(c.a, c.b) / self.seconds_per_metre)
                       for c in self.world.connections]
        return self.world.with_changes(connections=connections, version=self.world.version)

    # ----------------------------------------------------------------- JSON
    def to_dict(self) -> dict[str, Any]:
        """The JSON form (the world is not included: give it again to ``from_dict``)."""
        return {
            "format": FORMAT,
            "seconds_per_metre": self.seconds_per_metre,
            "pseudo_count": self.pseudo_count,
            "default_manipulation_s": self.default_manipulation_s,
            "move_samples": self.move_samples,
            "ignored_moves": self.ignored_moves,
            "edges": [{"a": a, "b": b, "n": m.n, "mean_s": m.mean_s} for (a, b), m in sorted(self.edges.items())],
            "manipulation": {k: {"n": m.n, "mean_s": m.mean_s} for k, m in sorted(self.manipulation.items())},
        }

    @classmethod
    def from_dict(cls, data: Any, world: World, source: str = "cost model") -> ExecutionCostModel:
        """Rebuild a model saved with ``to_dict`` on ``world``; ``BadInput`` with a one-line reason if malformed."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise BadInput(f"{source}: not a cost model (expected \"format\": \"{FORMAT}\")")
        edges = read_edge_list(data, "edges", source, lambda entry, where: _mean(entry, f"{source}: {where}"))
        kinds = data.get("manipulation", {})
        if not isinstance(kinds, dict):
            raise BadInput(f"{source}: 'manipulation' must be an object")
        manipulation = {}
        for kind, entry in kinds.items():
            if kind not in ACTION_SIGNATURES or kind == "move":
                raise BadInput(f"{source}: unknown manipulation {kind!r}")
            manipulation[kind] = _mean(entry, f"{source}: manipulation.{kind}")
        return cls(
            world=world,
            seconds_per_metre=_number(data, "seconds_per_metre", DEFAULT_SECONDS_PER_METRE, source),
            edges=edges,
            manipulation=manipulation,
            pseudo_count=_number(data, "pseudo_count", DEFAULT_PSEUDO_COUNT, source),
            default_manipulation_s=_number(data, "default_manipulation_s", DEFAULT_MANIPULATION_S, source),
            move_samples=int(_number(data, "move_samples", 0, source)),
            ignored_moves=int(_number(data, "ignored_moves", 0, source)),
        )


def _number(data: dict[str, Any], key: str, default: float | None, where: str) -> float:
    """A finite number >= 0 under ``key``; ``default`` when it is missing (None: required)."""
    if key not in data and default is None:
        raise BadInput(f"{where}: missing key {key!r}")
    value = data.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf:
        raise BadInput(f"{where}: {key!r} must be a finite number >= 0")
    return float(value)


def _mean(entry: Any, where: str) -> Mean:
    if not isinstance(entry, dict):
        raise BadInput(f"{where}: expected an object with 'n' and 'mean_s'")
    n = _number(entry, "n", None, where)
    if n < 1 or n != int(n):
        raise BadInput(f"{where}: 'n' must be an integer >= 1")
    return Mean(int(n), _number(entry, "mean_s", None, where))


def save_cost_model(model: ExecutionCostModel, path: str | Path) -> None:
    """Write the model's JSON form atomically."""
    write_json_atomic(path, model.to_dict())


def load_cost_model(path: str | Path, world: World) -> ExecutionCostModel:
    """Read a saved model for ``world``; ``BadInput`` when unreadable or malformed."""
    source = str(path)
    data = read_json(path)
    return ExecutionCostModel.from_dict(data, world, source)
