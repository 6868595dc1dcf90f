"""Ground graphs of the GA tests."""

from __future__ import annotations

import networkx as nx

from elvira_pddl.hierarchy.ga import IndexedGraph


def grid(w: int = 10, h: int = 10) -> IndexedGraph:
    """A w x h grid of places ``p{x}-{y}``."""
    g = nx.grid_2d_graph(w, h)
    return IndexedGraph.from_graph(nx.relabel_nodes(g, {v: f"p{v[0]}-{v[1]}" for v in g}))
