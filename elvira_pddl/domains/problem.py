"""The engine-neutral planning problem: one task over one set of locations (a level of the AH-graph).

Every engine (unified-planning, the fast SAS+ engine, a PDDL export) starts from a ``PlanningProblem``. All names
in it are PDDL object names; ``names.py`` and ``compile.py`` keep the mapping back to world ids.

Goal atoms are tuples: ``("on", b, under)``, ``("box-at", b, loc)``, ``("robot-at", loc)``, ``("on-floor", b)``,
``("clear", b)``, ``("holding", b)``, ``("hand-empty",)``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from elvira_pddl.atoms import ACTION_SIGNATURES, GOAL_SIGNATURES, MANIPULATION_COST, Action, Atom

__all__ = ["ACTION_SIGNATURES", "GOAL_SIGNATURES", "MANIPULATION_COST", "Action", "Atom", "PlanningProblem"]


@dataclass(frozen=True)
class PlanningProblem:
    """A box-stacking and navigation task, ready for any engine.

    ``edges`` are undirected ``(a, b, cost)`` with integer cost (centimetres); ``on_floor`` maps each bottom box to
    its location and ``on`` each stacked box to the box under it; a box in ``holding`` is in the robot's hand.
    """

    name: str
    locations: tuple[str, ...]
    edges: tuple[tuple[str, str, int], ...]
    boxes: tuple[str, ...]
    robot: str
    on_floor: tuple[tuple[str, str], ...]
    on: tuple[tuple[str, str], ...]
    goal: tuple[Atom, ...]
    holding: str | None = None
    use_costs: bool = True
    #: Locations where manipulation may happen (None: everywhere). A hint engines may use to ground fewer
    #: actions: a plan found without it is just as valid.
    sites: tuple[str, ...] | None = None
    #: Box pairs ``(box, under)`` for which stacking or unstacking may be needed (None: every pair). A hint like
    #: ``sites``: an engine that grounds ``stack``/``unstack`` only for these pairs keeps every solvable task
    #: solvable at the same optimal cost (``compile.stacking_pairs``); a plan found without it is just as valid.
    stack_pairs: tuple[tuple[str, str], ...] | None = None
    _key: tuple | None = field(default=None, init=False, repr=False, compare=False, hash=False)

    def key(self) -> tuple:
        """A hashable identity of the problem's content (for caches)."""
        if self._key is None:
            k = (
                tuple(sorted(self.locations)),
                tuple(sorted((min(a, b), max(a, b), c) for a, b, c in self.edges)),
                tuple(sorted(self.boxes)),
                self.robot,
                tuple(sorted(self.on_floor)),
                tuple(sorted(self.on)),
                tuple(sorted(self.goal)),
                self.holding,
                self.use_costs,
                None if self.sites is None else tuple(sorted(self.sites)),
                None if self.stack_pairs is None else tuple(sorted(self.stack_pairs)),
            )
            object.__setattr__(self, "_key", k)
        return self._key  # type: ignore[return-value]

    @property
    def manipulation_cost(self) -> int:
        """The cost of one pick-up, put-down, stack or unstack under the problem's metric."""
        return MANIPULATION_COST if self.use_costs else 1

    def ground_action_count(self) -> int:
        """How many ground actions the task has (moves both ways, and manipulation at every location)."""
        n_loc = len(self.locations) if self.sites is None else len(self.sites)
        n_box = len(self.boxes)
        n_pairs = n_box * max(0, n_box - 1) if self.stack_pairs is None else len(self.stack_pairs)
        return 2 * len(self.edges) + 2 * n_box * n_loc + 2 * n_pairs * n_loc

    def box_location(self) -> dict[str, str]:
        """Box -> the location of its stack (held boxes are left out)."""
        below = dict(self.on)
        floor = dict(self.on_floor)
        result = {}
        for box in self.boxes:
            current, seen = box, {box}
            while current in below:
                current = below[current]
                if current in seen:  # a cycle of ``on`` (malformed): the box has no location
                    break
                seen.add(current)
            else:
                if current in floor:
                    result[box] = floor[current]
        return result

    def clear_boxes(self) -> set[str]:
        """Boxes with nothing on them and not in the hand."""
        covered = {under for _, under in self.on}
        return {b for b in self.boxes if b not in covered and b != self.holding}

    def init_atoms(self) -> Iterator[Atom]:
        """The fluent atoms of the initial state (static ``connected`` facts excluded)."""
        yield ("robot-at", self.robot)
        for box, loc in self.box_location().items():
            yield ("box-at", box, loc)
        for box, _ in self.on_floor:
            yield ("on-floor", box)
        for box, under in self.on:
            yield ("on", box, under)
        for box in sorted(self.clear_boxes()):
            yield ("clear", box)
        if self.holding is None:
            yield ("hand-empty",)
        else:
            yield ("holding", self.holding)
