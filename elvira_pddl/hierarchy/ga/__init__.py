"""Genetic optimization of the AH-graph (ELVIRA paper, section IV): encoding, Fig. 4 clustering, decoding,
recombination and mutation, populations, selection and the generational loop with elitism and checkpoints."""

from elvira_pddl.hierarchy.ga.clustering import Clusterization, IndexedGraph, as_indexed, cluster
from elvira_pddl.hierarchy.ga.decode import UNIVERSE, DecodedHierarchy, decode, decode_hierarchy, repair
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.loop import GAConfig, GeneticOptimizer
from elvira_pddl.hierarchy.ga.operators import (
    add_level,
    mutate,
    mutate_add,
    mutate_delete,
    recombine,
    recombine_at,
)
from elvira_pddl.hierarchy.ga.population import (
    individual_from_parent_maps,
    individual_from_partition,
    initial_population,
    random_individual,
)
from elvira_pddl.hierarchy.ga.records import Evaluation, GenerationRecord
from elvira_pddl.hierarchy.ga.selection import roulette_select, tournament_select

__all__ = [
    "UNIVERSE",
    "Clusterization",
    "DecodedHierarchy",
    "Evaluation",
    "GAConfig",
    "GenerationRecord",
    "GeneticOptimizer",
    "IndexedGraph",
    "Individual",
    "add_level",
    "as_indexed",
    "cluster",
    "decode",
    "decode_hierarchy",
    "individual_from_parent_maps",
    "individual_from_partition",
    "initial_population",
    "mutate",
    "mutate_add",
    "mutate_delete",
    "random_individual",
    "recombine",
    "recombine_at",
    "repair",
    "roulette_select",
    "tournament_select",
]
