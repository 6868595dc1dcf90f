"""Split an abstract plan into chunks and derive each chunk's concrete goal one level down.

A chunk is at most ``window`` abstract moves, followed by the manipulation actions done where the moves end.
Its goal one level down: for every box it touches, the box's final relation (held, on a box, on the floor --
at the goal's node when the task wants the box there); for a chunk of moves only, the robot at the entry node
of the last cluster (the child of that cluster next to the cluster it came from), or at the task's own
robot goal when that lies in the last cluster.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from elvira_pddl.atoms import Action, Atom
from elvira_pddl.domains.compile import LevelState
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.world import World


@dataclass
class Chunk:
    """A run of abstract steps, the clusters it visits (robot's start cluster first)."""

    steps: list[Action]
    clusters: list[str]

    @property
    def moves_only(self) -> bool:
        return all(step[0] == "move" for step in self.steps)


def split_plan(plan: list[Action], start: str, window: int) -> list[Chunk]:
    """Chunks of at most ``window`` moves, each closed by the manipulations that follow its moves.

    Manipulations that include a ``put-down`` get a chunk of their own (over their cluster only), so that the
    box is put down in the cluster the abstract plan chose and not on the way there.
    """
    chunks: list[Chunk] = []
    current: list[Action] = []
    clusters = [start]
    robot = start

    def close() -> None:
        nonlocal current, clusters
        if current:
            chunks.append(Chunk(current, clusters))
        current, clusters = [], [robot]

    i = 0
    while i < len(plan):
        if plan[i][0] == "move":
            if len(current) >= window:
                close()
            current.append(plan[i])
            robot = plan[i][2]
            clusters.append(robot)
            i += 1
            continue
        j = i
        while j < len(plan) and plan[j][0] != "move":
            j += 1
        manipulations = plan[i:j]
        if any(step[0] == "put-down" for step in manipulations):
            close()
        current.extend(manipulations)
        close()
        i = j
    close()
    return chunks


def _dist(world: World, a: str, b: str) -> float:
    pa, pb = world.places[a], world.places[b]
    return math.hypot(pa.x - pb.x, pa.y - pb.y)


def entry_node(world: World, hierarchy: Hierarchy, level: int, into: str, came_from: str, robot: str) -> str:
    """The child (at ``level``) of cluster ``into`` next to a child of ``came_from``, nearest to ``robot``."""
    upper = hierarchy.levels[level + 1]
    graph = hierarchy.levels[level].graph
    reps = hierarchy.levels[level].representative
    from_kids = set(upper.children[came_from])
    candidates = [c for c in upper.children[into] if any(n in from_kids for n in graph.neighbors(c))]
    if not candidates:
        candidates = list(upper.children[into])
    return min(candidates, key=lambda c: (_dist(world, reps[robot], reps[c]), c))


def chunk_goal(
    world: World,
    hierarchy: Hierarchy,
    level: int,
    chunk: Chunk,
    state_above: LevelState,
    state: LevelState,
    goal: tuple[Atom, ...],
) -> tuple[Atom, ...]:
    """The goal, in ids of ``level``, that refines ``chunk`` (a run of steps at ``level + 1``).

    ``goal`` is the task's goal in ids of ``level``; ``state_above``/``state`` are the states before the chunk.
    """
    after = state_above.apply(chunk.steps)
    result: list[Atom] = []
    box_targets = {a[1]: a[2] for a in goal if a[0] == "box-at"}
    touched = list(dict.fromkeys(s[1] for s in chunk.steps if s[0] != "move"))
    for box in touched:
        if after.holding == box:
            result.append(("holding", box))
        elif box in after.on:
            result.append(("on", box, after.on[box]))
        else:
            result.append(("on-floor", box))
            target = box_targets.get(box)
            if target is not None and hierarchy.ancestor(target, level + 1, level) == after.floor.get(box):
                result.append(("box-at", box, target))
    if chunk.moves_only and chunk.steps:
        last = chunk.clusters[-1]
        robot_goal = [a[1] for a in goal if a[0] == "robot-at"]
        if robot_goal and hierarchy.levels[level].parent[robot_goal[0]] == last:
            result.append(("robot-at", robot_goal[0]))
        else:
            result.append(("robot-at", entry_node(world, hierarchy, level, last, chunk.clusters[-2], state.robot)))
    return tuple(result)
