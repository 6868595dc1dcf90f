"""PDDL text for the boxnav domain and its problems, written directly (linear in the problem's size).

The same domain as ``boxnav.build_up_problem``. ``export_pddl`` writes one of three profiles (``PddlProfile``),
the same task each time, for the tools each one suits (the tests parse every export with each tool):

* ``costs`` (the default): ``:action-costs`` with a ``(distance ?from ?to)`` function, defined for the edges that
  exist only, so a problem stays small however many locations it has. For Fast Downward, tarski and
  unified-planning's reader; unified-planning's validator accepts it only with a warning (``distance`` is
  undefined between locations that are not connected), and the ``pddl`` package rejects it (a function other
  than ``total-cost`` needs ``:numeric-fluents``).
* ``fixed-costs``: ``:action-costs`` with ``(total-cost)`` as the only function: one ``move-C`` action per
  distinct edge cost C (centimetres), each allowed along the edges of that cost (``(connected-C ?from ?to)``)
  and costing C. The same plans and costs (a plan's ``move-C a b`` is ``move a b``); read, and validated
  with its costs, by unified-planning, and read by the ``pddl`` package, tarski and Fast Downward.
* ``strips``: plain STRIPS with typing, unit costs. For every tool: pyperplan, the ``pddl`` package, PDDLGym
  (with ``operators_as_actions=True``), tarski, unified-planning, Fast Downward.
"""

from __future__ import annotations

import enum

from elvira_pddl.domains.problem import MANIPULATION_COST, PlanningProblem


class PddlProfile(enum.StrEnum):
    """Which PDDL features an export uses (see the module docstring)."""

    COSTS = "costs"
    FIXED_COSTS = "fixed-costs"
    STRIPS = "strips"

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


def problem_pddl(task: PlanningProblem, profile: PddlProfile | None = None) -> str:
    """The problem file for ``task`` (objects, initial state, goal and, with costs, the metric) in ``profile``
    (default: ``costs`` when ``task.use_costs``, else ``strips``)."""
    if profile is None:
        profile = PddlProfile.COSTS if task.use_costs else PddlProfile.STRIPS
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
        if profile is PddlProfile.FIXED_COSTS:
            lines.append(f"  (connected-{cost} {a} {b}) (connected-{cost} {b} {a})")
            continue
        lines.append(f"  (connected {a} {b}) (connected {b} {a})")
        if profile is PddlProfile.COSTS:
            lines.append(f"  (= (distance {a} {b}) {cost}) (= (distance {b} {a}) {cost})")
    costed = profile is not PddlProfile.STRIPS
    if costed:
        lines.append("  (= (total-cost) 0)")
    lines.append(" )")
    goal = " ".join(_atom(a) for a in task.goal)
    lines.append(f" (:goal (and {goal}))")
    if costed:
        lines.append(" (:metric minimize (total-cost))")
    lines.append(")")
    return "\n".join(lines) + "\n"


def plan_text(plan: list[tuple[str, ...]]) -> str:
    """A plan in the usual ``sas_plan`` form, one ``(action args...)`` a line."""
    return "".join("(" + " ".join(step) + ")\n" for step in plan)


# --------------------------------------------------------------------------- the fixed-costs profile
_MOVE_FIXED = """\
 (:action move-{cost}
  :parameters (?from - location ?to - location)
  :precondition (and (robot-at ?from) (connected-{cost} ?from ?to))
  :effect (and (robot-at ?to) (not (robot-at ?from)) (increase (total-cost) {cost})))
"""


def edge_costs(task: PlanningProblem) -> list[int]:
    """The distinct edge costs of ``task``, ascending."""
    return sorted({cost for _, _, cost in task.edges})


def fixed_costs_domain(task: PlanningProblem) -> str:
    """The ``fixed-costs`` domain of ``task``: one ``move-C`` action per distinct edge cost C."""
    costs = edge_costs(task)
    manipulation = _ACTIONS[_ACTIONS.index(" (:action pick-up"):].format(cost=f" (increase (total-cost) "
                                                                          f"{MANIPULATION_COST})")
    links = "".join(f"\n  (connected-{c} ?from - location ?to - location)" for c in costs)
    moves = "".join(_MOVE_FIXED.format(cost=c) for c in costs)
    return (
        f"(define (domain {DOMAIN_NAME})\n"
        " (:requirements :strips :typing :action-costs)\n"
        " (:types location box)\n"
        " (:predicates (robot-at ?l - location)\n"
        "  (box-at ?b - box ?l - location) (on ?b - box ?under - box) (on-floor ?b - box)\n"
        f"  (clear ?b - box) (holding ?b - box) (hand-empty){links})\n"
        " (:functions (total-cost) - number)\n"
        f"{moves}{manipulation})\n"
    )


def export_pddl(task: PlanningProblem, profile: PddlProfile = PddlProfile.COSTS) -> tuple[str, str]:
    """The domain and problem texts of ``task`` in ``profile``."""
    profile = PddlProfile(profile)
    if profile is PddlProfile.FIXED_COSTS:
        domain = fixed_costs_domain(task)
    else:
        domain = domain_pddl(profile is PddlProfile.COSTS)
    return domain, problem_pddl(task, profile)


def plan_from_profile(plan: list[tuple[str, ...]]) -> list[tuple[str, ...]]:
    """A plan of any profile in the domain's own actions (``move-C a b`` -> ``move a b``)."""
    return [("move", *step[1:]) if step[0].startswith("move-") else step for step in plan]
