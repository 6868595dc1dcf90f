"""The genetic encoding of an AH-graph (ELVIRA paper, section IV-A, eq. 1).

An individual is a vector of k-1 chromosomes building a k-level hierarchy over a ground graph; each chromosome
is the ordered list of seeds that cluster one level into the next (Fig. 4):

* chromosome 1 holds ground node ids (the graph's own node ids, strings in this project);
* chromosome q >= 2 holds integer indices of the nodes of level q-1, **0-based** (the paper writes them 1-based:
  its ``n^2_i = j`` is ``j - 1`` here).

The nodes of a level are numbered like this: first the clusters grown from the valid seeds, in seed order, then
one unitary cluster for each node of the level below that no seed reached, in the order of that level's own
numbering (the ground level is numbered by sorted node id). An empty chromosome therefore builds a copy of the
level below with the same numbering, which is why removing it changes nothing above.
"""

from __future__ import annotations

import json
from collections.abc import Hashable, Iterator, Sequence
from dataclasses import dataclass
from numbers import Integral
from typing import cast

Chromosome = tuple[Hashable, ...]
IndividualKey = tuple[Chromosome, ...]


def _as_index(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise TypeError(f"seeds of chromosomes 2.. are integer cluster indices, got {value!r}")
    return int(value)


@dataclass(frozen=True, slots=True)
class Individual:
    """An immutable vector of chromosomes; ``Individual()`` is the flat hierarchy (ground + universe)."""

    chromosomes: tuple[Chromosome, ...] = ()

    def __post_init__(self) -> None:
        chromosomes = tuple(tuple(c) for c in self.chromosomes)
        if chromosomes:
            chromosomes = (chromosomes[0],) + tuple(tuple(_as_index(s) for s in c) for c in chromosomes[1:])
        object.__setattr__(self, "chromosomes", chromosomes)

    @classmethod
    def of(cls, *chromosomes: Sequence[Hashable]) -> Individual:
        """``Individual.of(("a", "b"), (0,))``."""
        return cls(tuple(tuple(c) for c in chromosomes))

    def __len__(self) -> int:
        return len(self.chromosomes)

    def __iter__(self) -> Iterator[Chromosome]:
        return iter(self.chromosomes)

    def __getitem__(self, q: int) -> Chromosome:
        return self.chromosomes[q]

    @property
    def n_seeds(self) -> int:
        """Total number of seeds over all chromosomes."""
        return sum(len(c) for c in self.chromosomes)

    def key(self) -> IndividualKey:
        """A hashable key, equal for equal individuals (for fitness caching)."""
        return self.chromosomes

    def to_obj(self) -> list[list[Hashable]]:
        """A JSON-ready list of lists (ground ids must be JSON scalars)."""
        return [list(c) for c in self.chromosomes]

    @classmethod
    def from_obj(cls, obj: Sequence[Sequence[Hashable]]) -> Individual:
        """Inverse of ``to_obj``."""
        if isinstance(obj, (str, bytes)) or not all(
            isinstance(c, Sequence) and not isinstance(c, (str, bytes)) for c in obj
        ):
            raise ValueError("an individual is a list of chromosomes, each a list of seeds")
        return cls(tuple(tuple(c) for c in obj))

    def to_json(self) -> str:
        """Compact JSON text, e.g. ``[["2","8","10"],[0,2],[1]]``."""
        return json.dumps(self.to_obj(), separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> Individual:
        """Inverse of ``to_json``."""
        return cls.from_obj(json.loads(text))

    def paper_notation(self) -> str:
        """The paper's 1-based notation, e.g. ``{(2,8,10),(1,3),(2)}``."""
        parts = []
        for q, c in enumerate(self.chromosomes):
            seeds = [str(s) for s in c] if q == 0 else [str(cast(int, s) + 1) for s in c]
            parts.append("(" + ",".join(seeds) + ")")
        return "{" + ",".join(parts) + "}"
