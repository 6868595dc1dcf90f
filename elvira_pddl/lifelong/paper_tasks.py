"""The paper's kinds of task, drawn on the part of the building known at the time.

A *manipulation* task takes a box out of a heap (a buried one when there is one, so it needs unstacking) and
puts it on a pile in a far room: ``(on X Y)`` with Y the top of another stack. A *navigation* task sends the
robot to the centre of a far room: ``(robot-at r-c)``. "Far" is the farther half of the candidates by path
length. Relative frequencies (the true probabilities the robot is asked with) are uniform in [0.2, 1].
"""

from __future__ import annotations

from collections.abc import Sequence
from collections.abc import Set as AbstractSet

import numpy as np

from elvira_pddl.graphs import shortest_path_lengths
from elvira_pddl.tasks import GoalKey, Task, goal_key
from elvira_pddl.world import World


def _pick(items: Sequence[str], rng: np.random.Generator) -> str:
    return items[int(rng.integers(len(items)))]


def _far(world: World, source: str, candidates: list[str], place_of: dict[str, str]) -> list[str]:
    """The farther half of ``candidates`` (ids whose place is ``place_of[id]``) by path length from ``source``."""
    dist = shortest_path_lengths(world.graph(), source)
    reachable = [c for c in candidates if place_of[c] in dist]
    ranked = sorted(reachable, key=lambda c: (dist[place_of[c]], c))
    return ranked[len(ranked) // 2:]


def _frequency(rng: np.random.Generator) -> float:
    return round(float(rng.uniform(0.2, 1.0)), 3)


def manipulation_task(world: World, number: int, rng: np.random.Generator, taken: AbstractSet[GoalKey],
                      prefer: AbstractSet[str] = frozenset()) -> Task | None:
    """A new ``(on X Y)`` task (None when the world allows none that is not ``taken``). Boxes in ``prefer``
    (e.g. the newly anchored ones) come first, boxes and piles that ``taken`` tasks already use last."""
    stacks = world.stacks()
    room = {b: world.places[world.box_place(b)].room for s in stacks for b in s}
    used = {x for key in taken for atom in key if atom[0] == "on" for x in atom[1:]}
    buried = [b for s in stacks for b in s[:-1]]
    tops = [s[-1] for s in stacks]
    for pool in ([b for b in buried if b in prefer], buried, [b for s in stacks for b in s]):
        for box in sorted(pool, key=lambda b: (b in used, float(rng.random()))):
            targets = [t for t in tops if room[t] != room[box]]
            if not targets:
                continue
            far = _far(world, world.box_place(box), targets, {t: world.box_place(t) for t in targets})
            for under in sorted(far, key=lambda b: (b in used, float(rng.random()))):
                goal = (("on", box, under),)
                if goal_key(goal) not in taken:
                    return Task(f"t{number}-stack-{box}-on-{under}", goal, _frequency(rng))
    return None


def navigation_task(world: World, number: int, dock: str, rng: np.random.Generator,
                    taken: AbstractSet[GoalKey] = frozenset()) -> Task:
    """Go from the dock to the centre (or a place) of a far room (a goal not ``taken``)."""
    rooms = world.rooms()
    targets = {}
    for r, places in rooms.items():
        if r != world.places[dock].room:
            centres = [p for p in places if world.places[p].kind == "room-centre"]
            place = (centres or places)[0]
            if goal_key((("robot-at", place),)) not in taken:
                targets[r] = place
    if not targets:
        targets = {p: p for p in world.places if p != dock}
    room = _pick(_far(world, dock, sorted(targets), targets), rng)
    return Task(f"t{number}-goto-{targets[room]}", (("robot-at", targets[room]),), _frequency(rng))


def paper_tasks(world: World, dock: str, manipulation: int, navigation: bool, first_number: int,
                rng: np.random.Generator, taken: AbstractSet[GoalKey], prefer: AbstractSet[str] = frozenset()
                ) -> list[Task]:
    """``manipulation`` stacking tasks, then a navigation task if asked, numbered from ``first_number``."""
    tasks: list[Task] = []
    seen = set(taken)
    for _ in range(manipulation):
        task = manipulation_task(world, first_number + len(tasks), rng, seen, prefer)
        if task is not None:
            tasks.append(task)
            seen.add(task.key)
    if navigation:
        tasks.append(navigation_task(world, first_number + len(tasks), dock, rng, seen))
    return tasks
