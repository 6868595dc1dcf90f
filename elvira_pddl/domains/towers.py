"""Where a stack is built best: the stacks of an ``on`` relation, and the places nearest in sum to given ones.

A stack of boxes that come from far apart is built best between them, at a place none of them stands at; both the
manipulation sites of a problem (``compile.stack_hubs``) and the reordering of a plan (``reorder``) look for
such places.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from collections.abc import Set as AbstractSet

from elvira_pddl.domains.routes import Routes


def towers(under: Mapping[str, str]) -> dict[str, list[str]]:
    """The stacks of ``under`` (box -> the box it is on): bottom box -> every box of its stack, the bottom
    included, sorted. Boxes on a cycle of ``under`` (an unsolvable goal) belong to no stack."""
    stacks: dict[str, list[str]] = {}
    for box in sorted(set(under) | set(under.values())):
        b, seen = box, {box}
        while b in under and under[b] not in seen:
            b = under[b]
            seen.add(b)
        if b not in under:
            stacks.setdefault(b, []).append(box)
    return stacks


def nearest_in_sum(routes: Routes, starts: Sequence[str], allowed: AbstractSet[str] | None = None,
                   count: int = 1) -> list[str]:
    """The ``count`` places (of ``allowed``, when given) reached from every place of ``starts`` with the least sum
    of distances from them (ties by name)."""
    total: dict[str, float] = {}
    for k, start in enumerate(starts):
        dist = routes.distances(start)
        if k == 0:
            total = {n: d for n, d in dist.items() if allowed is None or n in allowed}
        else:
            total = {n: t + dist[n] for n, t in total.items() if n in dist}
    return sorted(total, key=lambda n: (total[n], n))[:count]
