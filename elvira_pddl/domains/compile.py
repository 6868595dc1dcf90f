"""Compile one level of an AH-graph and a task into a ``PlanningProblem``, keeping the names both ways.

A ``LevelState`` is the state of the robot and the boxes in terms of one level's nodes: boxes stand at the
ancestor (at that level) of their place. ``compile_state`` turns a state, a goal in the level's node ids, a node
subset and a box subset into a problem; ``compile_level`` does it from the world for a goal in world ids, and
``compile_ground`` on the place graph itself (flat planning: no hierarchy needed).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

from elvira_pddl.domains.problem import ACTION_SIGNATURES, Action, Atom, PlanningProblem
from elvira_pddl.domains.routes import Routes
from elvira_pddl.domains.towers import nearest_in_sum, towers
from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import Graph
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.memo import PerObjectMemo
from elvira_pddl.names import sanitise
from elvira_pddl.world import World

#: predicate -> positions (1-based) of its location arguments
LOCATION_ARGS: dict[str, tuple[int, ...]] = {"box-at": (2,), "robot-at": (1,)}


@dataclass
class Compiled:
    """A compiled problem, its level and the maps between PDDL names and world/hierarchy ids.

    Location and box ids live in separate maps: at an abstract level a node may carry a box's id. The location
    maps are shared with the compiler's cache: read them, never change them.
    """

    problem: PlanningProblem
    level: int
    location_names: dict[str, str]
    box_names: dict[str, str]
    #: PDDL location name -> node id (shared, like ``location_names``)
    location_ids: dict[str, str]
    _to_id: dict[str, str] | None = field(default=None, repr=False)

    @property
    def to_id(self) -> dict[str, str]:
        """PDDL name (location or box) -> world/hierarchy id."""
        if self._to_id is None:
            self._to_id = self.location_ids | {v: k for k, v in self.box_names.items()}
        return self._to_id

    def plan_ids(self, plan: list[Action]) -> list[Action]:
        """A plan in PDDL names -> the same plan in world/hierarchy ids (location and box names never coincide:
        ``to_id`` maps each to one id)."""
        return _translate(plan, self.location_ids, {v: k for k, v in self.box_names.items()})

    def plan_names(self, plan: list[Action]) -> list[Action]:
        """A plan in world/hierarchy ids -> PDDL names."""
        return _translate(plan, self.location_names, self.box_names)


def _translate(plan: list[Action], locations: dict[str, str], boxes: dict[str, str]) -> list[Action]:
    """Each step's location arguments through ``locations``, its box arguments through ``boxes``."""
    result: list[Action] = []
    add = result.append
    for step in plan:
        name = step[0]
        kinds = _ARGUMENT_KINDS[name]
        if len(kinds) == 2 and len(step) == 3:
            add((name, (locations if kinds[0] else boxes)[step[1]], (locations if kinds[1] else boxes)[step[2]]))
        else:
            add((name,) + tuple((locations if is_location else boxes)[x] for x, is_location in zip(step[1:], kinds)))
    return result


#: action -> for each argument, whether it is a location
_ARGUMENT_KINDS = {name: tuple(kind == "location" for kind in kinds) for name, kinds in ACTION_SIGNATURES.items()}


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
    def from_world(cls, world: World, hierarchy: Hierarchy, level: int,
                   boxes: Iterable[str] | None = None) -> LevelState:
        """The world's state at ``level``; with ``boxes``, only those boxes (the others left out: a planner
        that uses no other box gets the same answers from it, for less)."""
        wanted = None if boxes is None else boxes if isinstance(boxes, (set, frozenset)) else set(boxes)
        everything = world.boxes.values()
        chosen = everything if wanted is None else [b for b in everything if b.id in wanted]
        ancestor = hierarchy.ancestor
        floor = {b.id: ancestor(b.at, level) for b in chosen if b.at is not None}
        on = {b.id: b.on for b in chosen if b.on is not None}
        return cls(level, ancestor(world.robot, level), floor, on)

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


