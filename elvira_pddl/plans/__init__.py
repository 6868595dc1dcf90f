"""What planning a task produces, whatever the method: result records and the check on the full problem."""

from elvira_pddl.plans.check import check_ground_plan, finish, plan_distance
from elvira_pddl.plans.records import LevelRecord, PlanMethod, Refinement, SubproblemRecord, TaskPlan

__all__ = ["LevelRecord", "PlanMethod", "Refinement", "SubproblemRecord", "TaskPlan", "check_ground_plan", "finish",
           "plan_distance"]
