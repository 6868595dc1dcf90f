"""Write a (pruned) problem back as PDDL text, for any other planner."""

from __future__ import annotations

from collections.abc import Iterable

from elvira_pddl.pddl.syntax import Atom, Domain, Problem


def _atom(atom: Atom) -> str:
    return "(" + " ".join((atom[0], *atom[1])) + ")"


def problem_text(problem: Problem, domain: Domain) -> str:
    """The problem in PDDL (objects grouped by type, facts sorted, the domain's constants left out)."""
    by_type: dict[str, list[str]] = {}
    for obj in problem.declared or tuple(problem.objects):
        if obj in problem.objects and obj not in domain.constants:
            by_type.setdefault(problem.objects[obj], []).append(obj)
    lines = [f"(define (problem {problem.name}) (:domain {problem.domain_name})", "  (:objects"]
    lines.extend(f"    {' '.join(objs)} - {typ}" for typ, objs in by_type.items())
    lines.append("  )")
    lines.append("  (:init")
    lines.extend(f"    {_atom(f)}" for f in sorted(problem.init))
    lines.append("  )")
    goals = [_atom(f) for f in problem.goal_pos] + [f"(not {_atom(f)})" for f in problem.goal_neg]
    lines.append("  (:goal (and")
    lines.extend(f"    {g}" for g in goals)
    lines.append("  ))")
    lines.append(")")
    return "\n".join(lines) + "\n"


def restrict(problem: Problem, keep: Iterable[str]) -> Problem:
    """``problem`` with only the objects in ``keep`` (and the facts over them); the goal must stay inside."""
    kept = set(keep)
    objects = {o: t for o, t in problem.objects.items() if o in kept}
    init = frozenset(f for f in problem.init if all(a in objects for a in f[1]))
    declared = tuple(o for o in problem.declared if o in objects)
    return Problem(problem.name, problem.domain_name, objects, init, problem.goal_pos, problem.goal_neg,
                   problem.source, declared)
