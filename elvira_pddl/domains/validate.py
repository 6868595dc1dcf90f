"""Independent plan check with unified-planning's sequential plan validator (on the boxnav UP model).

The plan is checked on the problem without action costs: validity does not depend on them, and with them the
model's ``distance`` fluent (a bounded int) becomes a state invariant that UP re-checks for every location pair
after every step (minutes for an 80-step plan on 100 locations, instead of a tenth of a second).
"""

from __future__ import annotations

from dataclasses import replace

from unified_planning.engines import ValidationResultStatus
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import PlanValidator

from elvira_pddl.domains.boxnav import build_up_problem
from elvira_pddl.domains.problem import Action, PlanningProblem
from elvira_pddl.domains.semantics import InvalidPlan
from elvira_pddl.domains.up_env import UP_LOCK, quiet_environment


def validate_with_up(problem: PlanningProblem, plan: list[Action]) -> None:
    """Raise ``InvalidPlan`` with UP's reason unless ``plan`` is a valid plan for ``problem``."""
    with UP_LOCK:
        quiet_environment()
        model = build_up_problem(replace(problem, use_costs=False))
        steps = []
        for i, (name, *args) in enumerate(plan, start=1):
            action = model.actions.get(name)
            unknown = [a for a in args if a not in model.objects]
            if action is None or unknown or len(args) != len(action.parameters):
                raise InvalidPlan(f"{i}-th action ({' '.join((name, *args))}) is not an action of the domain")
            steps.append(ActionInstance(action, tuple(model.objects[a] for a in args)))
        with PlanValidator(name="sequential_plan_validator") as validator:
            result = validator.validate(model.problem, SequentialPlan(steps))
    if result.status is not ValidationResultStatus.VALID:
        reason = "; ".join(m.message for m in result.log_messages or ()) or result.status.name
        raise InvalidPlan(f"unified-planning's validator: {reason}")
