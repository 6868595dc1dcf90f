"""Ground a typed STRIPS problem into ground actions by relaxed reachability (a small semi-naive Datalog).

Only objects in ``scope`` take part (every object when it is None); an ``image`` map may collapse objects onto
representatives first (an abstraction: a location stands for its room), in which case facts and actions are
mapped with them. Static predicates (no action changes them) are evaluated here and never become
variables; an action instance exists only if its positive preconditions are reachable from the initial state
when deletes are ignored. ``sas.py`` turns the result into a ``SasTask``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from itertools import product
from operator import itemgetter
from typing import NamedTuple

from elvira_pddl.pddl.syntax import EQUALITY, ActionSchema, Atom, Domain, Problem

Fact = tuple[str, tuple[str, ...]]


class GroundAction(NamedTuple):
    """One reachable action instance: its name and arguments, and its fluent conditions and effects."""

    schema: str
    args: tuple[str, ...]
    pre_pos: tuple[Fact, ...]
    pre_neg: tuple[Fact, ...]
    add: tuple[Fact, ...]
    delete: tuple[Fact, ...]

    @property
    def name(self) -> str:
        """``"schema arg ..."``: the plan line without its parentheses."""
        return " ".join((self.schema, *self.args))


@dataclass
class Grounding:
    """Reachable actions, reachable fluent facts, the initial fluent facts and the goal (fluent part).

    ``goal_possible`` is False when a goal fact is a false static fact or is unreachable even with deletes
    ignored: the (scoped) problem then has no plan.
    """

    actions: list[GroundAction]
    reachable: set[Fact]
    init: set[Fact]
    goal_pos: list[Fact]
    goal_neg: list[Fact]
    goal_possible: bool
    objects: int


@dataclass
class GroundingCache:
    """What stays the same between groundings of one domain: type closure, fluent predicates, join orders.

    Pass one to ``ground`` when grounding many subproblems of the same problem (HPWA's calls).
    """

    supertypes: dict[str, tuple[str, ...]]
    fluents: frozenset[str]
    orders: dict[object, list] = field(default_factory=dict)

    @classmethod
    def of(cls, domain: Domain) -> GroundingCache:
        below = domain.subtypes()
        supertypes = {t: tuple(u for u, subs in below.items() if t in subs) for t in domain.types}
        return cls(supertypes, domain.fluent_predicates())


class _Facts:
    """Facts by predicate, with lazily built indexes on any set of argument positions."""

    def __init__(self) -> None:
        self.by_pred: dict[str, set[tuple[str, ...]]] = {}
        self.indexes: dict[tuple[str, tuple[int, ...]], dict[tuple[str, ...], list[tuple[str, ...]]]] = {}

    def add(self, pred: str, args: tuple[str, ...]) -> bool:
        facts = self.by_pred.setdefault(pred, set())
        if args in facts:
            return False
        facts.add(args)
        for (p, positions), index in self.indexes.items():
            if p == pred:
                index.setdefault(tuple(args[i] for i in positions), []).append(args)
        return True

    def index(self, pred: str, positions: tuple[int, ...]) -> dict[tuple[str, ...], list[tuple[str, ...]]]:
        key = (pred, positions)
        index = self.indexes.get(key)
        if index is None:
            index = {}
            for args in self.by_pred.get(pred, ()):
                index.setdefault(tuple(args[i] for i in positions), []).append(args)
            self.indexes[key] = index
        return index


# an argument: a parameter index (>= 0) or a constant object name
_Arg = int | str
_Getter = Callable[[tuple], tuple]
#: one join step: predicate, bound positions, (position, parameter) pairs it binds, key of a binding
_Step = tuple[str, tuple[int, ...], tuple[tuple[int, int], ...], _Getter]


def _getter(args: tuple[_Arg, ...]) -> _Getter:
    """A function from a binding (one value per parameter) to the atom's arguments."""
    if all(isinstance(a, int) for a in args):
        if not args:
            return lambda b: ()
        if len(args) == 1:
            i = int(args[0])
            return lambda b: (b[i],)
        return itemgetter(*args)  # type: ignore[return-value]
    return lambda b: tuple(a if isinstance(a, str) else b[a] for a in args)  # type: ignore[index]


@dataclass
class _Schema:
    """An action schema compiled to parameter indexes."""

    action: ActionSchema
    domains: list[list[str]]
    domain_sets: list[frozenset[str]]
    static_pos: list[tuple[str, tuple[_Arg, ...]]]
    static_neg: list[tuple[str, tuple[_Arg, ...]]]
    equal: list[tuple[_Arg, _Arg]]
    unequal: list[tuple[_Arg, _Arg]]
    fluent_pos: list[tuple[str, tuple[_Arg, ...]]]
    fluent_neg: list[tuple[str, tuple[_Arg, ...]]]
    add: list[tuple[str, tuple[_Arg, ...]]]
    delete: list[tuple[str, tuple[_Arg, ...]]]
    compiled: tuple[list[tuple[str, _Getter]], ...] = ()

    def compile_getters(self) -> None:
        self.compiled = tuple([(p, _getter(a)) for p, a in atoms] for atoms in (
            self.fluent_pos, self.fluent_neg, self.add, self.delete, self.static_neg))


def _compile(action: ActionSchema, fluents: frozenset[str], objects_of: Mapping[str, list[str]]) -> _Schema:
    index = {v: i for i, (v, _) in enumerate(action.parameters)}

    def args(atom: Atom) -> tuple[_Arg, ...]:
        return tuple(index[a] if a.startswith("?") else a for a in atom[1])

    domains = [list(objects_of.get(t, ())) for _, t in action.parameters]
    s = _Schema(action, domains, [frozenset(d) for d in domains], [], [], [], [], [], [], [], [])
    for atom in action.pre_pos:
        if atom[0] == EQUALITY:
            a, b = args(atom)
            s.equal.append((a, b))
        else:
            (s.fluent_pos if atom[0] in fluents else s.static_pos).append((atom[0], args(atom)))
    for atom in action.pre_neg:
        if atom[0] == EQUALITY:
            a, b = args(atom)
            s.unequal.append((a, b))
        else:
            (s.fluent_neg if atom[0] in fluents else s.static_neg).append((atom[0], args(atom)))
    s.add = [(p, args((p, a))) for p, a in action.add]
    s.delete = [(p, args((p, a))) for p, a in action.delete]
    s.compile_getters()
    return s


def _value(arg: _Arg, binding: tuple[str | None, ...]) -> str:
    return arg if isinstance(arg, str) else binding[arg]  # type: ignore[return-value]


class _Grounder:
    def __init__(self, schemas: list[_Schema], facts: _Facts, static: _Facts,
                 orders: dict[object, list[_Step]]) -> None:
        self.schemas = schemas
        self.facts = facts  # static facts and the fluent facts reached so far
        self.static = static
        self.orders = orders

    def _order(self, atoms: list[tuple[str, tuple[_Arg, ...]]], bound: set[int]) -> list[_Step]:
        """The join steps for ``atoms`` given the bound parameters: smallest expected fan-out first."""
        todo = list(atoms)
        bound = set(bound)
        steps = []
        while todo:
            best = min(range(len(todo)), key=lambda k: self._fanout(todo[k], bound))
            pred, args = todo.pop(best)
            fixed = tuple(k for k, a in enumerate(args) if isinstance(a, str) or a in bound)
            free = tuple((k, a) for k, a in enumerate(args) if not (isinstance(a, str) or a in bound))
            steps.append((pred, fixed, free, _getter(tuple(args[k] for k in fixed))))
            bound.update(a for _, a in free)  # type: ignore[misc]
        return steps

    def join(self, schema: _Schema, atoms: list[tuple[str, tuple[_Arg, ...]]],
             bindings: list[tuple[str | None, ...]], key: object) -> list[tuple[str | None, ...]]:
        """Extend ``bindings`` through ``atoms`` (in an order cached under ``key``), then by type over the rest."""
        if not bindings:
            return []
        steps = self.orders.get(key)
        if steps is None:
            steps = self._order(atoms, {i for i, v in enumerate(bindings[0]) if v is not None})
            self.orders[key] = steps
        sets = schema.domain_sets
        for pred, fixed, free, key_of in steps:
            if not bindings:
                break
            index = self.facts.index(pred, fixed)
            out: list[tuple[str | None, ...]] = []
            for b in bindings:
                for fact in index.get(key_of(b), ()):
                    nb = list(b)
                    ok = True
                    for k, pi in free:
                        obj = fact[k]
                        if nb[pi] is None:
                            if obj not in sets[pi]:
                                ok = False
                                break
                            nb[pi] = obj
                        elif nb[pi] != obj:  # the same variable twice in the atom
                            ok = False
                            break
                    if ok:
                        out.append(tuple(nb))
            bindings = out
        if not bindings:
            return []
        unbound = [i for i, v in enumerate(bindings[0]) if v is None]
        if unbound:
            full = []
            for b in bindings:
                for values in product(*(schema.domains[i] for i in unbound)):
                    nb = list(b)
                    for i, v in zip(unbound, values):
                        nb[i] = v
                    full.append(tuple(nb))
            bindings = full
        return bindings

    def _fanout(self, atom: tuple[str, tuple[_Arg, ...]], bound: set[int]) -> float:
        """Expected matches of ``atom`` per binding, given the bound parameters (smallest joins first)."""
        pred, args = atom
        n = len(self.facts.by_pred.get(pred, ()))
        fixed = tuple(k for k, a in enumerate(args) if isinstance(a, str) or a in bound)
        if not fixed:
            return float(n)
        if len(fixed) == len(args):
            return 0.0
        return n / max(1, len(self.facts.index(pred, fixed)))

    def accept(self, schema: _Schema, binding: tuple[str | None, ...]) -> bool:
        """Static negative preconditions and (in)equalities hold (parameters already have the right types)."""
        for a, b in schema.equal:
            if _value(a, binding) != _value(b, binding):
                return False
        for a, b in schema.unequal:
            if _value(a, binding) == _value(b, binding):
                return False
        for pred, get in schema.compiled[4]:
            if get(binding) in self.static.by_pred.get(pred, ()):
                return False
        return True


def _instantiate(schema: _Schema, b: tuple[str | None, ...]) -> GroundAction:
    pos, neg, add, delete, _ = schema.compiled
    return GroundAction(schema.action.name, b,  # type: ignore[arg-type]
                        tuple([(p, g(b)) for p, g in pos]), tuple([(p, g(b)) for p, g in neg]),
                        tuple([(p, g(b)) for p, g in add]), tuple([(p, g(b)) for p, g in delete]))


def ground(domain: Domain, problem: Problem, scope: Iterable[str] | None = None,
           image: Mapping[str, str] | None = None, cache: GroundingCache | None = None) -> Grounding:
    """The reachable ground actions of ``problem`` restricted to ``scope``, objects mapped through ``image``.

    Join orders found for one grounding are reused through ``cache`` (they depend on the problem's facts only
    through estimates, so any order found is correct).
    """
    cache = cache or GroundingCache.of(domain)
    keep = set(problem.objects) if scope is None else set(scope) | set(domain.constants)
    img = image or {}

    def mapped(args: tuple[str, ...]) -> tuple[str, ...] | None:
        for a in args:
            if a not in keep:
                return None
        return tuple(img.get(a, a) for a in args) if img else args

    typed: dict[str, list[str]] = {}
    seen: set[tuple[str, str]] = set()
    supertypes = cache.supertypes
    objects = problem.objects
    for obj in (problem.objects if scope is None else [o for o in keep if o in objects]):
        rep = img.get(obj, obj)
        for t in supertypes[objects[obj]]:
            if (t, rep) not in seen:
                seen.add((t, rep))
                typed.setdefault(t, []).append(rep)
    if scope is not None:  # in declaration order, whatever the order of the scope
        order = {o: k for k, o in enumerate(problem.objects)}
        for values in typed.values():
            values.sort(key=lambda o: order.get(o, -1))
    fluents = cache.fluents
    static, facts = _Facts(), _Facts()
    init: set[Fact] = set()
    for pred, args in problem.init:
        m = mapped(args)
        if m is None:
            continue
        if pred in fluents:
            init.add((pred, m))
        else:
            static.add(pred, m)
            facts.add(pred, m)
    schemas = [_compile(a, fluents, typed) for a in domain.actions]
    grounder = _Grounder(schemas, facts, static, cache.orders)
    actions: dict[tuple[str, tuple[str | None, ...]], GroundAction] = {}
    delta: dict[str, set[tuple[str, ...]]] = {}
    for pred, args in init:
        if facts.add(pred, args):
            delta.setdefault(pred, set()).add(args)

    def emit(schema: _Schema, bindings: list[tuple[str | None, ...]], new: dict[str, set[tuple[str, ...]]]) -> None:
        name = schema.action.name
        for b in bindings:
            key = (name, b)
            if key in actions or not grounder.accept(schema, b):
                continue
            act = _instantiate(schema, b)
            actions[key] = act
            for pred, args in act.add:
                if args not in facts.by_pred.get(pred, ()):
                    new.setdefault(pred, set()).add(args)

    new: dict[str, set[tuple[str, ...]]] = {}
    empty: tuple[str | None, ...]
    for schema in schemas:  # actions without fluent preconditions: once
        if not schema.fluent_pos:
            empty = (None,) * len(schema.domains)
            emit(schema, grounder.join(schema, schema.static_pos, [empty], (schema.action.name, -1)), new)
    while delta:
        for schema in schemas:
            for j, (pred, atom_args) in enumerate(schema.fluent_pos):
                seeds = delta.get(pred)
                if not seeds:
                    continue
                empty = (None,) * len(schema.domains)
                starts: list[tuple[str | None, ...]] = []
                for fact in seeds:
                    nb: list[str | None] = list(empty)
                    ok = True
                    for k, a in enumerate(atom_args):
                        obj = fact[k]
                        if isinstance(a, str):
                            ok = a == obj
                        elif nb[a] is None:
                            ok = obj in schema.domain_sets[a]
                            nb[a] = obj
                        else:
                            ok = nb[a] == obj
                        if not ok:
                            break
                    if ok:
                        starts.append(tuple(nb))
                rest = schema.static_pos + schema.fluent_pos[:j] + schema.fluent_pos[j + 1:]
                emit(schema, grounder.join(schema, rest, starts, (schema.action.name, j)), new)
        delta = {}
        for pred, argset in new.items():
            for args in argset:
                if facts.add(pred, args):
                    delta.setdefault(pred, set()).add(args)
        new = {}
    reachable = {(p, a) for p in fluents for a in facts.by_pred.get(p, ())}
    goal_pos, goal_neg, possible = [], [], True
    for pred, args in problem.goal_pos:
        m = mapped(args)
        if m is None:
            possible = False
        elif pred == EQUALITY:
            possible = possible and m[0] == m[1]
        elif pred in fluents:
            goal_pos.append((pred, m))
            possible = possible and (pred, m) in reachable
        else:
            possible = possible and m in static.by_pred.get(pred, ())
    for pred, args in problem.goal_neg:
        m = mapped(args)
        if m is None:
            continue
        if pred == EQUALITY:
            possible = possible and m[0] != m[1]
        elif pred in fluents:
            goal_neg.append((pred, m))
        else:
            possible = possible and m not in static.by_pred.get(pred, ())
    n_objects = len({o for objs in typed.values() for o in objs})
    return Grounding(list(actions.values()), reachable, init, goal_pos, goal_neg, possible, n_objects)
