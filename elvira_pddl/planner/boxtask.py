"""The box domain's task built straight into the compiled search: the in-process engine's path.

``sas.sas_task`` builds a ``SasTask``, a Python object per operator (name, conditions, effects), which the
compiled search then reads back; for the small subproblems HPWA makes, building those objects cost more than the
search. Here the task goes to the C extension as numbers (``_search.box_task``: the map's moves as location
indices, the manipulation places, the movable boxes), which builds the same operators, in the same order, as
``sas._operators`` does: the compiled task is the one ``native.compiled(sas_task(problem))`` gives (tests
compare their arrays), so the search finds the same plans. A plan comes back as operator indices, which
``BoxTask.action`` turns into the action by the operators' order (moves, then per place and movable box:
pick-up, put-down, then stack and unstack on each other movable box), with no operator name to split.

The variables, the initial state and the goal are ``sas``'s (``sas.Numbering``, ``sas.task_numbers``); what
depends on the map alone is ``sas``'s map part, cached there. Compiled tasks are cached by map part, boxes,
component, movable boxes, sites and the impossible-goal flag.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from elvira_pddl.domains.problem import Action, PlanningProblem
from elvira_pddl.errors import BadInput
from elvira_pddl.planner import native
from elvira_pddl.planner.sas import (
    DeadlineReached,
    MapPart,
    Numbering,
    manipulation_places,
    map_part,
    task_numbers,
)


@dataclass(frozen=True, eq=False)
class BoxTask:
    """A compiled box-domain task and what turns its operator indices back into actions."""

    #: the compiled search task (``_search.Task``)
    compiled: object
    #: the map's locations and its move operators' (from, to, cost) location indices, flat (moves come first)
    locations: tuple[str, ...]
    moves: tuple[int, ...]
    #: the manipulation places and the movable boxes, in the operators' order
    places: tuple[str, ...]
    movable: tuple[str, ...]

    @property
    def operator_count(self) -> int:
        k = len(self.movable)
        return len(self.moves) // 3 + len(self.places) * 2 * k * k

    def action(self, index: int) -> Action:
        """The action of operator ``index`` (PDDL names, as the operator's name reads)."""
        n_moves = len(self.moves) // 3
        if index < n_moves:
            return ("move", self.locations[self.moves[3 * index]], self.locations[self.moves[3 * index + 1]])
        k = len(self.movable)
        place, rest = divmod(index - n_moves, 2 * k * k)
        box, slot = divmod(rest, 2 * k)
        loc, b = self.places[place], self.movable[box]
        if slot == 0:
            return ("pick-up", b, loc)
        if slot == 1:
            return ("put-down", b, loc)
        other, unstack = divmod(slot - 2, 2)
        u = self.movable[other if other < box else other + 1]
        return ("unstack" if unstack else "stack", b, u, loc)

    def plan(self, indices: tuple[int, ...]) -> list[Action]:
        """The actions of the operators ``indices``."""
        return [self.action(i) for i in indices]


@dataclass(frozen=True)
class Prepared:
    """A problem ready for search: its compiled task, initial state and goal."""

    task: BoxTask
    initial: tuple[int, ...]
    goal: tuple[tuple[int, int], ...]


_TASKS: dict[tuple, BoxTask] = {}
_TASKS_SIZE = 256
_NUMBERINGS: dict[tuple, Numbering] = {}
_NUMBERINGS_SIZE = 64


def clear_caches() -> None:
    """Forget the compiled tasks and numberings (benchmarks measuring first calls use this)."""
    _TASKS.clear()
    _NUMBERINGS.clear()


def _numbering(problem: PlanningProblem, deadline: float | None) -> tuple[Numbering, MapPart]:
    part = map_part(problem.locations, problem.edges, problem.use_costs, deadline)
    key = (part, problem.boxes)
    hit = _NUMBERINGS.get(key)
    if hit is None:
        boxes = problem.boxes
        if len(set(boxes)) != len(boxes):
            raise BadInput("duplicate location or box names")
        hit = Numbering(part.locations, boxes, part.loc_index, {b: i for i, b in enumerate(boxes)}, part.component)
        if len(_NUMBERINGS) >= _NUMBERINGS_SIZE:
            _NUMBERINGS.clear()
        _NUMBERINGS[key] = hit
    return hit, part


def prepare(problem: PlanningProblem, deadline: float | None = None) -> Prepared:
    """The compiled task, initial state and goal of ``problem``; ``BadInput`` for a malformed problem (as
    ``sas.sas_task``), ``DeadlineReached`` once ``time.perf_counter()`` passes ``deadline``."""
    numbering, part = _numbering(problem, deadline)
    numbers = task_numbers(problem, numbering)
    key = (part, problem.boxes, numbers.component, numbers.movable, numbers.sites, numbers.impossible)
    task = _TASKS.get(key)
    if task is None:
        task = _compile(numbering, part, numbers.component, numbers.movable, numbers.sites, numbers.impossible,
                        problem, deadline)
        if len(_TASKS) >= _TASKS_SIZE:
            _TASKS.clear()
        _TASKS[key] = task
    return Prepared(task, numbers.values, numbers.goal)


def _compile(numbering: Numbering, part: MapPart, component: int, movable: tuple[str, ...],
             sites: tuple[str, ...] | None, impossible: bool, problem: PlanningProblem,
             deadline: float | None) -> BoxTask:
    flat = part.moves_of(component)
    places = tuple(manipulation_places(numbering, component, sites))
    li, bi = numbering.loc_index, numbering.box_index
    timeout = -1.0
    if deadline is not None:
        timeout = deadline - time.perf_counter()
        if timeout <= 0:
            raise DeadlineReached
    try:
        compiled = native.box_task(len(numbering.locations), len(numbering.boxes), flat, [li[p] for p in places],
                                   [bi[b] for b in movable], problem.manipulation_cost, impossible,
                                   problem.use_costs, timeout)
    except TimeoutError:
        raise DeadlineReached from None
    except (ValueError, TypeError) as exc:
        raise BadInput(f"SAS+ task: {exc}") from None
    return BoxTask(compiled, numbering.locations, flat, places, movable)
