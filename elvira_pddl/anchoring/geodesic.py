"""Geodesic distances on a boolean grid: an 8-connected pixel graph, the geodesic Voronoi cells of a few
sources (one Dijkstra from all of them) and the lengths between sources whose cells touch."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

#: (row step, column step) of the four edge directions of every pixel; the other four are their reverses
_STEPS = ((0, 1), (1, 0), (1, 1), (1, -1))


@dataclass(frozen=True)
class GridGraph:
    """The 8-connected graph of the true pixels of ``mask``; edge weights in metres. ``heads``, ``tails`` and
    ``weights`` list every edge once; ``csr`` holds both directions."""

    mask: np.ndarray
    cell: float
    index: np.ndarray  # pixel -> node number, -1 outside the mask
    rows: np.ndarray
    cols: np.ndarray
    heads: np.ndarray
    tails: np.ndarray
    weights: np.ndarray
    csr: csr_matrix

    @classmethod
    def build(cls, mask: np.ndarray, cell: float) -> GridGraph:
        """Graph of ``mask`` with steps of ``cell`` metres (diagonal steps sqrt(2) times longer)."""
        mask = np.asarray(mask, bool)
        rows, cols = np.nonzero(mask)
        index = np.full(mask.shape, -1, np.int32)
        index[rows, cols] = np.arange(len(rows), dtype=np.int32)
        height, width = mask.shape
        heads, tails, weights = [], [], []
        for dr, dc in _STEPS:
            # pixel (r, c) and its neighbour (r + dr, c + dc), both in the mask
            c0, c1 = max(0, -dc), width - max(0, dc)
            here = index[: height - dr, c0:c1]
            there = index[dr:, c0 + dc : c1 + dc]
            both = (here >= 0) & (there >= 0)
            heads.append(here[both])
            tails.append(there[both])
            weights.append(np.full(int(both.sum()), cell * (math.sqrt(2.0) if dr and dc else 1.0)))
        head, tail, weight = np.concatenate(heads), np.concatenate(tails), np.concatenate(weights)
        n = len(rows)
        csr = csr_matrix((np.concatenate([weight, weight]), (np.concatenate([head, tail]), np.concatenate([tail, head]))),
                         shape=(n, n))
        return cls(mask, cell, index, rows, cols, head, tail, weight, csr)

    def node(self, row: int, col: int) -> int:
        """The node of pixel (row, col), or of the nearest pixel of the mask when (row, col) is outside it."""
        if 0 <= row < self.mask.shape[0] and 0 <= col < self.mask.shape[1] and self.index[row, col] >= 0:
            return int(self.index[row, col])
        nearest = np.argmin((self.rows - row) ** 2 + (self.cols - col) ** 2)
        return int(nearest)

    def voronoi(self, sources: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """(distance of every node to its nearest source, the index in ``sources`` of that source or -1 where no
        source reaches), by one Dijkstra from all sources at once; of sources on the same node the first owns it."""
        dist, _, nearest = dijkstra(self.csr, directed=True, indices=sources, min_only=True, return_predecessors=True)
        lut = np.full(len(self.rows) + 1, -1, np.int64)
        for i, node in reversed(list(enumerate(sources))):
            lut[node] = i
        return dist, lut[np.where(nearest >= 0, nearest, len(self.rows))]

    def neighbour_lengths(self, dist: np.ndarray, owner: np.ndarray) -> dict[tuple[int, int], float]:
        """(i, j) with i < j -> length of the shortest path from source i to source j that crosses from the cell
        of i straight into the cell of j, for every two sources whose cells (``voronoi``) touch. A shortest path
        to a pixel of a cell stays in that cell, so this is the geodesic distance unless the shortest path
        between i and j passes through a third cell."""
        a, b = owner[self.heads], owner[self.tails]
        cross = (a != b) & (a >= 0) & (b >= 0)
        length = dist[self.heads[cross]] + self.weights[cross] + dist[self.tails[cross]]
        low, high = np.minimum(a[cross], b[cross]), np.maximum(a[cross], b[cross])
        key = low * (int(owner.max()) + 1) + high
        order = np.lexsort((length, key))
        key, low, high, length = key[order], low[order], high[order], length[order]
        first = np.ones(len(key), bool)
        first[1:] = key[1:] != key[:-1]
        return {(int(i), int(j)): float(d) for i, j, d in zip(low[first], high[first], length[first])}
