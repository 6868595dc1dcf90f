"""The boxnav domain's semantics in plain Python: apply a plan to a problem's state, check the goal.

This is a fast in-process check used on hot paths (HPWA refinement, the GA); every plan that is reported as
solved is, in addition, validated with unified-planning's validator (``validate.py``).

Plan improvement applies runs of steps many times over (``run_steps``, ``record_steps``, ``applicable_steps``);
those run in the optional compiled twin of ``apply_step`` (``elvira_pddl._steps``, the same checks and set
operations on the same sets of atoms) when it is built, else here.
"""

from __future__ import annotations

from collections.abc import Container, Sequence
from dataclasses import dataclass
from types import ModuleType

from elvira_pddl.domains.problem import Action, Atom, PlanningProblem

_compiled: ModuleType | None
try:
    from elvira_pddl import _steps as _compiled  # type: ignore[attr-defined, no-redef]
except ImportError:  # not built (no C compiler at install time): the Python loops below
    _compiled = None


class InvalidPlan(Exception):
    """A step of the plan is not applicable, or the goal does not hold at the end."""


@dataclass
class State:
    """The fluent part of a boxnav state as a set of atoms."""

    atoms: set[Atom]

    @classmethod
    def initial(cls, problem: PlanningProblem) -> State:
        return cls(set(problem.init_atoms()))

    def holds(self, atom: Atom) -> bool:
        return atom in self.atoms


def _unmet(action: Action, atom: Atom) -> InvalidPlan:
    return InvalidPlan(f"{'(' + ' '.join(action) + ')'}: precondition {'(' + ' '.join(atom) + ')'} false")


def _check(s: set[Atom], action: Action, atoms: tuple[Atom, ...]) -> None:
    for atom in atoms:
        if atom not in s:
            raise _unmet(action, atom)


def apply_step(problem_edges: Container[tuple[str, str]], s: set[Atom], action: Action) -> None:
    """Apply ``action`` to the atoms ``s`` in place; ``InvalidPlan`` (with ``s`` unchanged) when it is not
    applicable. ``problem_edges`` holds both directions of every edge."""
    if _compiled is not None and type(action) is tuple and type(s) is set and _compiled.apply(s, action, problem_edges):
        return  # applied; when it does not apply, the Python below says why
    name, arity = action[0], len(action) - 1
    if name == "move" and arity == 2:
        a, b = action[1], action[2]
        here = ("robot-at", a)
        if here not in s:
            raise _unmet(action, here)
        if (a, b) not in problem_edges:
            raise InvalidPlan(f"(move {a} {b}): {a} and {b} are not connected")
        s.discard(here)
        s.add(("robot-at", b))
    elif name == "pick-up" and arity == 2:
        b, loc = action[1], action[2]
        taken: tuple[Atom, ...] = (("box-at", b, loc), ("on-floor", b), ("clear", b), ("hand-empty",))
        _check(s, action, (("robot-at", loc),) + taken)
        s.difference_update(taken)
        s.add(("holding", b))
    elif name == "put-down" and arity == 2:
        b, loc = action[1], action[2]
        _check(s, action, (("robot-at", loc), ("holding", b)))
        s.discard(("holding", b))
        s.update((("box-at", b, loc), ("on-floor", b), ("clear", b), ("hand-empty",)))
    elif name == "stack" and arity == 3:
        b, u, loc = action[1], action[2], action[3]
        _check(s, action, (("robot-at", loc), ("holding", b), ("clear", u), ("box-at", u, loc)))
        s.difference_update((("holding", b), ("clear", u)))
        s.update((("on", b, u), ("box-at", b, loc), ("clear", b), ("hand-empty",)))
    elif name == "unstack" and arity == 3:
        b, u, loc = action[1], action[2], action[3]
        _check(s, action, (("robot-at", loc), ("on", b, u), ("clear", b), ("hand-empty",), ("box-at", b, loc)))
        s.difference_update((("on", b, u), ("box-at", b, loc), ("clear", b), ("hand-empty",)))
        s.update((("holding", b), ("clear", u)))
    else:
        raise InvalidPlan(f"unknown action {action!r}")


def drive(atoms: set[Atom], here: str, place: str) -> str:
    """The robot taken from ``here`` to ``place`` in ``atoms``, the moves between left out (plan improvement's
    shortcut where a route's moves are known to be applicable); returns ``place``."""
    if place != here:
        atoms.discard(("robot-at", here))
        atoms.add(("robot-at", place))
    return place


