"""A fast reader for typed STRIPS PDDL domains and problems.

One regular expression splits the file into tokens, one loop nests them into lists, and the sections are read
from the lists: a 50 KB Taskography problem takes about 5 ms (the ``pddl`` package 330 ms, tarski 190 ms,
unified-planning 1.7 s; docs/taskography.md). Malformed input raises ``BadInput`` with a one-line
``file:line: message``; the line is worked out only then.

>>> domain = parse_domain("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x)"
...                       " :precondition (p ?x) :effect (not (p ?x))))")
>>> domain.actions[0].delete
(('p', ('?x',)),)
"""

from __future__ import annotations

import re
from pathlib import Path

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_text
from elvira_pddl.pddl.syntax import EQUALITY, OBJECT, ActionSchema, Atom, Domain, Problem

_TOKEN = re.compile(r";[^\n]*|[()]|[^\s();]+")
#: requirements whose constructs this reader handles (others are refused by name)
SUPPORTED_REQUIREMENTS = frozenset(
    {":strips", ":typing", ":negative-preconditions", ":equality"})


class _List(list):
    """A parenthesised list that remembers the index of its opening token (for error lines)."""

    __slots__ = ("tok",)
    tok: int


def _empty() -> _List:
    empty = _List()
    empty.tok = 0
    return empty


class _Source:
    """The text of one file, its tokens, and the line of a token when an error needs it."""

    def __init__(self, text: str, name: str) -> None:
        self.text = text
        self.name = name
        self.tokens = [t for t in _TOKEN.findall(text.lower()) if t[0] != ";"]

    def error(self, tok: int, message: str) -> BadInput:
        line = 1
        for i, match in enumerate(m for m in _TOKEN.finditer(self.text) if m.group()[0] != ";"):
            if i >= tok:
                line = self.text.count("\n", 0, match.start()) + 1
                break
        else:
            line = self.text.count("\n") + 1
        return BadInput(f"{self.name}:{line}: {message}")

    def nest(self) -> _List:
        """The file's one top-level list."""
        tokens = self.tokens
        if not tokens:
            raise self.error(0, "empty file: expected (define ...)")
        if tokens[0] != "(":
            raise self.error(0, f"expected '(' at the start, found {tokens[0]!r}")
        stack: list[_List] = []
        top: _List | None = None
        for i, tok in enumerate(tokens):
            if tok == "(":
                new = _List()
                new.tok = i
                if stack:
                    stack[-1].append(new)
                stack.append(new)
            elif tok == ")":
                if not stack:
                    raise self.error(i, "unbalanced ')'")
                done = stack.pop()
                if not stack:
                    if top is not None:
                        raise self.error(done.tok, "text after the end of (define ...)")
                    top = done
            else:
                if not stack:
                    raise self.error(i, f"unexpected {tok!r} outside (define ...)")
                stack[-1].append(tok)
        if stack:
            raise self.error(stack[0].tok, "unbalanced '(': missing ')' before the end of the file")
        assert top is not None
        return top


def _read(path: str | Path) -> tuple[str, str]:
    return read_text(path), str(path)  # a leading byte-order mark dropped, a folder named as such


def _header(src: _Source, top: _List, kind: str) -> tuple[str, list]:
    if len(top) < 2 or top[0] != "define" or not isinstance(top[1], _List) or len(top[1]) != 2 \
            or top[1][0] != kind or not isinstance(top[1][1], str):
        raise src.error(top.tok, f"expected (define ({kind} NAME) ...)")
    return top[1][1], top[2:]


