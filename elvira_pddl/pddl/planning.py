"""Plan PDDL files, or write their pruned problem: the entry points of the ``pddl`` commands and the bench.

``plan_files`` reads a domain and a problem, finds the scene-graph mapping (Taskography's built in, or a mapping
file) and plans with HPWA or flat. HPWA without a mapping plans flat and says so in the result's message.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from pathlib import Path

from elvira_pddl.errors import PlannerFailure, PlannerTimeout, Unsolvable, UsageError
from elvira_pddl.pddl.engine import DEFAULT_SEARCH
from elvira_pddl.pddl.reader import read_domain, read_problem
from elvira_pddl.pddl.result import PddlPlan
from elvira_pddl.pddl.scenegraph import SceneGraph, SceneMapping, builtin_mapping, load_mapping, scene_graph
from elvira_pddl.pddl.syntax import Domain, Problem


class Method(str, enum.Enum):
    """How to plan: HPWA over the scene graph, or the whole problem at once."""

    HPWA = "hpwa"
    FLAT = "flat"


@dataclass
class Loaded:
    """A domain, a problem and, when a mapping applies, the problem's scene graph."""

    domain: Domain
    problem: Problem
    graph: SceneGraph | None


def load(domain_path: str | Path, problem_path: str | Path, mapping_path: str | Path | None = None) -> Loaded:
    """Read both files and build the scene graph (``BadInput`` for malformed files or a mapping that does not fit)."""
    domain = read_domain(domain_path)
    problem = read_problem(problem_path, domain)
    mapping: SceneMapping | None = load_mapping(mapping_path, domain) if mapping_path else builtin_mapping(domain)
    graph = scene_graph(domain, problem, mapping) if mapping is not None else None
    return Loaded(domain, problem, graph)


def plan_loaded(loaded: Loaded, method: Method | str = Method.HPWA, timeout: float | None = None,
                search: str = DEFAULT_SEARCH) -> PddlPlan:
    """Plan a loaded problem."""
    from elvira_pddl.pddl.hpwa import plan_flat, plan_hpwa

    method = Method(method)
    if method is Method.FLAT or loaded.graph is None:
        result = plan_flat(loaded.domain, loaded.problem, timeout, search)
        if method is Method.HPWA:
            result.method = "flat"
            result.message = (result.message + "; " if result.message else "") + \
                "no scene mapping for this domain (give --mapping): planned flat"
        return result
    return plan_hpwa(loaded.domain, loaded.problem, loaded.graph, timeout, search)


def plan_files(domain_path: str | Path, problem_path: str | Path, method: Method | str = Method.HPWA,
               timeout: float | None = None, mapping_path: str | Path | None = None,
               search: str = DEFAULT_SEARCH) -> PddlPlan:
    """Read and plan; see ``plan_loaded``."""
    return plan_loaded(load(domain_path, problem_path, mapping_path), method, timeout, search)


def pruned_problem(loaded: Loaded, timeout: float | None = None) -> tuple[Problem, PddlPlan]:
    """The problem with only the top-level nodes HPWA's plan passes through, their contents, and the goal's objects.

    The objects of the ``prune`` types kept are those the goal needs (``hpwa.relevant_objects``) and those the
    plan uses; every other object (the agent...) stays. The plan found is returned with it (it is a plan of both).
    """
    from elvira_pddl.pddl.hpwa import plan_hpwa, relevant_objects

    if loaded.graph is None:
        raise UsageError("--prune needs a scene mapping for this domain (give --mapping)")
    graph = loaded.graph
    result = plan_hpwa(loaded.domain, loaded.problem, graph, timeout)
    if not result.solved:
        error = {"unsolvable": Unsolvable, "timeout": PlannerTimeout}.get(result.status.value, PlannerFailure)
        raise error(f"{loaded.problem.source}: cannot prune: HPWA found no plan ({result.status.value})")
    below = loaded.domain.subtypes()
    pruned = {o for o, t in loaded.problem.objects.items() if any(t in below[p] for p in graph.mapping.prune)}
    used = {a for step in result.plan for a in step[1:]}
    objects = relevant_objects(loaded.domain, loaded.problem, graph) | (used & pruned)
    tops = {graph.ancestor(a, graph.top) for a in used if a in graph.level_of}
    tops |= {graph.ancestor(graph.anchor[o], graph.top) for o in objects if o in graph.anchor}
    keep = {o for o in loaded.problem.objects if o not in graph.level_of and o not in pruned} | objects
    for top in tops:
        keep.update(graph.descendants(top))
    from elvira_pddl.pddl.writer import restrict

    return restrict(loaded.problem, keep), result
