"""Which types and static predicates of a PDDL domain form its scene-graph hierarchy, and the hierarchy itself.

A ``SceneMapping`` names the hierarchy's node types from the ground level up (Taskography: location, place,
room), for each level but the top the static predicate linking a node to its parent (``locationinplace``,
``placeinroom``), optional static predicates joining nodes of one level (``roomsconnected``, used to widen), the
predicates that anchor other objects at nodes (``receptacleatlocation``, ``itematlocation``, ``atlocation``: the
fact in the initial state tells where the object is) and the types whose objects are pruned to those the goal
needs (item, receptacle). Taskography's mapping is built in; any other domain gives a small JSON file::

    {"levels": ["location", "place", "room"],
     "parent": {"location": "locationinplace", "place": "placeinroom"},
     "adjacent": ["roomsconnected"],
     "anchors": ["receptacleatlocation", "itematlocation", "atlocation"],
     "prune": ["item", "receptacle"]}

Argument positions are found from the predicates' declared types. ``SceneGraph`` is the hierarchy of one
problem: the parent of every node, the children of every node, and where each anchored object is; it is the
AH-graph of the problem (``to_parent_maps`` gives it in the form ``hierarchy.ahgraph`` builds from).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_json
from elvira_pddl.pddl.syntax import Domain, Problem

TASKOGRAPHY = {
    "levels": ["location", "place", "room"],
    "parent": {"location": "locationinplace", "place": "placeinroom"},
    "adjacent": ["roomsconnected"],
    "anchors": ["receptacleatlocation", "itematlocation", "atlocation"],
    "prune": ["item", "receptacle"],
}


@dataclass(frozen=True)
class SceneMapping:
    """The hierarchy part of a domain (see the module docstring); positions are (child, parent) / (object, node)."""

    levels: tuple[str, ...]
    parent: dict[str, tuple[str, int, int]]
    adjacent: tuple[tuple[str, int, int], ...]
    anchors: tuple[tuple[str, int, int], ...]
    prune: frozenset[str]


def _position(domain: Domain, pred: str, types: tuple[str, ...], where: str) -> tuple[int, ...]:
    """Positions of ``types`` in ``pred``'s declaration (each the first argument of that type or a subtype)."""
    if pred not in domain.predicates:
        raise BadInput(f"{where}: the domain has no predicate {pred!r}")
    declared = domain.predicates[pred]
    below = domain.subtypes()
    result = []
    for typ in types:
        for k, t in enumerate(declared):
            if k not in result and (t == typ or t in below.get(typ, ()) or typ in below.get(t, ())):
                result.append(k)
                break
        else:
            raise BadInput(f"{where}: predicate {pred!r} has no argument of type {typ!r}")
    return tuple(result)


def mapping_from_dict(data: object, domain: Domain, source: str) -> SceneMapping:
    """Check a mapping (the JSON form) against ``domain``; ``BadInput`` naming ``source`` when it does not fit."""
    if not isinstance(data, dict) or not isinstance(data.get("levels"), list) or len(data["levels"]) < 2:
        raise BadInput(f"{source}: a scene mapping is an object with 'levels': at least two type names")
    levels = tuple(str(t) for t in data["levels"])
    for t in levels:
        if t not in domain.types:
            raise BadInput(f"{source}: the domain has no type {t!r}")
    fluents = domain.fluent_predicates()
    parents = data.get("parent", {})
    if not isinstance(parents, dict):
        raise BadInput(f"{source}: 'parent' maps each level's type but the top to a predicate")
    parent: dict[str, tuple[str, int, int]] = {}
    for low, high in pairwise(levels):
        pred = parents.get(low)
        if not isinstance(pred, str):
            raise BadInput(f"{source}: 'parent' has no predicate for type {low!r}")
        if pred in fluents:
            raise BadInput(f"{source}: parent predicate {pred!r} is changed by an action (must be static)")
        c, p = _position(domain, pred, (low, high), source)
        parent[low] = (pred, c, p)
    adjacent = []
    for pred in data.get("adjacent", []):
        if pred in fluents:
            raise BadInput(f"{source}: adjacency predicate {pred!r} is changed by an action (must be static)")
        typ = next((t for t in levels if _has_two(domain, pred, t)), None)
        if typ is None:
            raise BadInput(f"{source}: adjacency predicate {pred!r} does not join two nodes of one level")
        a, b = _position(domain, pred, (typ, typ), source)
        adjacent.append((pred, a, b))
    anchors = []
    for pred in data.get("anchors", []):
        if pred not in domain.predicates:
            raise BadInput(f"{source}: the domain has no predicate {pred!r}")
        declared = domain.predicates[pred]
        node = [k for k, t in enumerate(declared) if t in levels]
        other = [k for k, t in enumerate(declared) if t not in levels]
        if len(declared) != 2 or len(node) != 1 or len(other) != 1:
            raise BadInput(f"{source}: anchor predicate {pred!r} must join one object to one node")
        anchors.append((pred, other[0], node[0]))
    prune = frozenset(str(t) for t in data.get("prune", []))
    for t in prune:
        if t not in domain.types or t in levels:
            raise BadInput(f"{source}: 'prune' type {t!r} is not a non-hierarchy type of the domain")
    return SceneMapping(levels, parent, tuple(adjacent), tuple(anchors), prune)


