"""The PDDL reader: typed STRIPS parsed right (checked against tarski), malformed files as file:line errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import taskography
from toy import DOMAIN, problem

from elvira_pddl.errors import BadInput
from elvira_pddl.pddl.reader import parse_domain, parse_problem, read_domain, read_problem


def test_toy_domain_and_problem() -> None:
    domain = parse_domain(DOMAIN, "toy.pddl")
    assert domain.name == "toyrooms"
    assert domain.types["spot"] == "object" and domain.types["bot"] == "object"
    assert domain.constants == {"hub": "room"}
    assert domain.fluent_predicates() == {"at", "boxat", "holding", "busy"}
    step = next(a for a in domain.actions if a.name == "step")
    assert step.parameters == (("?b", "bot"), ("?from", "spot"), ("?to", "spot"), ("?r", "room"))
    assert ("=", ("?from", "?to")) in step.pre_neg
    assert step.delete == (("at", ("?b", "?from")),)
    p = parse_problem(problem(2, 2, [(0, 1, 1, 1)]), domain, "p.pddl")
    assert p.objects["hub"] == "room" and p.objects["s1_1"] == "spot" and p.objects["b0"] == "box"
    assert ("adjacent", ("hub", "r0")) in p.init
    assert p.goal_pos == (("boxat", ("b0", "s1_1")),)
    assert set(p.objects_of(domain)["object"]) == set(p.objects)


def _agrees_with_tarski(domain_path: Path, problem_path: Path) -> None:
    from tarski.io import PDDLReader

    reader = PDDLReader(raise_on_error=True)
    reader.parse_domain(str(domain_path))
    theirs = reader.parse_instance(str(problem_path))
    domain = read_domain(domain_path)
    ours = read_problem(problem_path, domain)
    their_objects = {c.name.lower(): c.sort.name.lower() for c in theirs.language.constants()}
    assert their_objects == ours.objects
    their_init = {(a.predicate.name.lower(), tuple(str(t).lower() for t in a.subterms))
                  for a in theirs.init.as_atoms()}
    assert their_init == set(ours.init)
    their_actions = {name.lower(): len(a.parameters) for name, a in theirs.actions.items()}
    assert their_actions == {a.name: len(a.parameters) for a in domain.actions}
    goal = theirs.goal
    their_goal = {(g.predicate.name.lower(), tuple(str(t).lower() for t in g.subterms))
                  for g in getattr(goal, "subformulas", (goal,))}
    assert their_goal == set(ours.goal_pos)


def test_toy_agrees_with_tarski(tmp_path: Path) -> None:
    (tmp_path / "d.pddl").write_text(DOMAIN.replace("(:constants hub - room)", ""))
    text = problem(3, 2, [(0, 1, 2, 1), (2, 1, 0, 1)]).replace("- spot robot", "- spot hub - room robot")
    (tmp_path / "p.pddl").write_text(text)
    _agrees_with_tarski(tmp_path / "d.pddl", tmp_path / "p.pddl")


@pytest.mark.parametrize("folder,index", [("tiny10", 0), ("medium10", 7)])
def test_taskography_agrees_with_tarski(folder: str, index: int) -> None:
    _agrees_with_tarski(*taskography(folder, index))


BAD_DOMAINS = [
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x)\n :precondition (q ?x)))",
     4, "unknown predicate 'q'"),
    ("(define (domain d)\n(:predicates (p ?x))", 1, "missing ')'"),
    ("(define (domain d))\n)", 2, "unbalanced ')'"),
    ("(define (domain d)\n (:requirements :strips :conditional-effects))", 2, "not supported"),
    ("(define (domain d)\n (:predicates (p ?x))\n (:action a :parameters (?x)\n  :effect (forall (?y) (p ?y))))",
     4, "forall"),
    ("(define (domain d)\n (:predicates (p ?x))\n\n (:action a :parameters (?x) :effect (p ?z)))", 4,
     "unknown parameter '?z'"),
    ("(define (domain d) (:types a - b)\n (:predicates (p ?x - c)))", 2, "unknown type 'c'"),
    ("", 1, "empty file"),
    ("(define (problem d))", 1, "expected (define (domain NAME)"),
]


@pytest.mark.parametrize("text,line,message", BAD_DOMAINS)
def test_malformed_domain(text: str, line: int, message: str) -> None:
    with pytest.raises(BadInput) as err:
        parse_domain(text, "bad.pddl")
    assert str(err.value).startswith(f"bad.pddl:{line}: ")
    assert message in str(err.value)
    assert "\n" not in str(err.value)


BAD_PROBLEMS = [
    (("(define (problem p) (:domain toyrooms)\n (:objects r0 - room)\n (:init (spotin r0 r0)\n (at robot s0_0))"
      "\n (:goal (at robot s0_0)))"), 4, "unknown object 'robot'"),
    ("(define (problem p) (:domain toyrooms)\n (:objects r0 - room)\n (:init (nosuch r0)))", 3,
     "unknown predicate 'nosuch'"),
    ("(define (problem p) (:domain other)\n (:objects r0 - room))", 1, "not 'toyrooms'"),
    ("(define (problem p) (:domain toyrooms)\n (:objects r0 - room)\n (:init (adjacent r0)))", 3,
     "takes 2 arguments"),
    ("(define (problem p) (:domain toyrooms)\n (:objects r0 - room)\n (:init))", 1, "missing (:goal"),
    ("(define (problem p) (:domain toyrooms)\n (:objects r0 - room)\n (:init)\n (:goal (or (at r0 r0))))", 4,
     "(or ...) is not supported"),
]


@pytest.mark.parametrize("text,line,message", BAD_PROBLEMS)
def test_malformed_problem(text: str, line: int, message: str) -> None:
    domain = parse_domain(DOMAIN, "toy.pddl")
    with pytest.raises(BadInput) as err:
        parse_problem(text, domain, "bad.pddl")
    assert str(err.value).startswith(f"bad.pddl:{line}: ")
    assert message in str(err.value)


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(BadInput, match=r"nothere.pddl: cannot read"):
        read_domain(tmp_path / "nothere.pddl")
    (tmp_path / "bin.pddl").write_bytes(b"\xff\xfe(define")
    with pytest.raises(BadInput, match="not a UTF-8 text file"):
        read_domain(tmp_path / "bin.pddl")


def test_comments_and_case_are_ignored() -> None:
    domain = parse_domain("; c\n(DEFINE (Domain D) ; x\n (:PREDICATES (P ?X)) (:action A :parameters (?x)"
                          " :precondition (p ?X) :effect (not (P ?x))))", "c.pddl")
    assert domain.name == "d" and domain.actions[0].pre_pos == (("p", ("?x",)),)
