"""Recombination (Fig. 6, eqs. 2-8) and mutation (Fig. 8, eqs. 9-10) of individuals.

Both operators take canonical copies of their inputs, edit the anchor form (``references``) and return repaired
individuals, so every child is valid. The ``*_at`` / ``mutate_add`` / ``mutate_delete`` functions are the
deterministic cores; ``recombine`` and ``mutate`` draw their random choices from the given generator.

Recombination, for chromosome c (0-based) and cross point s (1 <= s <= both lengths):

* eq. 4: each child keeps its own first s seeds of chromosome c and takes the other parent's seeds s+1.. as they
  are (integers of chromosomes >= 2 are read in the receptor's own level c, as the encoding is positional);
  a received seed that denotes no node of the receptor, or a node a kept seed already denotes, is "not
  considered" (footnote 3): it is dropped and its references are not moved;
* the sub-hierarchy of every exchanged seed goes with it: each reference to it in chromosomes above c
  (ContainReferenceToSeed, direct or indirect) is removed from the giver and appended, renumbered to the seed's
  node in the receptor, to the receptor's chromosome of the same rank, which is created if missing
  (Fig. 6 loops, in seed order). All removals are done before the additions, so a seed present in both tails
  keeps the references coming from the other parent.

Mutation deletes a random seed of a random chromosome with all the references to it above (chromosomes left
empty are removed, eq. 10), or appends a random node of that chromosome's level that is not yet a seed
(eq. 9). ``new_level_prob`` (an extension, off by default) sometimes instead appends a new top chromosome that
reduces the top level by about half, letting the search deepen hierarchies faster than through recombination.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import networkx as nx
import numpy as np

from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.hierarchy.ga.decode import DecodedHierarchy, decode_hierarchy
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.references import (
    add_reference,
    contain_reference,
    from_anchor_form,
    remove_reference,
    seed_anchor,
    to_anchor_form,
)


def _received(giver: DecodedHierarchy, receptor: DecodedHierarchy, c: int, s: int) -> dict[Hashable, Hashable]:
    """Anchor in the giver -> anchor in the receptor (None: not considered) of the giver's seeds c[s:]."""
    taken = {seed_anchor(receptor, c, v) for v in receptor.individual[c][:s]}
    moved: dict[Hashable, Hashable] = {}
    for v in giver.individual[c][s:]:
        target = seed_anchor(receptor, c, v)
        if target in taken:
            target = None
        if target is not None:
            taken.add(target)
        moved[seed_anchor(giver, c, v)] = target
    return moved


def _recombine_decoded(
    di: DecodedHierarchy, dh: DecodedHierarchy, c: int, s: int, ground: IndexedGraph
) -> tuple[Individual, Individual]:
    if not (0 <= c < min(len(di.individual), len(dh.individual))):
        raise ValueError(f"chromosome {c} is not in both individuals")
    if not (1 <= s <= min(len(di.individual[c]), len(dh.individual[c]))):
        raise ValueError(f"cross point {s} is outside 1..{min(len(di.individual[c]), len(dh.individual[c]))}")
    old_i, old_h = to_anchor_form(di), to_anchor_form(dh)
    to_h, to_i = _received(di, dh, c, s), _received(dh, di, c, s)
    new_i, new_h = [list(x) for x in old_i], [list(x) for x in old_h]
    new_i[c] = old_i[c][:s] + [a for a in to_i.values() if a is not None]
    new_h[c] = old_h[c][:s] + [a for a in to_h.values() if a is not None]
    top = max(len(old_i), len(old_h))
    for old, new, moved in ((old_i, new_i, to_h), (old_h, new_h, to_i)):
        for seed in moved:
            for k in range(c + 1, top):
                if contain_reference(old, k, seed):
                    remove_reference(new, k, seed)
    for old, receptor, moved in ((old_i, new_h, to_h), (old_h, new_i, to_i)):
        for seed, target in moved.items():
            for k in range(c + 1, top):
                if target is not None and contain_reference(old, k, seed):
                    add_reference(receptor, k, target)
    return from_anchor_form(new_i, ground), from_anchor_form(new_h, ground)


def recombine_at(
    i: Individual, h: Individual, chromosome: int, cross_point: int, ground: nx.Graph | IndexedGraph
) -> tuple[Individual, Individual]:
    """Cross chromosome ``chromosome`` (0-based) of the repaired i and h after ``cross_point`` seeds.

    Returns ``(i*, h*)``, ``i*`` keeping i's first seeds (the paper's ``ind_1*``).
    """
    ig = as_indexed(ground)
    return _recombine_decoded(decode_hierarchy(i, ig), decode_hierarchy(h, ig), chromosome, cross_point, ig)


