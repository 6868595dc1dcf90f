"""References between chromosomes, and the paper's ContainReferenceToSeed / AddReferenceToSeed /
RemoveReferenceToSeed (Figs. 6 and 8).

Integer seeds are positional: index j of level q means "the j-th node of level q", and that node changes when
seeds below are inserted or removed. The operators therefore work on the *anchor form* of an individual, where
every seed is replaced by the ground anchor of the node it denotes (see ``DecodedLevel``): a chain of seeds
q, q+1, ... that refer to each other all share one anchor, so

* ContainReferenceToSeed(c_k, c_c, s) — chromosome k refers to the seed s of chromosome c directly
  (its seed denotes the cluster s grew) or indirectly (through seeds of the chromosomes in between, footnote 4,
  or through the unitary clusters that wrap s's cluster where no seed of a middle chromosome reached it) —
  is "the anchor of s is in chromosome k";
* AddReferenceToSeed appends that anchor to chromosome k, RemoveReferenceToSeed deletes it.

Turning the anchor form back into indices (``from_anchor_form``) renumbers every reference so it keeps pointing
at the same node: this is how references "are reordered to correctly keep previous references" (Fig. 8).
A reference whose node no longer exists (it was a unitary cluster now absorbed by a seed, or its seed was lost)
is dropped, as are repeated seeds and the chromosomes left empty: the result is a repaired individual.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import cast

import networkx as nx

from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.hierarchy.ga.decode import DecodedHierarchy, LevelStack
from elvira_pddl.hierarchy.ga.encoding import Individual

AnchorForm = list[list[Hashable]]


def to_anchor_form(decoded: DecodedHierarchy) -> AnchorForm:
    """Each seed of the canonical individual replaced by the anchor of the node it denotes."""
    form: AnchorForm = []
    for q, chromosome in enumerate(decoded.individual):
        anchors = decoded.levels[q].anchors
        form.append(list(chromosome) if q == 0 else [anchors[cast(int, s)] for s in chromosome])
    return form


def from_anchor_form(form: Sequence[Sequence[Hashable]], ground: nx.Graph | IndexedGraph) -> Individual:
    """The repaired individual whose seeds denote the nodes anchored as in ``form``."""
    stack = LevelStack(as_indexed(ground))
    for anchors in form:
        stack.push_anchors(anchors)
    return stack.result().individual


def seed_anchor(decoded: DecodedHierarchy, c: int, seed: Hashable) -> Hashable | None:
    """Anchor of the node of level c that ``seed`` (a ground id for c = 0, else an index) denotes, or None."""
    if c == 0:
        return seed if seed in decoded.ground.index else None
    if isinstance(seed, bool) or not isinstance(seed, int):
        return None
    anchors = decoded.levels[c].anchors
    return anchors[seed] if 0 <= seed < len(anchors) else None


def contain_reference(form: AnchorForm, k: int, anchor: Hashable) -> bool:
    """ContainReferenceToSeed: chromosome k refers, directly or not, to the seed anchored at ``anchor``."""
    return k < len(form) and anchor in form[k]


def add_reference(form: AnchorForm, k: int, anchor: Hashable) -> None:
    """AddReferenceToSeed: append a reference to ``anchor`` to chromosome k (created, empty ones below too)."""
    while len(form) <= k:
        form.append([])
    if anchor not in form[k]:
        form[k].append(anchor)


def remove_reference(form: AnchorForm, k: int, anchor: Hashable) -> None:
    """RemoveReferenceToSeed: drop the reference to ``anchor`` from chromosome k."""
    if k < len(form):
        form[k] = [a for a in form[k] if a != anchor]


def contains_reference_to_seed(decoded: DecodedHierarchy, k: int, c: int, seed: Hashable) -> bool:
    """ContainReferenceToSeed(i(k), i(c), seed) on a decoded individual (k > c, 0-based chromosomes)."""
    if not k > c or c >= len(decoded.individual) or seed not in decoded.individual[c]:
        return False
    return contain_reference(to_anchor_form(decoded), k, seed_anchor(decoded, c, seed))
