"""PDDL text for the boxnav domain and its problems, written directly (linear in the problem's size).

The same domain as ``boxnav.build_up_problem``; unified-planning's reader parses both files (see the tests).
Only the edges that exist get a ``distance``, so a problem stays small however many locations it has.
"""

from __future__ import annotations

from elvira_pddl.domains.problem import MANIPULATION_COST, PlanningProblem

DOMAIN_NAME = "boxnav"

_ACTIONS = """\
 (:action move
  :parameters (?from - location ?to - location)
  :precondition (and (robot-at ?from) (connected ?from ?to))
  :effect (and (robot-at ?to) (not (robot-at ?from)){move_cost}))
 (:action pick-up
  :parameters (?b - box ?l - location)
  :precondition (and (robot-at ?l) (box-at ?b ?l) (on-floor ?b) (clear ?b) (hand-empty))
  :effect (and (holding ?b) (not (box-at ?b ?l)) (not (on-floor ?b)) (not (clear ?b)) (not (hand-empty)){cost}))
 (:action put-down
  :parameters (?b - box ?l - location)
  :precondition (and (robot-at ?l) (holding ?b))
  :effect (and (box-at ?b ?l) (on-floor ?b) (clear ?b) (hand-empty) (not (holding ?b)){cost}))
 (:action stack
  :parameters (?b - box ?under - box ?l - location)
  :precondition (and (robot-at ?l) (holding ?b) (clear ?under) (box-at ?under ?l))
  :effect (and (on ?b ?under) (box-at ?b ?l) (clear ?b) (hand-empty) (not (holding ?b)) (not (clear ?under)){cost}))
 (:action unstack
  :parameters (?b - box ?under - box ?l - location)
  :precondition (and (robot-at ?l) (on ?b ?under) (clear ?b) (hand-empty) (box-at ?b ?l))
  :effect (and (holding ?b) (clear ?under) (not (on ?b ?under)) (not (box-at ?b ?l)) (not (clear ?b)) (not (hand-empty)){cost}))
"""


def domain_pddl(use_costs: bool = True) -> str:
    """The boxnav domain; with ``use_costs``, ``:action-costs`` and moves costing ``(distance ?from ?to)``."""
    requirements = ":strips :typing" + (" :action-costs" if use_costs else "")
    functions = " (:functions (distance ?from - location ?to - location) (total-cost) - number)\n" if use_costs else ""
    actions = _ACTIONS.format(
        move_cost=" (increase (total-cost) (distance ?from ?to))" if use_costs else "",
        cost=f" (increase (total-cost) {MANIPULATION_COST})" if use_costs else "",
    )
    return (
        f"(define (domain {DOMAIN_NAME})\n"
        f" (:requirements {requirements})\n"
        " (:types location box)\n"
        " (:predicates (robot-at ?l - location) (connected ?from - location ?to - location)\n"
        "  (box-at ?b - box ?l - location) (on ?b - box ?under - box) (on-floor ?b - box)\n"
        "  (clear ?b - box) (holding ?b - box) (hand-empty))\n"
        f"{functions}{actions})\n"
    )


def _atom(atom: tuple[str, ...]) -> str:
    return "(" + " ".join(atom) + ")"


def problem_pddl(task: PlanningProblem) -> str:
    """The problem file for ``task`` (objects, initial state, goal and, with costs, the metric)."""
    lines = [f"(define (problem {task.name})", f" (:domain {DOMAIN_NAME})", " (:objects"]
    if task.locations:
        lines.append("  " + " ".join(task.locations) + " - location")
    if task.boxes:
        lines.append("  " + " ".join(task.boxes) + " - box")
    lines.append(" )")
    lines.append(" (:init")
    for atom in task.init_atoms():
        lines.append("  " + _atom(atom))
    for a, b, cost in task.edges:
        lines.append(f"  (connected {a} {b}) (connected {b} {a})")
        if task.use_costs:
            lines.append(f"  (= (distance {a} {b}) {cost}) (= (distance {b} {a}) {cost})")
    if task.use_costs:
        lines.append("  (= (total-cost) 0)")
    lines.append(" )")
    goal = " ".join(_atom(a) for a in task.goal)
    lines.append(f" (:goal (and {goal}))")
    if task.use_costs:
        lines.append(" (:metric minimize (total-cost))")
    lines.append(")")
    return "\n".join(lines) + "\n"


def plan_text(plan: list[tuple[str, ...]]) -> str:
    """A plan in the usual ``sas_plan`` form, one ``(action args...)`` a line."""
    return "".join("(" + " ".join(step) + ")\n" for step in plan)
