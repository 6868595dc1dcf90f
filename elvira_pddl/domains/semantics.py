"""The boxnav domain's semantics in plain Python: apply a plan to a problem's state, check the goal.

This is a fast in-process check used on hot paths (HPWA refinement, the GA); every plan that is reported as
solved is, in addition, validated with unified-planning's validator (``validate.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

from elvira_pddl.domains.problem import Action, Atom, PlanningProblem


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


def apply_step(problem_edges: set[tuple[str, str]], s: set[Atom], action: Action) -> None:
    """Apply ``action`` to the atoms ``s`` in place; ``InvalidPlan`` (with ``s`` unchanged) when it is not
    applicable. ``problem_edges`` holds both directions of every edge."""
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
