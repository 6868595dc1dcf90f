"""Drop ground actions that can never apply, by exploring each object's own facts apart (a projection).

Relaxed reachability lets an item be at every location and in every receptacle at once, so it grounds picking
an item out of a receptacle while standing anywhere (most of Taskography's ground actions, Fast Downward's
too). The facts that mention one object, taken alone, form a small abstraction of the task: every reachable
state projects onto a reachable state of it, so an action whose conditions on those facts hold in no reachable
projected state never applies and can go. An object whose projection grows past ``MAX_STATES`` is left alone.
"""

from __future__ import annotations

from collections.abc import Iterable

from elvira_pddl.pddl.ground import Fact, GroundAction, Grounding

MAX_FACTS = 60
MAX_STATES = 128


def _object_facts(grounding: Grounding, objects: set[str]) -> dict[str, list[Fact]]:
    facts: dict[str, list[Fact]] = {}
    for fact in grounding.reachable:
        for a in set(fact[1]):
            if a in objects:
                facts.setdefault(a, []).append(fact)
    return facts


def prune_unreachable(grounding: Grounding, objects: Iterable[str]) -> Grounding:
    """``grounding`` without the actions that no projection on one of ``objects`` allows."""
    candidates = set(objects)
    by_object = _object_facts(grounding, candidates)
    dead: set[int] = set()
    touching: dict[str, list[int]] = {}
    paired: set[str] = set()  # objects some action has two conditions on: the only ones a projection helps
    for k, act in enumerate(grounding.actions):
        conditions = act.pre_pos + act.pre_neg
        for a in set(act.args):
            if a in by_object:
                touching.setdefault(a, []).append(k)
                if a not in paired and sum(1 for f in conditions if a in f[1]) >= 2:
                    paired.add(a)
    for obj, facts in by_object.items():
        if len(facts) > MAX_FACTS or obj not in paired:
            continue
        bit = {f: 1 << i for i, f in enumerate(facts)}
        projected: dict[tuple[int, int, int, int], list[int]] = {}
        for k in touching.get(obj, ()):
            act = grounding.actions[k]
            masks = (_mask(act.pre_pos, bit), _mask(act.pre_neg, bit), _mask(act.add, bit), _mask(act.delete, bit))
            if any(masks):
                projected.setdefault(masks, []).append(k)
        start = _mask(grounding.init, bit)
        seen = {start}
        frontier = [start]
        used: set[tuple[int, int, int, int]] = set()
        ops = list(projected)
        while frontier and len(seen) <= MAX_STATES:
            nxt = []
            for s in frontier:
                for op in ops:
                    pre, neg, add, delete = op
                    if s & pre == pre and not s & neg:
                        used.add(op)
                        t = (s & ~delete) | add
                        if t not in seen:
                            seen.add(t)
                            nxt.append(t)
            frontier = nxt
        if frontier:  # gave up: too many projected states
            continue
        for op, ks in projected.items():
            if op not in used:
                dead.update(ks)
    if not dead:
        return grounding
    actions = [a for k, a in enumerate(grounding.actions) if k not in dead]
    return Grounding(actions, grounding.reachable, grounding.init, grounding.goal_pos, grounding.goal_neg,
                     grounding.goal_possible, grounding.objects)


def _mask(facts: Iterable[Fact], bit: dict[Fact, int]) -> int:
    m = 0
    for f in facts:
        b = bit.get(f)
        if b is not None:
            m |= b
    return m


__all__ = ["GroundAction", "prune_unreachable"]
