"""The tree of upper level sets of the free-space distance transform, and the choice of room cores on it.

At a level ``L`` (metres) the set ``{d >= L}`` holds the centres of the discs of radius ``L`` that fit in free
space; its connected components are the spaces a disc of that radius can move through. Raising ``L`` splits a
component where a passage narrower than ``2 L`` joins its parts. A component is split into the children it
has one level higher when at least two of them are *rooms* (see ``is_room``), or when one is a room and what
vanishes around it (a corridor as narrow as the passage) is itself as large as a room; the vanishing part
then becomes a *residual* core of its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from elvira_pddl.anchoring.params import SegmentationParams


@dataclass
class Level:
    """The connected components of ``{d >= value}``: per-component statistics (bounding boxes in ``stats``, one
    pixel of each component in ``seed``), not the label image: ``components`` labels any window again."""

    value: float
    stats: np.ndarray
    area: np.ndarray
    opening: np.ndarray
    peak: np.ndarray
    seed: np.ndarray
    children: list[list[int]] = field(default_factory=list)

    def window(self, node: int) -> tuple[slice, slice]:
        """The bounding box of component ``node``."""
        x, y, w, h = (int(v) for v in self.stats[node, :4])
        return slice(y, y + h), slice(x, x + w)

    def components(self, dist: np.ndarray, window: tuple[slice, slice], nodes: list[int]) -> np.ndarray:
        """Label image of ``window``: ``i + 1`` on the pixels of component ``nodes[i]``, 0 elsewhere. A component
        lies in its bounding box and is connected there, so labelling a window that holds it finds it whole."""
        count, sub = cv2.connectedComponents((dist[window] >= self.value).astype(np.uint8), connectivity=8,
                                             ltype=cv2.CV_32S)
        lut = np.zeros(count, np.int32)
        for i, node in enumerate(nodes):
            lut[sub[self.seed[node, 0] - window[0].start, self.seed[node, 1] - window[1].start]] = i + 1
        return lut[sub]


@dataclass(frozen=True)
class Core:
    """A seed of one room: a mask over a window of the grid, made at level ``level``."""

    level: int
    window: tuple[slice, slice]
    mask: np.ndarray

    def paint(self, target: np.ndarray, value: int) -> None:
        """Write ``value`` into ``target`` where this core lies (only on unlabelled pixels)."""
        sub = target[self.window]
        sub[self.mask & (sub == 0)] = value


def level_values(peak: float, params: SegmentationParams) -> list[float]:
    """Levels from the door half-width up to ``peak``, ``level_step`` apart or 5 % apart when that is more."""
    values = []
    value = params.door_halfwidth
    while value < peak:
        values.append(value)
        value += max(params.level_step, 0.05 * value)
    return values


def _seeds(sub: np.ndarray, stats: np.ndarray, top: int, left: int) -> np.ndarray:
    """(row, col) of one pixel of every component of the label image ``sub`` (offset by ``top``, ``left``): the
    first of its top row."""
    seed = np.zeros((len(stats), 2), np.int64)
    for node in range(1, len(stats)):
        x, y, w = (int(v) for v in stats[node, :3])
        row = sub[y - top, x - left : x - left + w]
        seed[node] = y, x + int(np.argmax(row == node))
    return seed


def build_levels(dist: np.ndarray, cell: float, params: SegmentationParams) -> list[Level]:
    """Label every level set of ``dist`` (metres, on a grid of ``cell`` metres) and link parents to children.

    Only the statistics of every level are kept; one label image at a time is alive (in the window of the rows
    and columns that reach the level), so that memory does not grow with the number of levels."""
    levels: list[Level] = []
    erode = np.ones((3, 3), np.uint8)
    row_peak, col_peak = dist.max(axis=1), dist.max(axis=0)
    below: tuple[np.ndarray, int, int] | None = None  # the previous level's label image and its offset
    highest = float(dist.max())
    for value in level_values(min(highest, params.passage_max), params):
        # the level set lies in the rows and columns that reach the level: label only that window
        rows, cols = np.flatnonzero(row_peak >= value), np.flatnonzero(col_peak >= value)
        top, left = max(0, int(rows[0]) - 1), max(0, int(cols[0]) - 1)
        inside = (dist[top : int(rows[-1]) + 2, left : int(cols[-1]) + 2] >= value).astype(np.uint8)
        count, sub, stats, _ = cv2.connectedComponentsWithStats(inside, connectivity=8, ltype=cv2.CV_32S)
        rim = (inside > 0) & (cv2.erode(inside, erode, borderType=cv2.BORDER_CONSTANT, borderValue=0) == 0)
        perimeter = np.bincount(sub[rim], minlength=count) * cell
        area = stats[:, cv2.CC_STAT_AREA] * cell * cell
        # Steiner's formula for the area swept by the discs (exact for convex components).
        opening = area + perimeter * value + math.pi * value * value
        peak = np.full(count, value + params.level_step)
        seed = _seeds(sub, stats, 0, 0)
        seed[:, 0] += top
        seed[:, 1] += left
        stats[:, cv2.CC_STAT_LEFT] += left
        stats[:, cv2.CC_STAT_TOP] += top
        level = Level(value, stats, area, opening, peak, seed)
        if below is not None:
            lower_labels, lower_top, lower_left = below
            lower = levels[-1]
            lower.children = [[] for _ in range(len(lower.area))]
            for child in range(1, count):
                lower.children[int(lower_labels[seed[child, 0] - lower_top, seed[child, 1] - lower_left])].append(child)
        levels.append(level)
        below = (sub, top, left)
    if levels:
        levels[-1].children = [[] for _ in range(len(levels[-1].area))]
        if highest > params.passage_max and below is not None:
            # the levels stop at the widest passage: the spaces left there get their widest disc measured
            sub, top, left = below
            top_level = levels[-1]
            for node in range(1, len(top_level.area)):
                window = top_level.window(node)
                local = (slice(window[0].start - top, window[0].stop - top),
                         slice(window[1].start - left, window[1].stop - left))
                top_level.peak[node] = max(top_level.peak[node], float(dist[window][sub[local] == node].max()))
    for lower, upper in zip(reversed(levels[:-1]), reversed(levels[1:])):
        for node, kids in enumerate(lower.children):
            if kids:
                lower.peak[node] = max(upper.peak[kid] for kid in kids)
    return levels


class CoreSelector:
    """Walks the level tree top-down and returns the room cores."""

    def __init__(self, levels: list[Level], dist: np.ndarray, cell: float, params: SegmentationParams) -> None:
        self.levels = levels
        self.dist = dist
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
        window = self.levels[k0].window(node0)
        return [Core(k0, window, self.levels[k0].components(self.dist, window, [node0]) > 0)]

    def _residual(self, k_root: int, root: int, k: int, rooms: list[int]) -> Core | None:
        """The part of the root component that the rooms' discs do not reach, if some piece is room-sized."""
        window = self.levels[k_root].window(root)
        radius = math.ceil(self.levels[k].value / self.cell) + 1
        # the rooms are parts of the root component, so they lie in its window too; the cells their discs reach
        # are those within ``radius`` of them (a distance transform: its cost does not grow with the radius)
        rooms_mask = self.levels[k].components(self.dist, window, rooms) > 0
        reach = cv2.distanceTransform((~rooms_mask).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        covered = (reach <= radius).astype(np.uint8)
        inside = self.levels[k_root].components(self.dist, window, [root]) > 0
        rest = (inside & (covered == 0)).astype(np.uint8)
        count, pieces, stats, _ = cv2.connectedComponentsWithStats(rest, connectivity=8)
        big = [i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] * self.cell**2 >= self.params.min_room_area]
        if not big:
            return None
        return Core(k, window, np.isin(pieces, big))
