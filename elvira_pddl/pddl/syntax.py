"""Typed STRIPS PDDL as plain, immutable data: what ``reader.py`` returns and the grounder reads.

Names are lower-case (PDDL is case-insensitive); variables keep their ``?``. An atom is ``(predicate, args)``
with ``args`` a tuple of object names or variables. Supported: ``:strips``, ``:typing``,
``:negative-preconditions``, ``:equality`` (``(= ?x ?y)`` and its negation in preconditions), constants.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: the root of every type hierarchy
OBJECT = "object"
#: the equality predicate (never a fact: evaluated while grounding)
EQUALITY = "="

Atom = tuple[str, tuple[str, ...]]


@dataclass(frozen=True)
class ActionSchema:
    """A lifted action: typed parameters, positive and negative preconditions, add and delete effects."""

    name: str
    parameters: tuple[tuple[str, str], ...]
    pre_pos: tuple[Atom, ...]
    pre_neg: tuple[Atom, ...]
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]


@dataclass(frozen=True)
class Domain:
    """A typed STRIPS domain. ``types`` maps each type to its parent (``object`` to None)."""

    name: str
    requirements: tuple[str, ...]
    types: dict[str, str | None]
    constants: dict[str, str]
    predicates: dict[str, tuple[str, ...]]
    actions: tuple[ActionSchema, ...]
    source: str = ""

    def fluent_predicates(self) -> frozenset[str]:
        """Predicates some action adds or deletes; every other one is static."""
        return frozenset(p for a in self.actions for p, _ in a.add + a.delete)

    def subtypes(self) -> dict[str, frozenset[str]]:
        """Each type -> itself and every type below it."""
        below: dict[str, set[str]] = {t: {t} for t in self.types}
        for t in self.types:
            parent = self.types[t]
            seen = {t}
            while parent is not None and parent not in seen:
                below.setdefault(parent, {parent}).add(t)
                seen.add(parent)
                parent = self.types.get(parent)
        return {t: frozenset(s) for t, s in below.items()}


@dataclass(frozen=True)
class Problem:
    """A problem: typed objects (constants of the domain included), initial facts, a conjunctive goal."""

    name: str
    domain_name: str
    objects: dict[str, str]
    init: frozenset[Atom]
    goal_pos: tuple[Atom, ...]
    goal_neg: tuple[Atom, ...] = ()
    source: str = ""
    #: objects as declared in the problem file (without the domain's constants), in file order
    declared: tuple[str, ...] = field(default=())

    def objects_of(self, domain: Domain) -> dict[str, list[str]]:
        """Each type -> the objects of that type or a subtype, in declaration order."""
        below = domain.subtypes()
        result: dict[str, list[str]] = {t: [] for t in below}
        for obj, typ in self.objects.items():
            for t, subs in below.items():
                if typ in subs:
                    result[t].append(obj)
        return result
