"""Geodesic distances on a boolean grid: an 8-connected pixel graph and Dijkstra from a few sources."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra


@dataclass(frozen=True)
class GridGraph:
    """The 8-connected graph of the true pixels of ``mask``; edge weights in metres."""

    mask: np.ndarray
    cell: float
    index: np.ndarray  # pixel -> node number, -1 outside the mask
    rows: np.ndarray
    cols: np.ndarray
    matrix: coo_matrix

    @classmethod
    def build(cls, mask: np.ndarray, cell: float) -> GridGraph:
        """Graph of ``mask`` with steps of ``cell`` metres (diagonal steps sqrt(2) times longer)."""
        rows, cols = np.nonzero(mask)
        index = np.full(mask.shape, -1, np.int64)
        index[rows, cols] = np.arange(len(rows))
        height, width = mask.shape
        heads, tails, weights = [], [], []
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            r2, c2 = rows + dr, cols + dc
            ok = (r2 < height) & (c2 >= 0) & (c2 < width)
            ok[ok] &= mask[r2[ok], c2[ok]]
            heads.append(index[rows[ok], cols[ok]])
            tails.append(index[r2[ok], c2[ok]])
            weights.append(np.full(int(ok.sum()), cell * (math.sqrt(2.0) if dr and dc else 1.0)))
        n = len(rows)
        matrix = coo_matrix((np.concatenate(weights), (np.concatenate(heads), np.concatenate(tails))), shape=(n, n))
        return cls(mask, cell, index, rows, cols, matrix)

    def node(self, row: int, col: int) -> int:
        """The node of pixel (row, col), or of the nearest pixel of the mask when (row, col) is outside it."""
        if 0 <= row < self.mask.shape[0] and 0 <= col < self.mask.shape[1] and self.index[row, col] >= 0:
            return int(self.index[row, col])
        nearest = np.argmin((self.rows - row) ** 2 + (self.cols - col) ** 2)
        return int(nearest)

    def distances(self, sources: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """(distance of every node from every source, index of the nearest source of every node or -1)."""
        dist = np.atleast_2d(dijkstra(self.matrix, directed=False, indices=sources))
        nearest = np.argmin(dist, axis=0)
        nearest[~np.isfinite(dist.min(axis=0))] = -1
        return dist, nearest
