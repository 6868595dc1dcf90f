"""AH-graphs (annotated hierarchical graphs) over the place graph, and the builders and optimizer of them."""

from elvira_pddl.hierarchy.ahgraph import Hierarchy, Level

__all__ = ["Hierarchy", "Level"]
