"""elvira-pddl: plan fast over an optimized hierarchy of a robot's symbolic map."""

__version__ = "0.1.0"