def stack_hubs(graph: Graph, nodes: AbstractSet[str], state: LevelState, goal: Iterable[Atom]) -> set[str]:
    """For each stack the goal builds without fixing its place (no ``box-at`` atom on its boxes) from boxes at
    three or more nodes: the node of ``nodes`` nearest in sum to its boxes' nodes (``towers.nearest_in_sum`` over
    ``graph``'s edge ``length`` within ``nodes``). A stack of boxes from far apart is built best between them, at
    a node where none of them may stand: adding it to the manipulation sites keeps such plans possible."""
    goal = tuple(goal)
    under = {atom[1]: atom[2] for atom in goal if atom[0] == "on"}
    if len(under) < 2:
        return set()
    placed = {atom[1] for atom in goal if atom[0] == "box-at"}
    routes: Routes | None = None
    hubs: set[str] = set()
    for boxes in towers(under).values():
        if placed & set(boxes):
            continue
        where = [state.robot if b == state.holding else state.box_node(b) for b in boxes]
        starts = [n for n in where if n is not None and n in nodes]
        if len(set(starts)) < 3:
            continue
        if routes is None:
            adjacency = graph.adj
            routes = Routes({(u, v): round(data.get("length", 0.0) * 100) for u in nodes
                             for v, data in adjacency[u].items() if v in nodes})
        hubs.update(nearest_in_sum(routes, starts))
    return hubs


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
    boxes = world.boxes
    named = {x for atom in goal for x in atom[1:] if x in boxes}
    result: set[str] = set()
    if not named:
        return result
    above = {b.on: b.id for b in boxes.values() if b.on is not None}
    for box in named:
        bottom = boxes[box]
        while bottom.on is not None:
            bottom = boxes[bottom.on]
        if bottom.id in result or bottom.at is None:
            continue
        top = bottom.id
        result.add(top)
        while top in above:
            top = above[top]
            result.add(top)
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


@dataclass(frozen=True, eq=False)
class _MapPart:
    """What a problem takes from its level's graph and node set alone: the nodes, their PDDL names (``to_id``
    the other way), the locations and the edges of the problem."""

    node_set: frozenset[str]
    loc_names: dict[str, str]
    to_id: dict[str, str]
    locations: tuple[str, ...]
    edges: tuple[tuple[str, str, int], ...]


#: map parts kept per graph (node sets); all are dropped when there are more
_MAPS_PER_GRAPH = 32


class _GraphPart:
    """What ``compile_state`` derives from one graph, kept for as long as the graph lives: each node's
    neighbours after it (in the adjacency's order, i.e. the order the edges loop of ``compile_state`` meets
    them) with the edge's cost in centimetres, derived for a node when a problem first has it, and the map parts
    of the node sets met last.

    A graph is not changed once it is planned on (the world and hierarchy builders finish it first; a changed
    world is a new world with a new graph); the node and edge counts are checked all the same, and a graph
    whose counts moved gets a fresh part."""

    __slots__ = ("adj", "forward", "maps", "named", "names_unique", "sanitised_names", "shape")

    def __init__(self, graph: Graph) -> None:
        self.reset(graph)

    def reset(self, graph: Graph) -> None:
        """Derive everything afresh from ``graph``."""
        self.shape = (graph.number_of_nodes(), graph.number_of_edges())
        self.adj = graph.adj
        #: node -> its later neighbours with the edge's cost (filled by ``later``)
        self.forward: dict[str, tuple[tuple[str, int], ...]] = {}
        self.maps: dict[tuple, _MapPart] = {}
        #: ``forward`` with each edge as the problem's (name, name, cost) tuple, per naming (level 0: the
        #: world's names, kept with the dict they came from; abstract levels: the sanitised ids)
        self.named: dict[str, tuple[object, dict[str, tuple[tuple[str, tuple[str, str, int]], ...]]]] = {}
        #: the nodes' sanitised names (an abstract level's location names; found on first use: level 0 names
        #: its nodes otherwise) and whether no two nodes share one
        self.sanitised_names: set[str] | None = None
        self.names_unique = False

    def later(self, a: str) -> tuple[tuple[str, int], ...]:
        """``a``'s neighbours after it, in the adjacency's order, with the edge's cost in centimetres."""
        hit = self.forward.get(a)
        if hit is None:
            hit = self.forward[a] = tuple(
                (b, round(data.get("length", 0.0) * 100)) for b, data in self.adj[a].items() if a < b)
        return hit

    def named_later(self, naming: str, names: dict[str, str] | None
                    ) -> tuple[dict[str, tuple[tuple[str, tuple[str, str, int]], ...]], Callable[[str], str]]:
        """The nodes' named later edges met so far under a naming (by ``names``, a node -> name dict, or,
        without it, by the sanitised ids), and the function naming a node; each edge tuple is made once and
        shared by every problem that has the edge."""
        hit = self.named.get(naming)
        if hit is None or hit[0] is not names:
            hit = self.named[naming] = (names, {})
        return hit[1], (sanitise if names is None else names.__getitem__)

    def abstract_names(self, graph: Graph) -> set[str] | None:
        """The sanitised names of the graph's nodes when no two nodes share one (else None)."""
        if self.sanitised_names is None:
            self.sanitised_names = {sanitise(n) for n in graph.nodes}
            self.names_unique = len(self.sanitised_names) == graph.number_of_nodes()
        return self.sanitised_names if self.names_unique else None


