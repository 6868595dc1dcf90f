"""Compile one level of an AH-graph and a task into a ``PlanningProblem``, keeping the names both ways.

A ``LevelState`` is the state of the robot and the boxes in terms of one level's nodes: boxes stand at the
ancestor (at that level) of their place. ``compile_state`` turns a state, a goal in the level's node ids, a node
subset and a box subset into a problem; ``compile_level`` does it from the world for a goal in world ids, and
``compile_ground`` on the place graph itself (flat planning: no hierarchy needed).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable
from dataclasses import dataclass, field

from elvira_pddl.domains.problem import ACTION_SIGNATURES, Action, Atom, PlanningProblem
from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import Graph
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.names import sanitise
from elvira_pddl.world import World

#: predicate -> positions (1-based) of its location arguments
LOCATION_ARGS: dict[str, tuple[int, ...]] = {"box-at": (2,), "robot-at": (1,)}


@dataclass
class Compiled:
    """A compiled problem, its level and the maps between PDDL names and world/hierarchy ids.

    Location and box ids live in separate maps: at an abstract level a node may carry a box's id.
    """

    problem: PlanningProblem
    level: int
    to_id: dict[str, str]
    location_names: dict[str, str]
    box_names: dict[str, str]

    def plan_ids(self, plan: list[Action]) -> list[Action]:
        """A plan in PDDL names -> the same plan in world/hierarchy ids."""
        to_id = self.to_id.__getitem__
        return [(step[0], *map(to_id, step[1:])) for step in plan]

    def plan_names(self, plan: list[Action]) -> list[Action]:
        """A plan in world/hierarchy ids -> PDDL names."""
        result = []
        for step in plan:
            kinds = ACTION_SIGNATURES[step[0]]
            result.append((step[0],) + tuple(
                (self.location_names if kind == "location" else self.box_names)[x] for x, kind in zip(step[1:], kinds)
            ))
        return result


def step_locations(step: Action) -> list[str]:
    """The location arguments of a plan step (by the action's signature)."""
    return [x for x, kind in zip(step[1:], ACTION_SIGNATURES[step[0]]) if kind == "location"]


@dataclass
class LevelState:
    """Robot and boxes in the node ids of one level (``floor``: box -> node; ``on``: box -> box below)."""

    level: int
    robot: str
    floor: dict[str, str] = field(default_factory=dict)
    on: dict[str, str] = field(default_factory=dict)
    holding: str | None = None

    @classmethod
    def ground(cls, world: World) -> LevelState:
        """The world's state at level 0 (places are their own nodes)."""
        floor = {b.id: b.at for b in world.boxes.values() if b.at is not None}
        on = {b.id: b.on for b in world.boxes.values() if b.on is not None}
        return cls(0, world.robot, floor, on)

    @classmethod
    def from_world(cls, world: World, hierarchy: Hierarchy, level: int) -> LevelState:
        floor = {b.id: hierarchy.ancestor(b.at, level) for b in world.boxes.values() if b.at is not None}
        on = {b.id: b.on for b in world.boxes.values() if b.on is not None}
        return cls(level, hierarchy.ancestor(world.robot, level), floor, on)

    def lift(self, hierarchy: Hierarchy) -> LevelState:
        """The same state one level up (every node replaced by its parent)."""
        parent = hierarchy.levels[self.level].parent
        return LevelState(self.level + 1, parent[self.robot], {b: parent[n] for b, n in self.floor.items()},
                          dict(self.on), self.holding)

    def box_node(self, box: str) -> str | None:
        """The node a box's stack stands at (None while it is held)."""
        while box in self.on:
            box = self.on[box]
        return self.floor.get(box)

    def apply(self, plan: Iterable[Action]) -> LevelState:
        """The state after a plan in this level's ids (the plan is assumed valid)."""
        s = LevelState(self.level, self.robot, dict(self.floor), dict(self.on), self.holding)
        for step in plan:
            name = step[0]
            if name == "move":
                s.robot = step[2]
            elif name == "pick-up":
                s.floor.pop(step[1], None)
                s.holding = step[1]
            elif name == "put-down":
                s.floor[step[1]] = step[2]
                s.holding = None
            elif name == "stack":
                s.on[step[1]] = step[2]
                s.holding = None
            elif name == "unstack":
                s.on.pop(step[1], None)
                s.holding = step[1]
        return s


def manipulation_sites(state: LevelState, goal: Iterable[Atom], boxes: Iterable[str]) -> set[str]:
    """Where manipulation can be needed: the boxes' nodes, the goal's box locations, the robot's node when it
    holds a box. Limiting manipulation to these nodes keeps every solvable task solvable (a box put down on the
    way can as well be put down where it was picked up), though it can rule out plans that stage a box midway."""
    sites = {n for b in boxes if (n := state.box_node(b)) is not None}
    sites |= {atom[2] for atom in goal if atom[0] == "box-at"}
    if state.holding is not None:
        sites.add(state.robot)
    return sites


def stack_hubs(graph: Graph, nodes: set[str], state: LevelState, goal: Iterable[Atom]) -> set[str]:
    """For each stack the goal builds without fixing its place (no ``box-at`` atom on its boxes) from boxes at
    three or more nodes: the node of ``nodes`` nearest in sum to its boxes' nodes (over ``graph``'s edge
    ``length``, within ``nodes``; ties by name). A stack of boxes from far apart is built best between them, at
    a node where none of them may stand: adding it to the manipulation sites keeps such plans possible."""
    goal = tuple(goal)
    under = {atom[1]: atom[2] for atom in goal if atom[0] == "on"}
    if len(under) < 2:
        return set()
    placed = {atom[1] for atom in goal if atom[0] == "box-at"}
    bottom: dict[str, str] = {}
    for box in set(under) | set(under.values()):
        b = box
        while b in under:
            b = under[b]
        bottom[box] = b
    towers: dict[str, list[str]] = {}
    for box, base in bottom.items():
        towers.setdefault(base, []).append(box)
    hubs: set[str] = set()
    for boxes in towers.values():
        if placed & set(boxes):
            continue
        where = [state.robot if b == state.holding else state.box_node(b) for b in sorted(boxes)]
        starts = [n for n in where if n is not None and n in nodes]
        if len(set(starts)) < 3:
            continue
        total: dict[str, float] | None = None
        for start in starts:
            dist = _distances(graph, nodes, start)
            total = dict(dist) if total is None else {n: t + dist[n] for n, t in total.items() if n in dist}
        if total:
            hubs.add(min(total, key=lambda n: (total[n], n)))
    return hubs


def _distances(graph: Graph, nodes: set[str], source: str) -> dict[str, float]:
    """Shortest distances (edge ``length``) from ``source`` to the nodes of ``nodes`` it reaches within them."""
    dist = {source: 0.0}
    heap = [(0.0, source)]
    adjacency = graph.adj
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, data in adjacency[u].items():
            if v in nodes:
                nd = d + data.get("length", 0.0)
                if nd < dist.get(v, math.inf):
                    dist[v] = nd
                    heapq.heappush(heap, (nd, v))
    return dist


def stacking_pairs(state: LevelState, goal: Iterable[Atom], boxes: Iterable[str]) -> set[tuple[str, str]]:
    """The ``(box, under)`` pairs of ``boxes`` that stacking or unstacking can be needed for: the stacks of the
    state and the goal's ``on`` atoms.

    Limiting ``stack``/``unstack`` to them keeps every solvable task solvable at the same optimal cost: a plan
    that stacks a box on another for any other reason can put it down at the same place instead (and pick it up
    instead of unstacking it later), for the same cost, since the floor holds any number of boxes and leaving
    the other box clear only enables actions."""
    inside = set(boxes)
    pairs = {(b, u) for b, u in state.on.items() if b in inside and u in inside}
    pairs |= {(atom[1], atom[2]) for atom in goal if atom[0] == "on" and atom[1] in inside and atom[2] in inside}
    return pairs


def relevant_boxes(world: World, goal: Iterable[Atom]) -> set[str]:
    """The boxes that can matter for ``goal``: every box it names, with the whole stack that holds each one."""
    named = {x for atom in goal for x in atom[1:] if x in world.boxes}
    result: set[str] = set()
    for stack in world.stacks():
        if named & set(stack):
            result.update(stack)
    return result


def _location_names(nodes: list[str], taken: set[str], world_names: dict[str, str], level: int) -> dict[str, str]:
    names: dict[str, str] = {}
    used: set[str] = set()
    named = world_names.__getitem__ if level == 0 else sanitise
    for node in nodes:
        name = named(node)
        if name in used or name in taken:
            suffix = 1
            while f"{name}-l{level}-{suffix}" in taken or f"{name}-l{level}-{suffix}" in used:
                suffix += 1
            name = f"{name}-l{level}-{suffix}"
        used.add(name)
        names[node] = name
    return names


def goal_at_level(hierarchy: Hierarchy, goal: Iterable[Atom], level: int) -> tuple[Atom, ...]:
    """A goal in world ids with its places replaced by their ancestors at ``level``."""
    result = []
    for atom in goal:
        positions = LOCATION_ARGS.get(atom[0], ())
        result.append(tuple(
            hierarchy.ancestor(x, level) if i in positions else x for i, x in enumerate(atom) if i > 0
        ))
        result[-1] = (atom[0], *result[-1])
    return tuple(dict.fromkeys(result))


def compile_state(
    world: World,
    graph: Graph,
    state: LevelState,
    goal: Iterable[Atom],
    nodes: Iterable[str] | None = None,
    boxes: Iterable[str] | None = None,
    use_costs: bool = True,
    name: str | None = None,
    prune_sites: bool = False,
) -> Compiled:
    """The problem of reaching ``goal`` (ids of ``state.level``) from ``state`` over ``nodes`` with ``boxes``;
    ``graph`` is the graph of that level (edge attribute ``length`` in metres).

    With ``prune_sites`` manipulation is limited to the nodes where the boxes stand, the goal's box locations and
    the robot's node when it holds a box (``manipulation_sites``), and stacking to the pairs that can need it
    (``stacking_pairs``).
    """
    level = state.level
    node_set = set(graph.nodes if nodes is None else nodes)
    node_list = sorted(node_set)
    box_list = sorted(world.boxes) if boxes is None else sorted(set(boxes))
    box_set = set(box_list)
    world_names = world.pddl_names()
    box_names = {b: world_names[b] for b in box_list}
    loc_names = _location_names(node_list, set(box_names.values()), world_names, level)

    def loc(node: str) -> str:
        if node not in node_set:
            raise BadInput(f"node {node!r} of level {level} is outside the problem")
        return loc_names[node]

    # edges in a deterministic order (a networkx subgraph view iterates a set: hash order)
    adjacency = graph.adj
    edge_list: list[tuple[str, str, int]] = []
    add = edge_list.append
    for a in node_list:
        la = loc_names[a]
        for b, data in adjacency[a].items():
            if a < b and b in node_set:
                add((la, loc_names[b], round(data.get("length", 0.0) * 100)))
    edges = tuple(edge_list)
    on_floor, on = [], []
    for b in box_list:
        if b in state.on:
            if state.on[b] not in box_set:
                raise BadInput(f"box {b!r} is on {state.on[b]!r}, which is left out of the problem")
            on.append((box_names[b], box_names[state.on[b]]))
        elif b in state.floor:
            on_floor.append((box_names[b], loc(state.floor[b])))
        elif b != state.holding:
            raise BadInput(f"box {b!r} has no position")
    goal_atoms = []
    for atom in goal:
        positions = LOCATION_ARGS.get(atom[0], ())
        args = []
        for i, x in enumerate(atom[1:], start=1):
            if i in positions:
                args.append(loc(x))
            elif x in box_names:
                args.append(box_names[x])
            else:
                raise BadInput(f"goal object {x!r} is not in the problem")
        goal_atoms.append((atom[0], *args))
    holding = box_names.get(state.holding) if state.holding is not None else None
    goal = tuple(goal)
    sites = (manipulation_sites(state, goal, box_list) & node_set) | stack_hubs(graph, node_set, state, goal) \
        if prune_sites else None
    pairs = sorted((box_names[b], box_names[u]) for b, u in stacking_pairs(state, goal, box_list)) if prune_sites \
        else None
    problem = PlanningProblem(
        name=sanitise(name or f"{world.name}-l{level}"),
        locations=tuple(loc_names[n] for n in node_list),
        edges=edges,
        boxes=tuple(box_names[b] for b in box_list),
        robot=loc(state.robot),
        on_floor=tuple(on_floor),
        on=tuple(on),
        goal=tuple(dict.fromkeys(goal_atoms)),
        holding=holding,
        use_costs=use_costs,
        sites=None if sites is None else tuple(loc_names[n] for n in sorted(sites)),
        stack_pairs=None if pairs is None else tuple(pairs),
    )
    to_id = {v: k for k, v in loc_names.items()} | {v: k for k, v in box_names.items()}
    return Compiled(problem, level, to_id, loc_names, box_names)


def compile_level(
    world: World,
    hierarchy: Hierarchy,
    level: int,
    goal: Iterable[Atom],
    nodes: Iterable[str] | None = None,
    boxes: Iterable[str] | None = None,
    use_costs: bool = True,
    name: str | None = None,
    prune_sites: bool = False,
) -> Compiled:
    """The task ``goal`` (world ids) at ``level`` from the world's state, over ``nodes`` with ``boxes``."""
    state = LevelState.from_world(world, hierarchy, level)
    return compile_state(world, hierarchy.levels[level].graph, state, goal_at_level(hierarchy, goal, level), nodes,
                         boxes, use_costs, name, prune_sites)


def compile_ground(
    world: World,
    goal: Iterable[Atom],
    boxes: Iterable[str] | None = None,
    use_costs: bool = True,
    name: str | None = None,
    prune_sites: bool = False,
) -> Compiled:
    """The task ``goal`` (world ids) on the whole place graph, with ``boxes`` (default: all)."""
    return compile_state(world, world.graph(), LevelState.ground(world), tuple(dict.fromkeys(goal)), None, boxes,
                         use_costs, name, prune_sites)
