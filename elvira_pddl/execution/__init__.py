"""Simulated execution: the hidden true durations, the plan executor and a history generator."""

from elvira_pddl.execution.history_gen import Planner, generate_history
from elvira_pddl.execution.simulator import Execution, ExecutionError, execute
from elvira_pddl.execution.truth import TrueDurations, load_truth, save_truth

__all__ = [
    "Execution",
    "ExecutionError",
    "Planner",
    "TrueDurations",
    "execute",
    "generate_history",
    "load_truth",
    "save_truth",
]
