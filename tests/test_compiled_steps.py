"""The compiled steps (``elvira_pddl._steps``) give what the domain's Python semantics give.

Drawn states (any set of atoms over a few boxes and places, consistent or not), drawn steps (every action of the
domain, with arguments drawn from the same objects, and steps that are no action: a wrong name or arity) and
drawn edges: ``_steps.apply`` must apply exactly the steps ``semantics.apply_step`` applies, leaving the same
atoms, and leave the atoms unchanged where ``apply_step`` raises; ``run_steps``, ``record_steps``,
``applicable_steps`` and ``steps_cost`` must give the same results, states and places with the extension as
without it (their Python loops, the extension set aside), and plan improvement the same plans on greedy plans of
drawn problems (checked by pyperplan on the problem's PDDL).
"""

from __future__ import annotations

import independent as ind
import pytest
from drawn import drawn_problems
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from elvira_pddl.domains import semantics
from elvira_pddl.domains.improve import improve_plan
from elvira_pddl.domains.problem import Action, Atom, PlanningProblem
from elvira_pddl.domains.semantics import (
    InvalidPlan,
    applicable_steps,
    apply_step,
    record_steps,
    run_steps,
    steps_cost,
)
from elvira_pddl.planner.inprocess_engine import InProcessEngine

pytestmark = pytest.mark.skipif(
    semantics._compiled is None, reason="the _steps extension is not built (no C compiler at install time)")

BOXES = ("b1", "b2", "b3")
PLACES = ("p", "q", "r")


@st.composite
def _atoms(draw: st.DrawFn) -> set[Atom]:
    box, place = st.sampled_from(BOXES), st.sampled_from(PLACES)
    kinds = st.one_of(
        st.tuples(st.just("robot-at"), place), st.tuples(st.just("box-at"), box, place),
        st.tuples(st.just("on-floor"), box), st.tuples(st.just("clear"), box), st.tuples(st.just("holding"), box),
        st.tuples(st.just("on"), box, box), st.just(("hand-empty",)))
    return set(draw(st.lists(kinds, max_size=14)))


@st.composite
def _steps(draw: st.DrawFn) -> Action:
    box, place = st.sampled_from(BOXES), st.sampled_from(PLACES)
    step: Action = draw(st.one_of(
        st.tuples(st.just("move"), place, place),
        st.tuples(st.sampled_from(("pick-up", "put-down")), box, place),
        st.tuples(st.sampled_from(("stack", "unstack")), box, box, place),
        st.tuples(st.sampled_from(("move", "pick-up", "stack", "fly")), box, box),  # wrong arity or name
        st.tuples(st.sampled_from(("stack", "put-down")), box, box, box, place)))
    return step


_edges = st.sets(st.tuples(st.sampled_from(PLACES), st.sampled_from(PLACES)), max_size=6)


def _python(function, *args):
    """``function`` of ``semantics`` run with its Python loop (the extension set aside)."""
    saved, semantics._compiled = semantics._compiled, None
    try:
        return function(*args)
    finally:
        semantics._compiled = saved


@settings(max_examples=400, deadline=None)
@given(_atoms(), _steps(), _edges)
def test_a_compiled_step_applies_where_and_as_the_python_step_does(atoms, step, edges) -> None:
    expected = set(atoms)
    try:
        apply_step(edges, expected, step)
        applied = True
    except InvalidPlan:
        applied = False
        assert expected == atoms  # apply_step leaves a state unchanged when it raises
    got = set(atoms)
    assert semantics._compiled is not None
    assert semantics._compiled.apply(got, step, edges) is applied
    assert got == expected


@settings(max_examples=300, deadline=None)
@given(_atoms(), st.sampled_from(PLACES), st.lists(_steps(), max_size=8), _edges)
def test_runs_of_steps_give_the_python_loops_results(atoms, here, steps, edges) -> None:
    for function in (run_steps, applicable_steps):
        python_atoms, compiled_atoms = set(atoms), set(atoms)
        assert function(edges, compiled_atoms, here, steps) == _python(function, edges, python_atoms, here, steps)
        assert compiled_atoms == python_atoms
    python_atoms, compiled_atoms = set(atoms), set(atoms)
    try:
        expected = _python(record_steps, edges, python_atoms, here, steps)
    except InvalidPlan:
        with pytest.raises(InvalidPlan):
            record_steps(edges, compiled_atoms, here, steps)
    else:
        assert record_steps(edges, compiled_atoms, here, steps) == expected
    assert compiled_atoms == python_atoms


@settings(max_examples=200, deadline=None)
@given(st.lists(_steps().filter(lambda s: s[0] != "move" or s[1] in PLACES), max_size=10), st.integers(0, 5))
def test_a_plans_cost_is_the_python_sum(steps, manipulation) -> None:
    costs = {(a, b): 3 * PLACES.index(a) + PLACES.index(b) + 1 for a in PLACES for b in PLACES}
    assert steps_cost(steps, costs, manipulation) == _python(steps_cost, steps, costs, manipulation)


def test_a_move_the_costs_do_not_know_is_an_error_as_in_python() -> None:
    with pytest.raises(KeyError):
        steps_cost([("move", "p", "nowhere")], {("p", "q"): 1}, 1)
    with pytest.raises(KeyError):
        _python(steps_cost, [("move", "p", "nowhere")], {("p", "q"): 1}, 1)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(drawn_problems())
def test_plan_improvement_gives_the_same_plans_with_and_without_the_extension(problem) -> None:
    found = InProcessEngine("greedy").solve(problem, 20)
    if not found.solved:
        return
    improved = improve_plan(problem, found.plan)
    assert improved == _python(improve_plan, problem, found.plan)
    ind.check_problem_plan(problem, improved)


def test_a_plan_given_as_lists_is_improved_as_the_same_plan_of_tuples() -> None:
    problem = PlanningProblem("p", ("a", "b", "c"), (("a", "b", 1), ("b", "c", 1)), ("x",), "a", (("x", "b"),), (),
                              (("box-at", "x", "c"),))
    plan = [("move", "a", "b"), ("pick-up", "x", "b"), ("move", "b", "a"), ("move", "a", "b"), ("move", "b", "c"),
            ("put-down", "x", "c")]
    improved = improve_plan(problem, [list(step) for step in plan])
    assert improved == improve_plan(problem, plan)
    assert improved == [("move", "a", "b"), ("pick-up", "x", "b"), ("move", "b", "c"), ("put-down", "x", "c")]