def recombine(
    i: Individual, h: Individual, rng: np.random.Generator, ground: nx.Graph | IndexedGraph
) -> tuple[Individual, Individual]:
    """Fig. 6 with a random chromosome present in both and a random cross point; children are repaired.

    If either repaired parent has no chromosome there is nothing to cross and the repaired parents are returned.
    """
    ig = as_indexed(ground)
    di, dh = decode_hierarchy(i, ig), decode_hierarchy(h, ig)
    shared = min(len(di.individual), len(dh.individual))
    if shared == 0:
        return di.individual, dh.individual
    c = int(rng.integers(shared))
    s = int(rng.integers(1, min(len(di.individual[c]), len(dh.individual[c])) + 1))
    return _recombine_decoded(di, dh, c, s, ig)


def _delete(decoded: DecodedHierarchy, c: int, position: int) -> Individual:
    form = to_anchor_form(decoded)
    anchor = form[c].pop(position)
    for k in range(c + 1, len(form)):
        if contain_reference(form, k, anchor):
            remove_reference(form, k, anchor)
    return from_anchor_form(form, decoded.ground)


def _add(decoded: DecodedHierarchy, c: int, seed: Hashable) -> Individual:
    form = to_anchor_form(decoded)
    anchor = seed_anchor(decoded, c, seed)
    if anchor is None or (c < len(form) and anchor in form[c]):
        raise ValueError(f"{seed!r} is not a node of level {c} that is not yet a seed")
    add_reference(form, c, anchor)
    return from_anchor_form(form, decoded.ground)


def mutate_delete(individual: Individual, chromosome: int, position: int, ground: nx.Graph | IndexedGraph) -> Individual:
    """Delete seed ``position`` of ``chromosome`` (0-based, repaired individual) and every reference to it."""
    decoded = decode_hierarchy(individual, ground)
    if not (0 <= chromosome < len(decoded.individual) and 0 <= position < len(decoded.individual[chromosome])):
        raise ValueError(f"no seed {position} in chromosome {chromosome}")
    return _delete(decoded, chromosome, position)


def mutate_add(individual: Individual, chromosome: int, seed: Hashable, ground: nx.Graph | IndexedGraph) -> Individual:
    """Append ``seed`` (a node of level ``chromosome`` not yet a seed) to the chromosome; references above keep
    pointing at the same nodes. ``chromosome`` may be one past the top, creating a one-seed chromosome."""
    decoded = decode_hierarchy(individual, ground)
    if not 0 <= chromosome <= len(decoded.individual):
        raise ValueError(f"no chromosome {chromosome}")
    return _add(decoded, chromosome, seed)


def add_level(individual: Individual, seeds: Sequence[Hashable], ground: nx.Graph | IndexedGraph) -> Individual:
    """Append a top chromosome with ``seeds`` (indices of the top level; ground ids if the individual is empty);
    the result is repaired."""
    ig = as_indexed(ground)
    canonical = decode_hierarchy(individual, ig).individual
    return decode_hierarchy(Individual(canonical.chromosomes + (tuple(seeds),)), ig).individual


def _level_values(decoded: DecodedHierarchy, c: int) -> list[Hashable]:
    """The seed values denoting the nodes of level c (ground ids for c = 0)."""
    return list(decoded.ground.nodes) if c == 0 else list(range(len(decoded.levels[c])))


def mutate(
    individual: Individual,
    rng: np.random.Generator,
    ground: nx.Graph | IndexedGraph,
    *,
    add_prob: float = 0.5,
    new_level_prob: float = 0.0,
) -> Individual:
    """Fig. 8: add (probability ``add_prob``) or delete a seed of a random chromosome; the result is repaired.

    An add on a chromosome whose level has no free node becomes a delete; the empty individual can only grow
    a first chromosome. With probability ``new_level_prob`` a new top chromosome is tried first (extension).
    """
    ig = as_indexed(ground)
    decoded = decode_hierarchy(individual, ig)
    if new_level_prob > 0.0 and rng.random() < new_level_prob:
        top = len(decoded.levels[-1])
        if top >= 3:
            size = int(rng.integers(2, max(2, (top + 1) // 2) + 1))
            picks = [int(j) for j in rng.choice(top, size=size, replace=False)]
            values = _level_values(decoded, len(decoded.levels) - 1)
            return add_level(decoded.individual, [values[j] for j in picks], ig)
    add = bool(rng.random() < add_prob)
    chromosomes = decoded.individual.chromosomes
    if not chromosomes:
        return _add(decoded, 0, ig.nodes[int(rng.integers(len(ig)))])
    c = int(rng.integers(len(chromosomes)))
    if add:
        present = set(chromosomes[c])
        free = [v for v in _level_values(decoded, c) if v not in present]
        if free:
            return _add(decoded, c, free[int(rng.integers(len(free)))])
    return _delete(decoded, c, int(rng.integers(len(chromosomes[c]))))
