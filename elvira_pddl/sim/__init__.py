"""Simulated execution: the hidden true durations, the plan executor and a history generator."""

from elvira_pddl.sim.history_gen import Planner, generate_history
from elvira_pddl.sim.simulator import Execution, ExecutionError, execute
from elvira_pddl.sim.truth import TrueDurations, load_truth, save_truth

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
