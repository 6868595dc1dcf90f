"""Random tasks: the paper's one-box kinds and multi-box kinds (k boxes to rooms, a stack of k, clear a room).

``random_tasks`` draws distinct tasks with random relative frequencies. Kinds (``TaskKind``):

* ``stack``: a box on a box in a far room (boxes in other rooms preferred);
* ``fetch``: a box (a buried one when there is one) to a place in a far room;
* ``goto``: the robot to a place in a far room;
* ``move`` (k boxes): each of k boxes to a place in a room far from it;
* ``tower`` (k boxes): a stack of k boxes, built on the first one where it stands, the others from other rooms
  where possible;
* ``clear`` (k boxes): every box of a room that holds 2..k of them to places of one nearby room.

"Far" is the farther half of the candidate rooms by path length from the object, "nearby" one of the
``NEARBY`` nearest rooms (at most the nearer half);
only places reachable from the robot are used. Path lengths come from one Dijkstra (scipy) per source object,
over the place graph indexed once. With ``max_boxes`` 1 only the one-box kinds are drawn, and the draws are
those of earlier versions: the same world and seed give the same tasks.
"""

from __future__ import annotations

import enum
import itertools
from collections.abc import Iterable, Sequence

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from elvira_pddl.atoms import Atom
from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import node_connected_component
from elvira_pddl.tasks import GoalKey, Task, goal_holds, goal_key
from elvira_pddl.world import World

#: The largest k of the multi-box kinds.
MAX_BOXES = 10
#: How many of the nearest rooms a ``clear`` task may take the boxes to.
NEARBY = 5


class TaskKind(enum.StrEnum):
    """The kinds of random task."""

    STACK = "stack"
    FETCH = "fetch"
    GOTO = "goto"
    MOVE = "move"
    TOWER = "tower"
    CLEAR = "clear"


SINGLE_KINDS = (TaskKind.STACK, TaskKind.FETCH, TaskKind.GOTO)
MULTI_KINDS = (TaskKind.MOVE, TaskKind.TOWER, TaskKind.CLEAR)
#: Draws in a row without a new task after which the world is taken to have no more (about 0.5 s; without it,
#: asking a small world for many more tasks than it has took 50 draws per task asked).
DRY_ATTEMPTS = 20_000


def random_tasks(world: World, n: int, rng: np.random.Generator, max_boxes: int = 1,
                 kinds: Iterable[TaskKind] | None = None, min_boxes: int = 2) -> list[Task]:
    """``n`` distinct tasks with random relative frequencies in [0.2, 1] (see the module docstring).

    Kinds are drawn uniformly among ``kinds`` (default: the one-box kinds, and the multi-box kinds when
    ``max_boxes`` >= 2) that the world allows; a multi-box task has k boxes, k uniform in
    ``min_boxes``..``max_boxes``.
    """
    if not 1 <= max_boxes <= MAX_BOXES:
        raise BadInput(f"max boxes must be in 1..{MAX_BOXES}, got {max_boxes}")
    if not 2 <= min_boxes:
        raise BadInput(f"min boxes must be at least 2, got {min_boxes}")
    chooser = _TaskChooser(world)
    wanted = list(kinds) if kinds is not None else list(SINGLE_KINDS) + (list(MULTI_KINDS) if max_boxes >= 2 else [])
    allowed = chooser.kinds(max_boxes)
    drawn = [k for k in wanted if k in allowed]
    if n > 0 and not drawn:
        raise BadInput(f"world {world.name!r} allows no random task of the kinds asked "
                       f"({', '.join(k.value for k in wanted)}: a task needs a second room or boxes)")
    tasks: list[Task] = []
    seen: set[GoalKey] = set()
    attempts = last_new = 0
    while len(tasks) < n:
        attempts += 1
        if attempts > 50 * n + 100 or attempts - last_new > DRY_ATTEMPTS:
            raise BadInput(f"world {world.name!r} allows only {len(tasks)} distinct random tasks, {n} asked")
        kind = TaskKind(_pick([k.value for k in drawn], rng))
        made: tuple[str, tuple[Atom, ...]] | None
        if kind in SINGLE_KINDS:
            made = chooser.make(kind, rng)
        else:
            k = int(rng.integers(min(min_boxes, max_boxes), max_boxes + 1))
            made = chooser.make_multi(kind, k, rng)
        if made is None:
            continue
        name, goal = made
        if goal_key(goal) in seen or goal_holds(world, goal):
            continue
        seen.add(goal_key(goal))
        last_new = attempts
        tasks.append(Task(f"t{len(tasks) + 1}-{name}", goal, round(float(rng.uniform(0.2, 1.0)), 3)))
    return tasks


def _pick(items: Sequence[str], rng: np.random.Generator) -> str:
    return items[int(rng.integers(len(items)))]