def run_steps(edges: Container[tuple[str, str]], atoms: set[Atom], here: str, steps: Sequence[Action]
              ) -> str | None:
    """Each of ``steps`` applied to ``atoms`` in place, the robot first driven to the step's place (its last
    argument, ``drive``) from ``here``: the robot's place after the last step, or None when a step does not apply
    (``atoms`` then holds the state before it). ``edges``: as ``apply_step``'s."""
    if _compiled is not None:
        return _compiled.run(atoms, here, steps, edges)  # type: ignore[no-any-return]
    for step in steps:
        here = drive(atoms, here, step[-1])
        try:
            apply_step(edges, atoms, step)
        except InvalidPlan:
            return None
    return here


def record_steps(edges: Container[tuple[str, str]], atoms: set[Atom], here: str, steps: Sequence[Action]
                 ) -> tuple[list[tuple[set[Atom], str]], list[bool]]:
    """As ``run_steps`` (``atoms`` changed in place), the state after each step recorded: a copy of the atoms
    with the robot's place, and whether the hand is empty; ``InvalidPlan`` when a step does not apply."""
    if _compiled is not None:
        recorded = _compiled.prefixes(atoms, here, steps, edges)
        if isinstance(recorded, int):
            raise InvalidPlan(f"{'(' + ' '.join(steps[recorded]) + ')'}: not applicable where the robot is driven")
        return recorded  # type: ignore[no-any-return]
    states: list[tuple[set[Atom], str]] = []
    empty: list[bool] = []
    for step in steps:
        here = drive(atoms, here, step[-1])
        apply_step(edges, atoms, step)
        states.append((set(atoms), here))
        empty.append(("hand-empty",) in atoms)
    return states, empty


def applicable_steps(edges: Container[tuple[str, str]], atoms: set[Atom], here: str, steps: Sequence[Action]
                     ) -> tuple[list[Action], str]:
    """The steps of ``steps`` that apply in turn to ``atoms`` (changed in place) from ``here``, and the robot's
    place after them: each manipulation is driven to (``drive``) and, when it does not apply, left out; moves
    are kept and not applied (a plan's moves stay applicable when only manipulations are dropped)."""
    if _compiled is not None:
        return _compiled.scan(atoms, here, steps, edges)  # type: ignore[no-any-return]
    kept: list[Action] = []
    for step in steps:
        if step[0] != "move":
            here = drive(atoms, here, step[-1])
            try:
                apply_step(edges, atoms, step)
            except InvalidPlan:
                continue
        kept.append(step)
    return kept, here


def steps_cost(plan: Sequence[Action], costs: dict[tuple[str, str], int], manipulation: int) -> int:
    """The cost of ``plan``: ``costs[(a, b)]`` for each move, ``manipulation`` for every other step."""
    if _compiled is not None:
        return _compiled.cost(plan, costs, manipulation)  # type: ignore[no-any-return]
    return sum(costs[(s[1], s[2])] if s[0] == "move" else manipulation for s in plan)


def simulate(problem: PlanningProblem, plan: list[Action], check_goal: bool = True) -> State:
    """Apply ``plan`` from the problem's initial state; raise ``InvalidPlan`` on the first failing step."""
    edges = {(a, b) for a, b, _ in problem.edges} | {(b, a) for a, b, _ in problem.edges}
    state = State.initial(problem)
    objects = set(problem.locations) | set(problem.boxes)
    for action in plan:
        unknown = [x for x in action[1:] if x not in objects]
        if unknown:
            raise InvalidPlan(f"{'(' + ' '.join(action) + ')'}: unknown object {unknown[0]}")
        apply_step(edges, state.atoms, action)
    if check_goal:
        missing = [a for a in problem.goal if a not in state.atoms]
        if missing:
            raise InvalidPlan(f"goal {'(' + ' '.join(missing[0]) + ')'} does not hold at the end of the plan")
    return state


def plan_cost(problem: PlanningProblem, plan: list[Action]) -> int:
    """The plan's cost under the problem's metric (edge costs for moves, ``MANIPULATION_COST`` otherwise)."""
    from elvira_pddl.domains.problem import MANIPULATION_COST

    costs = {(a, b): c for a, b, c in problem.edges} | {(b, a): c for a, b, c in problem.edges}
    total = 0
    for action in plan:
        total += costs[(action[1], action[2])] if action[0] == "move" else MANIPULATION_COST
    return total