def _typed_list(src: _Source, items: list, owner: _List, variables: bool) -> list[tuple[str, str]]:
    """``a b - t c`` -> [(a, t), (b, t), (c, object)]; ``either`` types are refused."""
    result: list[tuple[str, str]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        if isinstance(item, _List):
            raise src.error(item.tok, "unexpected list in a typed list")
        if item == "-":
            if i + 1 >= len(items) or not pending:
                raise src.error(owner.tok, "'-' must stand between names and their type")
            typ = items[i + 1]
            if isinstance(typ, _List):
                raise src.error(typ.tok, "(either ...) types are not supported")
            result.extend((name, typ) for name in pending)
            pending = []
            i += 2
            continue
        if variables != item.startswith("?"):
            what = "a variable (?x)" if variables else "a name"
            raise src.error(owner.tok, f"expected {what}, found {item!r}")
        pending.append(item)
        i += 1
    result.extend((name, OBJECT) for name in pending)
    return result


def _atom(src: _Source, node: object, parent: _List, predicates: dict[str, tuple[str, ...]],
          where: str) -> Atom:
    if not isinstance(node, _List) or not node or not isinstance(node[0], str):
        tok = node.tok if isinstance(node, _List) else parent.tok
        raise src.error(tok, f"expected an atom (predicate arg ...) in {where}")
    pred = node[0]
    args = node[1:]
    for arg in args:
        if isinstance(arg, _List):
            raise src.error(arg.tok, f"unexpected list inside atom ({pred} ...) in {where}")
    if pred == EQUALITY:
        if len(args) != 2:
            raise src.error(node.tok, f"(= ...) takes two arguments in {where}")
    elif pred not in predicates:
        raise src.error(node.tok, f"unknown predicate {pred!r} in {where}")
    elif len(args) != len(predicates[pred]):
        raise src.error(node.tok, f"predicate {pred!r} takes {len(predicates[pred])} arguments, "
                                  f"got {len(args)} in {where}")
    return pred, tuple(args)


def _literals(src: _Source, node: object, parent: _List, predicates: dict[str, tuple[str, ...]],
              where: str) -> tuple[list[Atom], list[Atom]]:
    """A conjunction of literals -> (positive atoms, negative atoms)."""
    pos: list[Atom] = []
    neg: list[Atom] = []
    if isinstance(node, _List) and not node:
        return pos, neg
    parts = node[1:] if isinstance(node, _List) and node and node[0] == "and" else [node]
    for part in parts:
        if isinstance(part, _List) and part and part[0] == "not":
            if len(part) != 2:
                raise src.error(part.tok, f"(not ...) takes one atom in {where}")
            neg.append(_atom(src, part[1], part, predicates, where))
        elif isinstance(part, _List) and part and part[0] in ("or", "imply", "exists", "forall", "when",
                                                            "increase", "decrease", "and"):
            raise src.error(part.tok, f"({part[0]} ...) is not supported (typed STRIPS only) in {where}")
        else:
            pos.append(_atom(src, part, parent, predicates, where))
    return pos, neg


def _check_args(src: _Source, node: _List, atoms: list[Atom], known: dict[str, str], where: str) -> None:
    for pred, args in atoms:
        for arg in args:
            if arg not in known:
                what = "parameter" if arg.startswith("?") else "constant"
                raise src.error(node.tok, f"unknown {what} {arg!r} in ({pred} ...) of {where}")


def _action(src: _Source, node: _List, predicates: dict[str, tuple[str, ...]], types: dict[str, str | None],
            constants: dict[str, str]) -> ActionSchema:
    if len(node) < 2 or not isinstance(node[1], str):
        raise src.error(node.tok, "expected (:action NAME ...)")
    name = node[1]
    where = f"action {name!r}"
    fields: dict[str, object] = {}
    i = 2
    while i < len(node):
        key = node[i]
        if not isinstance(key, str) or key not in (":parameters", ":precondition", ":effect"):
            bad = key if isinstance(key, str) else "(...)"
            raise src.error(node.tok, f"unexpected {bad!r} in {where} (expected :parameters, :precondition, "
                                      f":effect)")
        if i + 1 >= len(node):
            raise src.error(node.tok, f"{key} without a value in {where}")
        fields[key] = node[i + 1]
        i += 2
    params_node = fields.get(":parameters", _empty())
    if not isinstance(params_node, _List):
        raise src.error(node.tok, f":parameters must be a list in {where}")
    params = _typed_list(src, params_node, node, variables=True)
    for _, typ in params:
        if typ not in types:
            raise src.error(node.tok, f"unknown type {typ!r} in {where}")
    if len({p for p, _ in params}) != len(params):
        raise src.error(node.tok, f"repeated parameter in {where}")
    pre_pos, pre_neg = _literals(src, fields.get(":precondition", _empty()), node, predicates,
                                 f"the precondition of {where}")
    add, delete = _literals(src, fields.get(":effect", _empty()), node, predicates, f"the effect of {where}")
    if any(p == EQUALITY for p, _ in add + delete):
        raise src.error(node.tok, f"(= ...) cannot be an effect in {where}")
    known = dict(constants)
    known.update(params)
    _check_args(src, node, pre_pos + pre_neg + add + delete, known, where)
    return ActionSchema(name, tuple(params), tuple(pre_pos), tuple(pre_neg), tuple(add), tuple(delete))


def parse_domain(text: str, name: str = "<domain>") -> Domain:
    """A ``Domain`` from PDDL text (``BadInput`` naming ``name:line`` when it is malformed)."""
    src = _Source(text, name)
    top = src.nest()
    dname, sections = _header(src, top, "domain")
    requirements: list[str] = []
    types: dict[str, str | None] = {OBJECT: None}
    constants: dict[str, str] = {}
    predicates: dict[str, tuple[str, ...]] = {}
    actions: list[ActionSchema] = []
    for sec in sections:
        if not isinstance(sec, _List) or not sec or not isinstance(sec[0], str):
            raise src.error(top.tok, "expected a section such as (:predicates ...)")
        key = sec[0]
        if key == ":requirements":
            for req in sec[1:]:
                if req not in SUPPORTED_REQUIREMENTS:
                    raise src.error(sec.tok, f"requirement {req} is not supported (typed STRIPS only)")
                requirements.append(req)
        elif key == ":types":
            for t, parent in _typed_list(src, sec[1:], sec, variables=False):
                types[t] = parent
            for t, up in list(types.items()):
                if up is not None and up not in types:
                    types[up] = OBJECT
            types[OBJECT] = None
        elif key == ":constants":
            for c, typ in _typed_list(src, sec[1:], sec, variables=False):
                if typ not in types:
                    raise src.error(sec.tok, f"unknown type {typ!r} of constant {c!r}")
                constants[c] = typ
        elif key == ":predicates":
            for p in sec[1:]:
                if not isinstance(p, _List) or not p or not isinstance(p[0], str):
                    raise src.error(sec.tok, "expected (predicate ?x - type ...) in :predicates")
                args = _typed_list(src, p[1:], p, variables=True)
                for _, typ in args:
                    if typ not in types:
                        raise src.error(p.tok, f"unknown type {typ!r} in predicate {p[0]!r}")
                predicates[p[0]] = tuple(t for _, t in args)
        elif key == ":action":
            actions.append(_action(src, sec, predicates, types, constants))
        else:
            raise src.error(sec.tok, f"section {key} is not supported (typed STRIPS only)")
    names = [a.name for a in actions]
    if len(set(names)) != len(names):
        raise BadInput(f"{name}: two actions share a name")
    return Domain(dname, tuple(requirements), types, constants, predicates, tuple(actions), name)


def parse_problem(text: str, domain: Domain, name: str = "<problem>") -> Problem:
    """A ``Problem`` of ``domain`` from PDDL text (``BadInput`` naming ``name:line`` when it is malformed)."""
    src = _Source(text, name)
    top = src.nest()
    pname, sections = _header(src, top, "problem")
    objects: dict[str, str] = dict(domain.constants)
    declared: list[str] = []
    init: set[Atom] = set()
    goal: tuple[list[Atom], list[Atom]] | None = None
    dname = ""
    preds = domain.predicates
    for sec in sections:
        if not isinstance(sec, _List) or not sec or not isinstance(sec[0], str):
            raise src.error(top.tok, "expected a section such as (:init ...)")
        key = sec[0]
        if key == ":domain":
            if len(sec) != 2 or not isinstance(sec[1], str):
                raise src.error(sec.tok, "expected (:domain NAME)")
            dname = sec[1]
            if dname != domain.name:
                raise src.error(sec.tok, f"problem is for domain {dname!r}, not {domain.name!r}")
        elif key == ":requirements":
            continue
        elif key == ":objects":
            for obj, typ in _typed_list(src, sec[1:], sec, variables=False):
                if typ not in domain.types:
                    raise src.error(sec.tok, f"unknown type {typ!r} of object {obj!r}")
                if obj in objects and objects[obj] != typ:
                    raise src.error(sec.tok, f"object {obj!r} declared twice with different types")
                if obj not in objects:
                    declared.append(obj)
                objects[obj] = typ
        elif key == ":init":
            for fact in sec[1:]:
                if not isinstance(fact, _List) or not fact or not isinstance(fact[0], str) \
                        or fact[0] not in preds:
                    tok = fact.tok if isinstance(fact, _List) else sec.tok
                    what = f"unknown predicate {fact[0]!r}" if isinstance(fact, _List) and fact \
                        and isinstance(fact[0], str) else "expected a fact (predicate object ...)"
                    raise src.error(tok, f"{what} in :init")
                args = tuple(fact[1:])
                if len(args) != len(preds[fact[0]]):
                    raise src.error(fact.tok, f"predicate {fact[0]!r} takes {len(preds[fact[0]])} arguments, "
                                              f"got {len(args)} in :init")
                for arg in args:
                    if not isinstance(arg, str) or arg not in objects:
                        raise src.error(fact.tok, f"unknown object {arg!r} in ({fact[0]} ...) of :init")
                init.add((fact[0], args))
        elif key == ":goal":
            if len(sec) != 2:
                raise src.error(sec.tok, "expected (:goal CONDITION)")
            goal = _literals(src, sec[1], sec, preds, ":goal")
            _check_args(src, sec, goal[0] + goal[1], objects, ":goal")
        else:
            raise src.error(sec.tok, f"section {key} is not supported (typed STRIPS only)")
    if not dname:
        raise src.error(top.tok, "missing (:domain NAME)")
    if goal is None:
        raise src.error(top.tok, "missing (:goal ...)")
    return Problem(pname, dname, objects, frozenset(init), tuple(goal[0]), tuple(goal[1]), name, tuple(declared))


def read_domain(path: str | Path) -> Domain:
    """Read and parse a domain file."""
    text, name = _read(path)
    return parse_domain(text, name)


def read_problem(path: str | Path, domain: Domain) -> Problem:
    """Read and parse a problem file of ``domain``."""
    text, name = _read(path)
    return parse_problem(text, domain, name)
