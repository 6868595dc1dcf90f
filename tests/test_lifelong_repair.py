"""Carrying GA individuals over a changed ground graph: validity (AH-graph invariants) and kept references."""

from __future__ import annotations

import numpy as np
import pytest

from elvira_pddl.generator import generate_world
from elvira_pddl.graphs import is_connected
from elvira_pddl.hierarchy.ahgraph import build_hierarchy
from elvira_pddl.hierarchy.ga import (
    UNIVERSE,
    GAConfig,
    GeneticOptimizer,
    Individual,
    decode_hierarchy,
    repair,
)
from elvira_pddl.hierarchy.ga.clustering import as_indexed
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.hierarchy.ga.references import to_anchor_form
from elvira_pddl.lifelong.events import AddConnection, AddPlace, RemovePlace, apply_events
from elvira_pddl.lifelong.optimizers import adopt_ground, carry_over
from elvira_pddl.world import World


@pytest.fixture(scope="module")
def world() -> World:
    return generate_world(8, seed=5, n_boxes=0)


def check_valid(individual: Individual, world: World) -> None:
    """The individual is canonical on ``world`` and decodes to a valid AH-graph with connected clusters."""
    ground = as_indexed(world.graph())
    decoded = decode_hierarchy(individual, ground)
    assert decoded.individual == individual, "canonical: no invalid or repeated seed, no empty chromosome"
    hierarchy = build_hierarchy(world, decoded.parent_maps())  # raises on a broken invariant
    for lower, upper in zip(hierarchy.levels, hierarchy.levels[1:]):
        if list(upper.graph.nodes) == [UNIVERSE]:
            continue
        for kids in upper.children.values():
            assert is_connected(lower.graph.subgraph(kids))


def removable_places(world: World) -> list[str]:
    """One inner place per room whose removal keeps the place graph connected."""
    chosen = []
    for room, places in sorted(world.rooms().items()):
        for p in places:
            trial = world.graph().copy()
            trial.remove_node(p)
            if world.places[p].kind == "place" and is_connected(trial):
                chosen.append(p)
                break
    return chosen


def test_a_removed_seed_drops_only_what_referred_to_it(world: World) -> None:
    seeds = removable_places(world)
    individual = repair(Individual.of(seeds, (2, 4), (0,)), world.graph())
    assert individual == Individual.of(seeds, (2, 4), (0,))
    smaller = apply_events(world, [RemovePlace(seeds[1])])
    old, new = as_indexed(world.graph()), as_indexed(smaller.graph())
    carried = carry_over(individual, old, new)
    check_valid(carried, smaller)
    assert carried == Individual.of(seeds[:1] + seeds[2:], (1, 3), (0,)), "references renumbered, not shifted"
    assert to_anchor_form(decode_hierarchy(carried, new))[1:] == to_anchor_form(decode_hierarchy(individual, old))[1:]
    positional = repair(individual, new)
    assert to_anchor_form(decode_hierarchy(positional, new))[1] != [seeds[2], seeds[4]], (
        "the positional repair would point the level-2 seeds at other clusters")


def test_a_removed_seed_chain_goes_entirely(world: World) -> None:
    seeds = removable_places(world)
    individual = Individual.of(seeds, (1, 3), (0, 1))
    smaller = apply_events(world, [RemovePlace(seeds[1])])
    carried = carry_over(individual, as_indexed(world.graph()), as_indexed(smaller.graph()))
    check_valid(carried, smaller)
    form = to_anchor_form(decode_hierarchy(carried, smaller.graph()))
    assert all(seeds[1] not in chromosome for chromosome in form)
    assert form[1] == [seeds[3]]


def test_new_places_join_the_clusters_or_become_unitary(world: World) -> None:
    seeds = removable_places(world)
    individual = Individual.of(seeds, (0, 2))
    door = next(p for p in world.places.values() if p.kind == "door")
    bigger = apply_events(world, [
        AddPlace("new-c", door.x + 3, door.y, "new", "room-centre"), AddPlace("new-p1", door.x + 5, door.y, "new"),
        AddConnection(door.id, "new-c", 3.0), AddConnection("new-c", "new-p1", 2.0),
        AddPlace("island", 99.0, 99.0, "far"),
    ])
    old, new = as_indexed(world.graph()), as_indexed(bigger.graph())
    carried = carry_over(individual, old, new)
    check_valid(carried, bigger)
    assert carried == individual, "nothing the individual refers to changed"
    level1 = decode_hierarchy(carried, new).levels[1]
    owner = dict(zip(new.nodes, level1.owner))
    assert owner["new-c"] < level1.n_seeded and owner["new-p1"] == owner["new-c"], "BFS grew into the new room"
    assert owner["island"] >= level1.n_seeded, "an unreachable place is a unitary cluster"
    assert len(level1) == level1.n_seeded + 1


def test_adopt_ground_repairs_the_population_and_invalidates_the_cache(world: World) -> None:
    current = {"world": world}

    def evaluate(batch: list[Individual]) -> list[Evaluation]:
        for individual in batch:
            check_valid(individual, current["world"])
        return [Evaluation(float(1 + ind.n_seeds)) for ind in batch]

    optimizer = GeneticOptimizer(world.graph(), evaluate, np.random.default_rng(3), GAConfig(population_size=8))
    for _ in range(3):
        optimizer.step()
    seeds = {s for ind in optimizer.population for s in (ind[0] if len(ind) else ())}
    removed = sorted(seeds & set(removable_places(world)))[:2] or removable_places(world)[:2]
    smaller = apply_events(world, [RemovePlace(p) for p in removed])
    current["world"] = smaller
    adopt_ground(optimizer, as_indexed(smaller.graph()))
    assert optimizer.cache == {} and optimizer.best is None
    assert len(optimizer.population) == 8
    for individual in optimizer.population:
        check_valid(individual, smaller)
        assert not set(removed) & set(individual[0] if len(individual) else ())
    record = optimizer.step()
    assert record.new_evaluations >= 1
