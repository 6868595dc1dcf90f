"""From ground actions to a ``SasTask``: simple mutex groups become multi-valued variables, the rest binary.

A group is the facts of one predicate that differ only in one argument (``(atlocation robot ?l)`` for each
``?l``). It becomes one variable when, in the initial state and after every action, at most one of its facts
holds, as the actions show directly: an action that adds a fact of the group requires and deletes another one
(or adds and deletes none), an action that only deletes requires what it deletes, and no action or goal asks for
a fact of the group to be false. Everything else is a binary variable. Variables the goal cannot depend on
(Fast Downward's causal-graph relevance) and the actions that touch only them are left out.
"""

from __future__ import annotations

from dataclasses import dataclass

from elvira_pddl.pddl.ground import Fact, GroundAction, Grounding
from elvira_pddl.planner.sastask import SasOperator, SasTask


@dataclass
class SasEncoding:
    """The task and, for each fluent fact, its (variable, value)."""

    task: SasTask
    fact_value: dict[Fact, tuple[int, int]]


def _effects(act: GroundAction, reachable: set[Fact]) -> tuple[set[Fact], set[Fact]]:
    """(adds, deletes) that can change something: add wins over delete; unreachable deletes dropped."""
    add = set(act.add)
    delete = {f for f in act.delete if f in reachable and f not in add}
    pre = set(act.pre_pos)
    neg = set(act.pre_neg)
    return {f for f in add if f not in pre}, {f for f in delete if f not in neg}


def _groups(grounding: Grounding, effects: list[tuple[set[Fact], set[Fact]]]) -> list[list[Fact]]:
    """Disjoint mutex groups (see the module docstring), the largest kind per predicate first."""
    by_pred: dict[str, list[Fact]] = {}
    for fact in grounding.reachable:
        by_pred.setdefault(fact[0], []).append(fact)
    negated = {f[0] for act in grounding.actions for f in act.pre_neg} | {f[0] for f in grounding.goal_neg}
    touching: dict[str, list[int]] = {}
    for i, (add, delete) in enumerate(effects):
        for pred in {f[0] for f in add} | {f[0] for f in delete}:
            touching.setdefault(pred, []).append(i)
    chosen: list[list[Fact]] = []
    for pred in sorted(by_pred):
        if pred in negated:
            continue
        facts = by_pred[pred]
        arity = len(facts[0][1])
        options = []
        for k in range(arity):
            groups: dict[tuple[str, ...], list[Fact]] = {}
            for f in facts:
                groups.setdefault(f[1][:k] + f[1][k + 1:], []).append(f)
            if len(groups) < len(facts):
                options.append((len(groups), k, groups))
        for _, k, groups in sorted(options, key=lambda o: o[0]):
            if _valid(pred, k, grounding, effects, touching.get(pred, [])):
                chosen.extend(sorted(g) for g in groups.values())
                break
    return chosen


def _valid(pred: str, k: int, grounding: Grounding, effects: list[tuple[set[Fact], set[Fact]]],
           touching: list[int]) -> bool:
    counts: dict[tuple[str, ...], int] = {}
    for f in grounding.init:
        if f[0] == pred:
            g = f[1][:k] + f[1][k + 1:]
            counts[g] = counts.get(g, 0) + 1
            if counts[g] > 1:
                return False
    for i in touching:
        add, delete = effects[i]
        touched: dict[tuple[str, ...], tuple[list[Fact], list[Fact]]] = {}
        for f in add:
            if f[0] == pred:
                touched.setdefault(f[1][:k] + f[1][k + 1:], ([], []))[0].append(f)
        for f in delete:
            if f[0] == pred:
                touched.setdefault(f[1][:k] + f[1][k + 1:], ([], []))[1].append(f)
        pre = grounding.actions[i].pre_pos
        for adds, dels in touched.values():
            if len(adds) > 1 or not any(d in pre for d in dels):
                return False
    return True