def _has_two(domain: Domain, pred: str, typ: str) -> bool:
    return pred in domain.predicates and sum(1 for t in domain.predicates[pred] if t == typ) >= 2


def builtin_mapping(domain: Domain) -> SceneMapping | None:
    """Taskography's mapping when ``domain`` has its types and predicates, else None."""
    try:
        return mapping_from_dict(TASKOGRAPHY, domain, "taskography")
    except BadInput:
        return None


def load_mapping(path: str | Path, domain: Domain) -> SceneMapping:
    """A mapping file (JSON) checked against ``domain``."""
    return mapping_from_dict(read_json(path), domain, str(path))


@dataclass
class SceneGraph:
    """One problem's hierarchy: nodes per level (ground first), parent and children, anchored objects' nodes."""

    mapping: SceneMapping
    nodes: list[list[str]]
    parent: dict[str, str]
    children: dict[str, list[str]]
    level_of: dict[str, int]
    anchor: dict[str, str] = field(default_factory=dict)
    neighbours: dict[str, set[str]] = field(default_factory=dict)

    @property
    def top(self) -> int:
        return len(self.nodes) - 1

    def ancestor(self, node: str, level: int) -> str:
        """The node of ``level`` above ``node`` (``node`` itself at its own level)."""
        while self.level_of[node] < level:
            node = self.parent[node]
        return node

    def descendants(self, node: str) -> list[str]:
        """``node`` and every node below it."""
        out, frontier = [node], [node]
        while frontier:
            frontier = [c for n in frontier for c in self.children.get(n, ())]
            out.extend(frontier)
        return out

    def image(self, level: int) -> dict[str, str]:
        """Each node below ``level`` -> its ancestor at ``level`` (the objects an abstraction collapses)."""
        result: dict[str, str] = {}
        for k in range(level):
            for n in self.nodes[k]:
                result[n] = self.ancestor(n, level)
        return result

    def to_parent_maps(self) -> list[dict[str, str]]:
        """Per level but the top: node -> parent (the form of a hierarchy file's ``levels``)."""
        return [{n: self.parent[n] for n in level} for level in self.nodes[:-1]]


def scene_graph(domain: Domain, problem: Problem, mapping: SceneMapping) -> SceneGraph:
    """The hierarchy of ``problem``; ``BadInput`` when a node has no parent or two."""
    objects_of = problem.objects_of(domain)
    nodes = [list(objects_of.get(t, [])) for t in mapping.levels]
    level_of: dict[str, int] = {}
    for k, level in enumerate(nodes):
        for n in level:
            level_of.setdefault(n, k)
    by_pred: dict[str, list[tuple[str, ...]]] = {}
    for pred, args in problem.init:
        by_pred.setdefault(pred, []).append(args)
    parent: dict[str, str] = {}
    for k, typ in enumerate(mapping.levels[:-1]):
        pred, c, p = mapping.parent[typ]
        for args in by_pred.get(pred, ()):
            child, up = args[c], args[p]
            if level_of.get(child) != k or level_of.get(up) != k + 1:
                continue
            if parent.get(child, up) != up:
                raise BadInput(f"{problem.source}: {typ} {child!r} has two parents ({parent[child]!r}, {up!r})")
            parent[child] = up
        for n in nodes[k]:
            if n not in parent:
                raise BadInput(f"{problem.source}: {typ} {n!r} has no ({pred} ...) parent")
    children: dict[str, list[str]] = {}
    for child, up in parent.items():
        children.setdefault(up, []).append(child)
    anchor: dict[str, str] = {}
    for pred, obj_pos, node_pos in mapping.anchors:
        for args in by_pred.get(pred, ()):
            if args[node_pos] in level_of:
                anchor.setdefault(args[obj_pos], args[node_pos])
    neighbours: dict[str, set[str]] = {}
    for pred, a, b in mapping.adjacent:
        for args in by_pred.get(pred, ()):
            if args[a] in level_of and args[b] in level_of:
                neighbours.setdefault(args[a], set()).add(args[b])
                neighbours.setdefault(args[b], set()).add(args[a])
    return SceneGraph(mapping, nodes, parent, children, level_of, anchor, neighbours)
