"""Check a plan on the original PDDL files with unified-planning's validator (independent of our reader).

UP reads the files itself (slowly: seconds for a Taskography problem), so this is for tests and benchmarks,
never for ``pddl plan``. Names are matched without regard to case, as PDDL is case-insensitive (plans use
lower case, as Fast Downward writes them).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from elvira_pddl.domains.semantics import InvalidPlan


def validate_pddl_plan(domain_path: str | Path, problem_path: str | Path, plan: Sequence[Sequence[str]]) -> None:
    """Raise ``InvalidPlan`` with UP's reason unless ``plan`` (``(action, arg...)`` steps) solves the problem."""
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.io import PDDLReader
    from unified_planning.plans import ActionInstance, SequentialPlan
    from unified_planning.shortcuts import PlanValidator

    from elvira_pddl.domains.up_env import UP_LOCK, quiet_environment

    with UP_LOCK:
        quiet_environment()
        problem = PDDLReader().parse_problem(str(domain_path), str(problem_path))
        actions = {a.name.lower(): a for a in problem.actions}
        objects = {o.name.lower(): o for o in problem.all_objects}
        steps = []
        for i, (name, *args) in enumerate(plan, start=1):
            action = actions.get(name.lower())
            unknown = [a for a in args if a.lower() not in objects]
            if action is None or unknown or len(args) != len(action.parameters):
                raise InvalidPlan(f"step {i} ({' '.join((name, *args))}) is not an action of the problem")
            steps.append(ActionInstance(action, tuple(objects[a.lower()] for a in args)))
        with PlanValidator(name="sequential_plan_validator") as validator:
            result = validator.validate(problem, SequentialPlan(steps))
    if result.status is not ValidationResultStatus.VALID:
        reason = "; ".join(m.message for m in result.log_messages or ()) or result.status.name
        raise InvalidPlan(f"unified-planning's validator: {reason}")