def encode(grounding: Grounding, *, relevance: bool = True) -> SasEncoding:
    """The SAS+ task of a grounding (call only when ``grounding.goal_possible``)."""
    grounding.actions.sort(key=lambda a: (a.schema, a.args))  # the task (and so the plan) independent of hashing
    effects = [_effects(a, grounding.reachable) for a in grounding.actions]
    groups = _groups(grounding, effects)
    fact_value: dict[Fact, tuple[int, int]] = {}
    variables: list[tuple[str, ...]] = []
    names: list[str] = []
    initial: list[int] = []
    none_value: dict[int, int] = {}
    for group in groups:
        var = len(variables)
        values = [_atom_name(f) for f in group]
        true = [i for i, f in enumerate(group) if f in grounding.init]
        for i, f in enumerate(group):
            fact_value[f] = (var, i)
        none_value[var] = len(values)
        values.append("<none of those>")
        variables.append(tuple(values))
        names.append(f"var{var}")
        initial.append(true[0] if true else none_value[var])
    for f in sorted(grounding.reachable):
        if f in fact_value:
            continue
        var = len(variables)
        fact_value[f] = (var, 1)
        none_value[var] = 0
        variables.append((f"NegatedAtom {_atom_name(f)[5:]}", _atom_name(f)))
        names.append(f"var{var}")
        initial.append(1 if f in grounding.init else 0)
    operators: list[tuple[str, dict[int, int], dict[int, int]]] = []
    for act, (add, delete) in zip(grounding.actions, effects):
        pre: dict[int, int] = {}
        for f in act.pre_pos:
            var, val = fact_value[f]
            pre[var] = val
        for f in act.pre_neg:
            if f in fact_value:  # a fact never reachable is always false
                pre[fact_value[f][0]] = 0
        post: dict[int, int] = {}
        for f in delete:
            var, _ = fact_value[f]
            post.setdefault(var, none_value[var])
        for f in add:
            var, val = fact_value[f]
            post[var] = val
        post = {v: x for v, x in post.items() if pre.get(v) != x}
        if post:
            operators.append((act.name, pre, post))
    goal: dict[int, int] = {}
    for f in grounding.goal_pos:
        var, val = fact_value[f]
        goal[var] = val
    for f in grounding.goal_neg:
        if f in fact_value:
            goal[fact_value[f][0]] = 0
    keep = _relevant(operators, goal, len(variables)) if relevance else set(range(len(variables)))
    renumber = {old: new for new, old in enumerate(sorted(keep))}
    sas_ops = []
    for name, pre, post in operators:
        effs = tuple((renumber[v], pre.get(v, -1), x) for v, x in sorted(post.items()) if v in keep)
        if not effs:
            continue
        prevail = tuple((renumber[v], x) for v, x in sorted(pre.items()) if v in keep and v not in post)
        sas_ops.append(SasOperator(name, prevail, effs))
    task = SasTask(
        variables=tuple(variables[v] for v in sorted(keep)),
        initial=tuple(initial[v] for v in sorted(keep)),
        goal=tuple((renumber[v], x) for v, x in sorted(goal.items())),
        operators=tuple(sas_ops),
        use_costs=False,
        variable_names=tuple(f"var{renumber[v]}" for v in sorted(keep)),
    )
    kept = {f: (renumber[v], x) for f, (v, x) in fact_value.items() if v in keep}
    return SasEncoding(task, kept)


def _relevant(operators: list[tuple[str, dict[int, int], dict[int, int]]], goal: dict[int, int],
              n: int) -> set[int]:
    """Variables in the goal, and those that preconditions of actions changing a relevant variable mention."""
    affects: dict[int, set[int]] = {}
    for _, pre, post in operators:
        for v in post:
            affects.setdefault(v, set()).update(pre)
            affects[v].update(post)
    relevant = set(goal)
    frontier = list(goal)
    while frontier:
        v = frontier.pop()
        for u in affects.get(v, ()):
            if u not in relevant:
                relevant.add(u)
                frontier.append(u)
    return relevant


def _atom_name(fact: Fact) -> str:
    return f"Atom {fact[0]}({', '.join(fact[1])})"
