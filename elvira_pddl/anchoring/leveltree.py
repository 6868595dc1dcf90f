"""The tree of upper level sets of the free-space distance transform, and the choice of room cores on it.

At a level ``L`` (metres) the set ``{d >= L}`` holds the centres of the discs of radius ``L`` that fit in free
space; its connected components are the spaces a disc of that radius can move through. Raising ``L`` splits a
component where a passage narrower than ``2 L`` joins its parts. A component is split into the children it
has one level higher when at least two of them are *rooms* (see ``is_room``), or when one is a room and what
vanishes around it (a corridor as narrow as the passage) is itself as large as a room; the vanishing part
then becomes a *residual* core of its own.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from elvira_pddl.anchoring.params import SegmentationParams


@dataclass
class Level:
    """The connected components of ``{d >= value}``: label image and per-component statistics."""

    value: float
    labels: np.ndarray
    stats: np.ndarray
    area: np.ndarray
    opening: np.ndarray
    peak: np.ndarray
    children: list[list[int]] = field(default_factory=list)


@dataclass(frozen=True)
class Core:
    """A seed of one room: a component of level ``level``, or an explicit mask ``(rows, cols)`` slice."""

    level: int
    component: int = 0
    window: tuple[slice, slice] | None = None
    mask: np.ndarray | None = None

    def paint(self, target: np.ndarray, levels: list[Level], value: int) -> None:
        """Write ``value`` into ``target`` where this core lies (only on unlabelled pixels)."""
        if self.mask is not None and self.window is not None:
            sub = target[self.window]
            sub[self.mask & (sub == 0)] = value
        else:
            hit = (levels[self.level].labels == self.component) & (target == 0)
            target[hit] = value


def level_values(peak: float, params: SegmentationParams) -> list[float]:
    """Levels from the door half-width up to ``peak``, ``level_step`` apart or 5 % apart when that is more."""
    values = []
    value = params.door_halfwidth
    while value < peak:
        values.append(value)
        value += max(params.level_step, 0.05 * value)
    return values


def build_levels(dist: np.ndarray, cell: float, params: SegmentationParams) -> list[Level]:
    """Label every level set of ``dist`` (metres, on a grid of ``cell`` metres) and link parents to children."""
    levels: list[Level] = []
    erode = np.ones((3, 3), np.uint8)
    windows = []
    row_peak, col_peak = dist.max(axis=1), dist.max(axis=0)
    for value in level_values(float(dist.max()), params):
        # the level set lies in the rows and columns that reach the level: label only that window
        rows, cols = np.flatnonzero(row_peak >= value), np.flatnonzero(col_peak >= value)
        window = (slice(max(0, rows[0] - 1), rows[-1] + 2), slice(max(0, cols[0] - 1), cols[-1] + 2))
        inside = (dist[window] >= value).astype(np.uint8)
        count, sub, stats, _ = cv2.connectedComponentsWithStats(inside, connectivity=8, ltype=cv2.CV_32S)
        rim = (inside > 0) & (cv2.erode(inside, erode, borderType=cv2.BORDER_CONSTANT, borderValue=0) == 0)
        perimeter = np.bincount(sub[rim], minlength=count) * cell
        labels = np.zeros(dist.shape, np.int32)
        labels[window] = sub
        stats[:, cv2.CC_STAT_LEFT] += window[1].start
        stats[:, cv2.CC_STAT_TOP] += window[0].start
        area = stats[:, cv2.CC_STAT_AREA] * cell * cell
        # Steiner's formula for the area swept by the discs (exact for convex components).
        opening = area + perimeter * value + math.pi * value * value
        peak = np.full(count, value + params.level_step)
        levels.append(Level(value, labels, stats, area, opening, peak))
        windows.append(window)
    for (lower, upper), window in zip(itertools.pairwise(levels), windows[1:]):
        parent = np.zeros(len(upper.area), np.int64)
        parent[upper.labels[window].ravel()] = lower.labels[window].ravel()
        lower.children = [[] for _ in range(len(lower.area))]
        for child in range(1, len(upper.area)):
            lower.children[parent[child]].append(child)
    if levels:
        levels[-1].children = [[] for _ in range(len(levels[-1].area))]
    for lower, upper in zip(reversed(levels[:-1]), reversed(levels[1:])):
        for node, kids in enumerate(lower.children):
            if kids:
                lower.peak[node] = max(upper.peak[kid] for kid in kids)
    return levels


class CoreSelector:
    """Walks the level tree top-down and returns the room cores."""

    def __init__(self, levels: list[Level], cell: float, params: SegmentationParams) -> None:
        self.levels = levels
        self.cell = cell
        self.params = params

    def select(self) -> list[Core]:
        """The cores of all rooms: every base component large enough, split where the tree says so."""
        if not self.levels:
            return []
        base = self.levels[0]
        cores: list[Core] = []
        for node in range(1, len(base.area)):
            if base.opening[node] >= self.params.min_room_area:
                cores.extend(self._descend(0, node))
        return cores

    def is_room(self, k: int, node: int, passage: float) -> bool:
        """A component of level ``k`` is a room behind a passage of half-width ``passage`` when it is clearly
        wider than the passage (``narrowing``), large enough, and not a mere bulge (core area >= kappa L^2)."""
        level = self.levels[k]
        return (
            passage <= self.params.narrowing * level.peak[node]
            and level.opening[node] >= self.params.min_room_area
            and level.area[node] >= self.params.core_shape * passage * passage
        )

    def _descend(self, k0: int, node0: int) -> list[Core]:
        """Cores of the region rooted at component ``node0`` of level ``k0``, following it up the tree."""
        k, node = k0, node0
        while k < len(self.levels) - 1:
            passage = self.levels[k].value
            rooms = [kid for kid in self.levels[k].children[node] if self.is_room(k + 1, kid, passage)]
            if not rooms:
                break
            lost = self.levels[k].opening[node] - sum(self.levels[k + 1].opening[kid] for kid in rooms)
            residual = None
            # ``lost`` is a Steiner estimate, only a cheap filter: ``_residual`` measures the pieces exactly.
            if lost >= 0.5 * self.params.min_room_area:
                residual = self._residual(k0, node0, k + 1, rooms)
            if len(rooms) >= 2 or residual is not None:
                cores = [residual] if residual is not None else []
                for kid in rooms:
                    cores.extend(self._descend(k + 1, kid))
                return cores
            k, node = k + 1, rooms[0]
        return [Core(k0, node0)]

    def _residual(self, k_root: int, root: int, k: int, rooms: list[int]) -> Core | None:
        """The part of the root component that the rooms' discs do not reach, if some piece is room-sized."""
        x, y, w, h = (int(v) for v in self.levels[k_root].stats[root, :4])
        window = (slice(y, y + h), slice(x, x + w))
        radius = math.ceil(self.levels[k].value / self.cell) + 1
        disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
        covered = cv2.dilate(np.isin(self.levels[k].labels[window], rooms).astype(np.uint8), disc)
        rest = ((self.levels[k_root].labels[window] == root) & (covered == 0)).astype(np.uint8)
        count, pieces, stats, _ = cv2.connectedComponentsWithStats(rest, connectivity=8)
        big = [i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] * self.cell**2 >= self.params.min_room_area]
        if not big:
            return None
        return Core(k, window=window, mask=np.isin(pieces, big))
