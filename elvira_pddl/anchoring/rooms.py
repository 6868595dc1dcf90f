"""Room segmentation of an occupancy grid: doorways, distance-transform level tree, cores, growing, clean-up.

1. Furniture is ignored (``furniture``): small compact obstacles (chairs, bins, pillars, small tables) and
   free-standing ones thicker than a wall (tables, desks), so that it does not fake narrow passages.
2. Doorways in horizontal and vertical walls up to ``doorway_max`` wide are closed (``doorways``): openings at
   most a wall thick beyond which the space widens on both sides; and (``wall_gap_rooms``) gaps in straight wall
   lines behind which lies a dead end entered at its full width (``wall_gaps``).
3. The distance transform ``d`` of the remaining free space (metres) is analysed on a ``analysis_cell`` grid:
   the tree of its level sets ``{d >= L}`` from the door half-width up gives the room *cores* (``leveltree``).
4. The cores are flooded back level by level (from the highest core level down to the door half-width, each
   growing geodesically inside ``{d >= L}``), so that neighbouring rooms meet at the narrowest point between
   them, then grown geodesically into all free space at the map's resolution (up to the closed doorways first).
5. Clean-up: every room keeps its largest connected piece (the rest is grown over where a door-wide disc
   passes first, then across ignored furniture); free space out of reach of every room is an area of its own
   when it covers a robot's footprint (``min_area``), smaller specks join the nearest area, so that every free
   pixel ends in exactly one segment; regions below ``min_fragment_area`` join the neighbour with which they
   share the longest border.
6. Rooms whose common border is no doorway on either side (a cut across a corridor) are merged (``doorways``).

Only OpenCV and numpy array operations run per pixel; Python loops run over levels, components, doorway
candidates, borders and rooms.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage

from elvira_pddl.anchoring.doorways import find_doorways, merge_continuations
from elvira_pddl.anchoring.extent import free_window, pool_all, pool_max, repeat, working_factor
from elvira_pddl.anchoring.furniture import furniture
from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.leveltree import CoreSelector, build_levels
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.wall_gaps import wall_gap_lines
from elvira_pddl.errors import BadInput

_CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.uint8)
_MAX_LABEL = 65535
_RING3 = np.ones((3, 3), np.uint8)
#: ``grow`` works in tiles of this many pixels squared once the growing front touches less than
#: ``_TILED_SHARE`` of them
_TILE = 64
_TILED_SHARE = 0.25


@dataclass
class RoomSegmentation:
    """Room labels of a grid: ``labels[r, c]`` is 0 on obstacles and pixels in no room, else the room 1..count."""

    labels: np.ndarray
    count: int
    resolution: float

    def areas(self) -> np.ndarray:
        """Area of every room in m^2 (index 0: unlabelled pixels)."""
        return np.bincount(self.labels.ravel(), minlength=self.count + 1) * self.resolution**2

    def borders(self) -> dict[tuple[int, int], int]:
        """(room a, room b) with a < b -> number of 4-neighbour pixel pairs on their common border."""
        return {key: len(pairs) for key, pairs in border_pairs(self.labels).items()}


def segment_rooms(grid: OccupancyGrid, params: SegmentationParams | None = None) -> RoomSegmentation:
    """Segment the free space of ``grid`` into rooms.

    The work is done in the free area's bounding box, on a grid pooled to ``working_resolution`` when the map
    is finer (and coarser still, up to ``coarsest_resolution``, when it would exceed ``max_work_pixels``;
    ``extent``); the labels are then carried back to every free pixel of the map (``refine``).
    """
    params = params or SegmentationParams()
    free = np.ascontiguousarray(grid.free, dtype=bool)
    if not free.any():
        raise BadInput(f"{grid.source}: the map has no free space")
    factor = working_factor(free_window(free), grid.resolution, params, grid.source)
    # the window starts where the whole map's working and analysis grids have a cell corner
    window = free_window(free, factor * analysis_step(grid.resolution * factor, params))
    inside = np.ascontiguousarray(free[window])
    if factor == 1:
        sub = segment_free(inside, grid.resolution, params, grid.source)
    else:
        work = pool_all(inside, factor)
        if work.any():
            coarse = segment_free(work, grid.resolution * factor, params, grid.source)
            del work
            sub = refine(coarse, inside, factor, params.min_area / grid.resolution**2)
            del coarse
        else:  # no cell of the working grid is free: the free pixels are specks and slits, no room
            sub = np.zeros(inside.shape, np.uint16)
    labels = np.zeros(free.shape, np.int32)
    labels[window] = sub
    return RoomSegmentation(labels, int(sub.max()), grid.resolution)


def segment_free(free: np.ndarray, res: float, params: SegmentationParams, source: str = "map") -> np.ndarray:
    """The room labels (uint16, 0 on obstacles) of the free mask ``free`` of ``res`` metres per pixel: the method itself (furniture, doorways, level tree, growing,
    clean-up, corridor cuts; see the module doc)."""
    space = free | furniture(free, res, params)
    found = find_doorways(space, res, params)
    lines = found.lines | wall_gap_lines(space, found, res, params) if params.wall_gap_rooms else found.lines
    del found
    open_space = space & ~lines
    del lines
    dist = distance_metres(open_space, res)
    step = analysis_step(res, params)
    coarse = np.ascontiguousarray(dist[::step, ::step])
    cell = res * step
    levels = build_levels(coarse, cell, params)
    cores = CoreSelector(levels, coarse, cell, params).select()
    if len(cores) > _MAX_LABEL:
        raise BadInput(f"{source}: {len(cores)} room cores, more than this segmentation can label")
    seeds = np.zeros(coarse.shape, np.uint16)
    by_level: dict[int, list[int]] = {}
    for index, core in enumerate(cores):
        by_level.setdefault(core.level, []).append(index)
    for k in sorted(by_level, reverse=True):
        if seeds.any():
            grow(seeds, coarse >= levels[k].value)
        for index in by_level[k]:
            cores[index].paint(seeds, index + 1)
    del cores
    if levels and seeds.any():
        # down to the lowest level, so that every core floods the space a door-wide disc reaches from it
        # before any room grows through a door
        grow(seeds, coarse >= levels[0].value)
    del levels, coarse
    labels = repeat(seeds, step, free.shape)
    labels = np.where(open_space, labels, 0).astype(np.uint16)
    del seeds
    grow(labels, open_space)  # rooms meet at the closed doorways ...
    if params.enclosed_areas:
        # space behind closed doorways that walls and doorways enclose and that holds no core is an area of its
        # own (space that walls alone cut off is left to ``tidy`` and ``min_area``)
        doorways = cv2.dilate((space & ~open_space).view(np.uint8), _RING3) > 0
        label_large_pieces(labels, open_space & (labels == 0), params.min_fragment_area / res**2, doorways)
    grow(labels, space)  # ... which then join one of them
    labels[~free] = 0
    wide = dist >= params.door_halfwidth
    clearance = None
    if params.branch_width or params.corridor_side or (params.jamb_walls and params.passage_jambs):
        clearance = np.divide(dist, res, out=dist)  # in pixels, in place: no second float image of the map's size
    del dist
    inside = open_space if params.regrow_inside else None
    labels = tidy(labels, free, params.min_fragment_area / res**2, params.min_area / res**2, wide, space, inside)
    del wide, open_space, inside
    sides = labels.copy()
    grow(sides, space)
    return relabel(merge_continuations(labels, border_pairs(labels), res, params, sides, clearance))


def analysis_step(res: float, params: SegmentationParams) -> int:
    """Pixels of ``res`` metres per cell of the level analysis (``analysis_cell``)."""
    return max(1, round(params.analysis_cell / res))


def label_large_pieces(labels: np.ndarray, unlabelled: np.ndarray, min_area: float,
                       touching: np.ndarray | None = None) -> None:
    """Give each connected piece of ``unlabelled`` that covers at least ``min_area`` pixels (and, when
    ``touching`` is given, has a pixel in it) a new label of its own (an area), in place; the others stay 0."""
    count, pieces, stats, _ = cv2.connectedComponentsWithStats(unlabelled.astype(np.uint8), connectivity=8)
    allowed = np.ones(count, bool)
    if touching is not None:
        allowed[:] = False
        allowed[np.unique(pieces[touching & unlabelled])] = True
    next_label = int(labels.max()) + 1
    for piece in range(1, count):
        if allowed[piece] and stats[piece, cv2.CC_STAT_AREA] >= min_area and next_label <= _MAX_LABEL:
            x, y, w, h = stats[piece, :4]
            window = (slice(y, y + h), slice(x, x + w))
            labels[window][pieces[window] == piece] = next_label
            next_label += 1


def refine(coarse: np.ndarray, free: np.ndarray, factor: int, min_area: float) -> np.ndarray:
    """Labels of every pixel of ``free`` from the labels ``coarse`` of its grid pooled by ``factor``: the free
    pixels of a free cell take its label, the others (next to walls, in cells an obstacle pixel shares) grow
    from them geodesically; free space that no room reaches is an area of its own when it covers ``min_area``
    pixels, smaller specks join the nearest area (as ``tidy`` does at the map's resolution)."""
    labels = repeat(coarse, factor, free.shape)
    labels[~free] = 0
    grow(labels, free)
    unreached = free & (labels == 0)
    if not unreached.any():
        return labels
    label_large_pieces(labels, unreached, min_area)
    specks = free & (labels == 0)
    if specks.any() and labels.any():
        rows, cols = np.nonzero(specks)
        # the nearest area on the pooled grid (new areas included), at a cell's precision
        nearest = nearest_labels(pool_max(labels, factor))
        labels[rows, cols] = nearest[rows // factor, cols // factor]
    return labels


def distance_metres(space: np.ndarray, resolution: float) -> np.ndarray:
    """Euclidean distance (m) of every pixel of ``space`` to the nearest non-space pixel or the map edge."""
    padded = np.pad(space, 1).astype(np.uint8)
    dist: np.ndarray = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    np.multiply(dist, resolution, out=dist)  # in place: no second float image of the map's size
    return dist[1:-1, 1:-1]


def grow(labels: np.ndarray, mask: np.ndarray) -> None:
    """Grow non-zero ``labels`` (uint16, in place) geodesically, 8-connected, into the zero pixels of ``mask``.

    Each step labels the open pixels next to labelled ones with the largest neighbouring label. The steps run
    over the whole grid while the growing front is spread over much of it; then only over the tiles of
    ``_TILE`` pixels that the front reached in the step before and their neighbours (every tile of a step reads
    the labels as they were before the step, so the result is that of whole-grid steps).
    """
    open_ = mask & (labels == 0)
    rows, cols = labels.shape
    while True:
        spread = cv2.dilate(labels, _RING3)
        new = open_ & (spread != 0)
        if not new.any():
            return
        cv2.copyTo(spread, new.view(np.uint8), labels)  # in place, far faster than a masked numpy copy
        np.logical_xor(open_, new, out=open_)
        front = _tiles_hit(new)
        if front.mean() < _TILED_SHARE:
            break
    active = cv2.dilate(front.view(np.uint8), _RING3) > 0
    while active.any():
        steps = []
        for i, j in np.argwhere(active):
            r0, c0 = i * _TILE, j * _TILE
            r1, c1 = min(rows, r0 + _TILE), min(cols, c0 + _TILE)
            todo = open_[r0:r1, c0:c1]
            if not todo.any():
                continue
            top, left = max(0, r0 - 1), max(0, c0 - 1)
            around = labels[top : min(rows, r1 + 1), left : min(cols, c1 + 1)]
            spread = cv2.dilate(around, _RING3)[r0 - top : r1 - top, c0 - left : c1 - left]
            new = todo & (spread != 0)
            if new.any():
                steps.append((i, j, new, spread))
        active[:] = False
        for i, j, new, spread in steps:
            r0, c0 = i * _TILE, j * _TILE
            np.copyto(labels[r0 : r0 + _TILE, c0 : c0 + _TILE], spread, where=new)
            np.logical_xor(open_[r0 : r0 + _TILE, c0 : c0 + _TILE], new, out=open_[r0 : r0 + _TILE, c0 : c0 + _TILE])
            active[max(0, i - 1) : i + 2, max(0, j - 1) : j + 2] = True


def _tiles_hit(mask: np.ndarray) -> np.ndarray:
    """For every tile of ``_TILE`` x ``_TILE`` pixels of ``mask``: whether any of its pixels is set."""
    cols = np.maximum.reduceat(mask.view(np.uint8), np.arange(0, mask.shape[1], _TILE), axis=1)
    return np.maximum.reduceat(cols, np.arange(0, mask.shape[0], _TILE), axis=0) > 0


def border_pairs(labels: np.ndarray) -> dict[tuple[int, int], np.ndarray]:
    """(a, b) with 0 < a < b -> array of (row, col, row, col) of the 4-neighbour pixel pairs between them."""
    rows, cols = labels.shape
    found: list[np.ndarray] = []
    for dr, dc in ((0, 1), (1, 0)):
        a = labels[: rows - dr, : cols - dc]
        b = labels[dr:, dc:]
        r, c = np.nonzero((a != b) & (a > 0) & (b > 0))
        found.append(np.stack([r, c, r + dr, c + dc], axis=1))
    pairs = np.concatenate(found)
    if not len(pairs):
        return {}
    la = labels[pairs[:, 0], pairs[:, 1]].astype(np.int64)
    lb = labels[pairs[:, 2], pairs[:, 3]].astype(np.int64)
    swap = la > lb
    pairs[swap] = pairs[swap][:, [2, 3, 0, 1]]
    key = np.minimum(la, lb) * (int(labels.max()) + 1) + np.maximum(la, lb)
    order = np.argsort(key, kind="stable")
    key, pairs = key[order], pairs[order]
    uniq, start = np.unique(key, return_index=True)
    stop = list(start[1:]) + [len(key)]
    base = int(labels.max()) + 1
    return {(int(k // base), int(k % base)): pairs[s:e] for k, s, e in zip(uniq, start, stop)}


def tidy(
    labels: np.ndarray,
    free: np.ndarray,
    min_fragment: float,
    min_area: float,
    wide: np.ndarray | None = None,
    space: np.ndarray | None = None,
    inside: np.ndarray | None = None,
) -> np.ndarray:
    """Keep each room's largest piece, label every free pixel, merge small regions; relabel 1..n.

    The pieces given up are grown over by the neighbouring rooms first inside ``wide`` (where a door-wide disc
    passes, when given), so that a room does not take a piece of corridor through its door, then inside
    ``inside`` (the free space with the doorways closed, when given: a narrow aisle given up joins the corridor
    it opens into, not the rooms whose doors line it), then through all free space, then across the ignored furniture of ``space`` (a piece cut off by a table belongs to the room
    beyond it). Free space that no room reaches is an area of its own when it covers at least ``min_area``
    pixels (a robot's footprint); smaller specks join the nearest area. Regions under ``min_fragment`` pixels
    that border others join the one with which they share the longest border.
    """
    labels = labels.copy()
    for room, window in enumerate(ndimage.find_objects(labels), start=1):
        if window is None:
            continue
        mine = labels[window] == room
        count, pieces, stats, _ = cv2.connectedComponentsWithStats(mine.astype(np.uint8), connectivity=8)
        if count > 2:
            keep = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
            labels[window][mine & (pieces != keep)] = 0
    if wide is not None:
        grow(labels, free & wide)
    if inside is not None:
        # the rooms grow from inside only: their pixels on the doorway lines do not spread yet
        lines = free & ~inside
        held = labels[lines]
        labels[lines] = 0
        grow(labels, free & inside)
        labels[lines] = np.where(held > 0, held, labels[lines])
    grow(labels, free)
    if space is not None and (free & (labels == 0)).any():
        grow(labels, space)
        labels[~free] = 0
    label_large_pieces(labels, free & (labels == 0), min_area)
    specks = free & (labels == 0)
    if specks.any() and labels.any():
        labels[specks] = nearest_labels(labels)[specks]
    return relabel(_merge_small(labels, min_fragment))


def nearest_labels(labels: np.ndarray) -> np.ndarray:
    """For every pixel, the label of the nearest labelled pixel (Euclidean)."""
    _, index = cv2.distanceTransformWithLabels(
        (labels == 0).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5, labelType=cv2.DIST_LABEL_PIXEL
    )
    # DIST_LABEL_PIXEL numbers the labelled pixels from 1 in raster order
    lut = np.concatenate([[0], labels[labels > 0]]).astype(labels.dtype)
    return lut[index]


def relabel(labels: np.ndarray) -> np.ndarray:
    """The same regions numbered 1..n in the order of their old numbers (0 stays 0)."""
    used = np.flatnonzero(np.bincount(labels.ravel()))
    used = used[used > 0]
    lut = np.zeros(int(labels.max()) + 1, np.uint16)
    lut[used] = np.arange(1, len(used) + 1)
    return lut[labels]


def _merge_small(labels: np.ndarray, min_pixels: float) -> np.ndarray:
    """Merge regions under ``min_pixels`` into the neighbour with the longest common border, smallest first."""
    size = np.bincount(labels.ravel(), minlength=int(labels.max()) + 1).astype(np.int64)
    border: dict[int, dict[int, int]] = {}
    for (a, b), pairs in border_pairs(labels).items():
        border.setdefault(a, {})[b] = len(pairs)
        border.setdefault(b, {})[a] = len(pairs)
    target = np.arange(len(size))
    for room in np.argsort(size):
        if room == 0 or size[room] == 0 or size[room] >= min_pixels:
            continue
        neighbours = border.pop(room, {})
        if not neighbours:
            continue
        into = max(neighbours, key=lambda n: (neighbours[n], -n))
        target[room] = into
        size[into] += size[room]
        size[room] = 0
        for other, length in neighbours.items():
            border[other].pop(room, None)
            if other != into:
                border[into][other] = border[into].get(other, 0) + length
                border[other][into] = border[into][other]
    for room in range(len(target)):
        chain = room
        while target[chain] != chain:
            chain = target[chain]
        target[room] = chain
    return target.astype(np.uint16)[labels]