_GRAPH_PARTS: PerObjectMemo[Graph, _GraphPart] = PerObjectMemo()


def clear_caches() -> None:
    """Forget what was derived from graphs (benchmarks measuring first calls use this)."""
    _GRAPH_PARTS.clear()


def _graph_part(graph: Graph) -> _GraphPart:
    part = _GRAPH_PARTS.get(graph, _GraphPart)
    if part.shape != (graph.number_of_nodes(), graph.number_of_edges()):
        part.reset(graph)
    return part


def _map_part(graph: Graph, nodes: Iterable[str] | None, level: int, world_names: dict[str, str],
              box_names: dict[str, str]) -> _MapPart:
    """The map part of a problem over ``nodes`` of ``graph`` (all of them: None), cached per graph when the
    location names do not depend on the problem's boxes.

    They do not at level 0 (a world's PDDL names are unique over places and boxes, so ``_location_names``
    adds no suffix: the names are the world's, each a function of the place's id alone, see
    ``names.build_name_map``), nor at an abstract level whose nodes' sanitised names are unique and name none of
    the problem's boxes (no suffix either: the names are the sanitised ids). So an entry depends on the graph
    and the node set only, and stays right for every world version that keeps the graph.
    """
    part = _graph_part(graph)
    node_set = frozenset(graph.nodes if nodes is None else nodes)
    if level == 0:
        cacheable = True
    else:
        names = part.abstract_names(graph)
        cacheable = names is not None and names.isdisjoint(box_names.values())
    key = (node_set, level)
    if cacheable:
        hit = part.maps.get(key)
        if hit is not None:
            return hit
    node_list = sorted(node_set)
    if level == 0:  # the world's names: unique over places and boxes, so _location_names would add no suffix
        loc_names = {n: world_names[n] for n in node_list}
    else:
        loc_names = _location_names(node_list, set(box_names.values()), world_names, level)
    edge_list: list[tuple[str, str, int]] = []
    add = edge_list.append
    if cacheable:  # the names are the world's (level 0) or the sanitised ids: the graph's named edges serve
        named, name = (part.named_later("world", world_names) if level == 0
                       else part.named_later("sanitised", None))
        for a in node_list:
            edges = named.get(a)
            if edges is None:
                na = name(a)
                edges = named[a] = tuple((b, (na, name(b), cost)) for b, cost in part.later(a))
            for b, edge in edges:
                if b in node_set:
                    add(edge)
    else:
        for a in node_list:
            la = loc_names[a]
            for b, cost in part.later(a):
                if b in node_set:
                    add((la, loc_names[b], cost))
    made = _MapPart(node_set, loc_names, dict(zip(loc_names.values(), loc_names)),
                    tuple(loc_names.values()), tuple(edge_list))
    if cacheable:
        if len(part.maps) >= _MAPS_PER_GRAPH:
            part.maps.clear()
        part.maps[key] = made
    return made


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
    box_list = sorted(world.boxes) if boxes is None else sorted(set(boxes))
    box_set = set(box_list)
    world_names = world.pddl_names()
    box_names = {b: world_names[b] for b in box_list}
    part = _map_part(graph, nodes, level, world_names, box_names)
    node_set, loc_names = part.node_set, part.loc_names

    def loc(node: str) -> str:
        if node not in node_set:
            raise BadInput(f"node {node!r} of level {level} is outside the problem")
        return loc_names[node]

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
        locations=part.locations,
        edges=part.edges,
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
    return Compiled(problem, level, loc_names, box_names, part.to_id)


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
