"""The box domain's vocabulary as plain tuples: goal atoms, ground actions and their signatures.

It sits at the bottom of the package so that tasks, histories and the cost model can speak of goals and actions
without depending on the planning layers. A goal atom is ``(predicate, args...)``, e.g. ``("on", "b3", "b1")``;
a ground action is ``(action, args...)``, e.g. ``("move", "p1", "p2")``.
"""

from __future__ import annotations

from collections.abc import Iterable

Atom = tuple[str, ...]
#: Ground action as (action name, argument names...), e.g. ``("move", "p1", "p2")``.
Action = tuple[str, ...]

#: predicate -> argument types ("box" or "location")
GOAL_SIGNATURES: dict[str, tuple[str, ...]] = {
    "on": ("box", "box"),
    "box-at": ("box", "location"),
    "robot-at": ("location",),
    "on-floor": ("box",),
    "clear": ("box",),
    "holding": ("box",),
    "hand-empty": (),
}

#: action -> parameter types, in PDDL parameter order
ACTION_SIGNATURES: dict[str, tuple[str, ...]] = {
    "move": ("location", "location"),
    "pick-up": ("box", "location"),
    "put-down": ("box", "location"),
    "stack": ("box", "box", "location"),
    "unstack": ("box", "box", "location"),
}

#: The goal predicates that say where a box must end (its first argument is the box placed).
PLACING_PREDICATES = frozenset({"on", "box-at", "on-floor", "holding"})


def placed_boxes(goal: Iterable[Atom]) -> frozenset[str]:
    """The boxes whose end position a goal prescribes: ``(on b1 b2)`` places b1 (b2 only has to be there),
    ``(box-at b l)``, ``(on-floor b)`` and ``(holding b)`` place b; ``(clear b)`` places no box."""
    return frozenset(atom[1] for atom in goal if atom[0] in PLACING_PREDICATES and len(atom) > 1)


#: Cost of a manipulation action when action costs are on (moves cost their length in centimetres).
MANIPULATION_COST = 1