class _TaskChooser:
    """Candidate objects for random tasks and the "far room" choice."""

    def __init__(self, world: World) -> None:
        self.world = world
        graph = world.graph()
        self.reachable = sorted(node_connected_component(graph, world.robot))
        self.room_of = {p: world.places[p].room for p in self.reachable}
        self.rooms: dict[str, list[str]] = {}
        for p in self.reachable:
            self.rooms.setdefault(self.room_of[p], []).append(p)
        self.boxes = [b for b in sorted(world.boxes) if world.box_place(b) in self.room_of]
        covered = {world.boxes[b].on for b in self.boxes}
        self.buried = [b for b in self.boxes if b in covered]
        self._distances: dict[str, dict[str, float]] = {}
        self._matrix: tuple[dict[str, int], csr_matrix] | None = None

    def kinds(self, max_boxes: int = 1) -> list[TaskKind]:
        kinds = []
        if len(self.boxes) >= 2:
            kinds.append(TaskKind.STACK)
        if self.boxes and len(self.rooms) >= 2:
            kinds.append(TaskKind.FETCH)
        if len(self.rooms) >= 2 or len(self.reachable) >= 2:
            kinds.append(TaskKind.GOTO)
        if max_boxes >= 2 and len(self.boxes) >= 2 and len(self.rooms) >= 2:
            kinds += [TaskKind.MOVE, TaskKind.TOWER, TaskKind.CLEAR]
        return kinds

    def make(self, kind: TaskKind, rng: np.random.Generator) -> tuple[str, tuple[Atom, ...]]:
        world = self.world
        if kind is TaskKind.STACK:
            box = _pick(self.boxes, rng)
            here = world.box_place(box)
            others = [b for b in self.boxes if b != box]
            elsewhere = [b for b in others if self.room_of[world.box_place(b)] != self.room_of[here]]
            candidates = elsewhere or others
            by_room: dict[str, list[str]] = {}
            for b in candidates:
                by_room.setdefault(self.room_of[world.box_place(b)], []).append(b)
            under = _pick(by_room[self._far_room(here, sorted(by_room), rng)], rng)
            return f"stack-{box}-on-{under}", (("on", box, under),)
        if kind is TaskKind.FETCH:
            box = _pick(self.buried or self.boxes, rng)
            here = world.box_place(box)
            rooms = sorted(r for r in self.rooms if r != self.room_of[here])
            place = _pick(self.rooms[self._far_room(here, rooms, rng)], rng)
            return f"fetch-{box}-to-{place}", (("box-at", box, place),)
        rooms = sorted(r for r in self.rooms if r != self.room_of[world.robot])
        if rooms:
            place = _pick(self.rooms[self._far_room(world.robot, rooms, rng)], rng)
        else:
            place = _pick([p for p in self.reachable if p != world.robot], rng)
        return f"goto-{place}", (("robot-at", place),)

    def make_multi(self, kind: TaskKind, k: int, rng: np.random.Generator) -> tuple[str, tuple[Atom, ...]] | None:
        """A task of a multi-box kind over ``k`` boxes (None when this draw does not give one)."""
        world = self.world
        k = min(k, len(self.boxes))
        if kind is TaskKind.MOVE:
            boxes = [self.boxes[int(i)] for i in rng.choice(len(self.boxes), size=k, replace=False)]
            goal: list[Atom] = []
            for box in boxes:
                here = world.box_place(box)
                rooms = sorted(r for r in self.rooms if r != self.room_of[here])
                goal.append(("box-at", box, _pick(self.rooms[self._far_room(here, rooms, rng)], rng)))
            return f"move{k}-{'-'.join(boxes)}", tuple(goal)
        if kind is TaskKind.TOWER:
            base = _pick(self.boxes, rng)
            base_room = self.room_of[world.box_place(base)]
            others = [b for b in self.boxes if b != base]
            elsewhere = [b for b in others if self.room_of[world.box_place(b)] != base_room]
            pool = elsewhere if len(elsewhere) >= k - 1 else others
            chosen = [pool[int(i)] for i in rng.choice(len(pool), size=k - 1, replace=False)]
            tower = [base, *chosen]
            return f"tower{k}-{'-'.join(tower)}", tuple(("on", up, down) for down, up in itertools.pairwise(tower))
        by_room: dict[str, list[str]] = {}
        for b in self.boxes:
            by_room.setdefault(self.room_of[world.box_place(b)], []).append(b)
        full = sorted(r for r, inside in by_room.items() if 2 <= len(inside) <= k)
        if not full:
            return None
        room = _pick(full, rng)
        source = self.rooms[room][0]
        others = sorted(r for r in self.rooms if r != room)
        target = self._near_room(source, others, rng)
        spots = self.rooms[target]
        goal = [("box-at", b, spots[i % len(spots)]) for i, b in enumerate(by_room[room])]
        return f"clear{len(goal)}-{room}-to-{target}", tuple(goal)

    def _room_distances(self, source: str) -> dict[str, float]:
        """Room -> path length from ``source`` to the room's nearest reachable place."""
        if source not in self._distances:
            if self._matrix is None:
                index = {p: i for i, p in enumerate(self.world.places)}
                rows = [index[c.a] for c in self.world.connections]
                cols = [index[c.b] for c in self.world.connections]
                weights = [max(c.length, 1e-9) for c in self.world.connections]
                n = len(index)
                self._matrix = (index, csr_matrix((weights, (rows, cols)), shape=(n, n)))
            index, matrix = self._matrix
            dist = dijkstra(matrix, directed=False, indices=index[source])
            self._distances[source] = {r: float(min(dist[index[p]] for p in places))
                                       for r, places in self.rooms.items()}
        return self._distances[source]

    def _far_room(self, source: str, rooms: list[str], rng: np.random.Generator) -> str:
        """A room drawn from the farther half of ``rooms`` (by path length from ``source`` to its nearest place)."""
        dist = self._room_distances(source)
        ranked = sorted(rooms, key=lambda r: (dist[r], r))
        return _pick(ranked[len(ranked) // 2:], rng)

    def _near_room(self, source: str, rooms: list[str], rng: np.random.Generator) -> str:
        """A room drawn from the ``NEARBY`` rooms of ``rooms`` nearest to ``source`` (at most half of them)."""
        dist = self._room_distances(source)
        ranked = sorted(rooms, key=lambda r: (dist[r], r))
        return _pick(ranked[:max(1, min(NEARBY, len(ranked) // 2))], rng)
