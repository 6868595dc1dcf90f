"""Doorways in wall lines and corridor cuts: the local geometry of an opening between two spaces.

A *doorway* is an opening in a wall: a short stretch of free space between two wall pieces, at most a wall
thick, beyond which the space on **both** sides extends past the opening's ends (the wall continues beside the
opening on both sides: door jambs). A cut straight across a corridor is no doorway: on both sides the walls run
on along the corridor and the free space keeps the width of the cut.

The test is the *extent* of the free space at ``jamb_offset`` metres from the opening (the set of free pixels at
that distance, on one side): a cut across a corridor sees the corridor's width, about the opening's length; a
doorway sees the opening plus about the offset past each jamb. The space on a side *widens* when that extent
exceeds the opening's length by ``jamb_extent``.

- ``doorway_lines`` closes doorways in horizontal and vertical walls that are wider than the level tree can
  see (up to ``doorway_max``: double doors, the open front of a cubicle or an office bay): candidates are the
  runs of free pixels of one row (column) between two obstacle pixels at most ``doorway_max`` apart that are at
  most ``wall_thickness`` thick across; a candidate is kept when the space widens on both sides of it, with
  the doorways found before it closed (shortest first) and, in a second round, with all other doorways
  closed. Gaps narrower than ``min_passage`` are holes in a wall and always closed. With ``jamb_corners``, the
  rows across are counted without one ragged corner row at each face of the wall (``is_corner_stack``), so that
  a doorway in a turned wall measures as deep as in the unturned one.
- ``merge_continuations`` merges two segments along a border (at least ``min_passage`` long) that is no
  doorway: the space widens on neither side (the segmentation cut a corridor or an open space where no doorway
  is, typically because the corridor's width changes elsewhere and the level tree made two cores in it; with
  ``jamb_walls``, a side also counts as not widening when, seen from both sides, the space reaches past one end
  of the border only, and less than a jamb's wall would: a bump on a wall such as a pillar joined to it; with
  ``passage_jambs``, also when it reaches past one end only across a passage that keeps the border's width on
  both sides and leads on beyond it on both, a corridor cut where it bends), or it
  does not widen on one side whose segment leads on to others (a corridor meeting a wider one at a junction or
  a corner where its width steps). A dead end entered at its full width (a narrow room, a bay) is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.walls import AlignedFrame, wall_directions

_RING = np.ones((3, 3), np.uint8)


def extent_px(mask: np.ndarray) -> float:
    """Largest distance (pixels) between two pixel centres of ``mask``, plus one pixel; 0 for an empty mask."""
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        return 0.0
    if len(rows) == 1:
        return 1.0
    hull = cv2.convexHull(np.stack([cols, rows], axis=1).astype(np.float32)).reshape(-1, 2)
    diff = hull[:, None, :] - hull[None, :, :]
    return float(np.sqrt((diff**2).sum(axis=-1)).max()) + 1.0


def side_extent(seed: np.ndarray, side: np.ndarray, offset_px: float, dist: np.ndarray | None = None) -> float:
    """Extent (pixels) of the pixels of ``side`` at ``offset_px`` from ``seed`` that ``side`` connects to it.

    Only pixels of ``side`` within ``offset_px`` of the seed and reachable from it through such pixels count, so
    that space behind a thin wall (or another part of the same region) is not seen through the wall. ``dist``
    is ``seed_distance(seed)`` when the caller has it already.
    """
    return extent_px(side_ring(seed, side, offset_px, dist))


def side_ring(seed: np.ndarray, side: np.ndarray, offset_px: float, dist: np.ndarray | None = None) -> np.ndarray:
    """The pixels of ``side`` at ``offset_px`` from ``seed`` (within a pixel and a half) that ``side`` connects
    to it through pixels within ``offset_px`` of it (``side_extent`` measures their extent)."""
    if dist is None:
        dist = seed_distance(seed)
    near = side & (dist <= offset_px)
    grown = (near | (dist <= 1.5)).astype(np.uint8)
    count, parts = cv2.connectedComponents(grown, connectivity=8)
    touching = np.zeros(count, bool)
    touching[parts[seed]] = True
    touching[0] = False
    return near & touching[parts] & (dist > offset_px - 1.5)


def end_reach(seed: np.ndarray, ring: np.ndarray) -> tuple[float, float]:
    """How far (pixels) the pixels of ``ring`` reach past each end of the line of pixels ``seed``, measured along
    the line's direction (its principal axis); 0 past an end that they do not pass, (0, 0) for an empty ring."""
    rows, cols = np.nonzero(seed)
    rr, rc = np.nonzero(ring)
    if len(rows) < 2 or len(rr) == 0:
        return 0.0, 0.0
    points = np.stack([rows, cols], axis=1).astype(np.float64)
    centre = points.mean(axis=0)
    axis = np.linalg.svd(points - centre, full_matrices=False)[2][0]
    along = (points - centre) @ axis
    reach = (np.stack([rr, rc], axis=1) - centre) @ axis
    return max(0.0, float(along.min() - reach.min())), max(0.0, float(reach.max() - along.max()))


def jambed(reach: tuple[float, float], offset_px: float, widen_px: float, one_jamb: bool = True) -> bool:
    """Whether the space on one side of an opening, reaching ``reach`` pixels past its two ends at ``offset_px``
    from it, shows door jambs: past both ends by half of ``widen_px`` (a wall on both sides of the opening), or
    past one end by at least ``offset_px - widen_px / 2`` (the jamb's wall runs on beside the space for the whole
    offset, as a partition does beside a door in a room's corner; not when ``one_jamb`` is false: across a
    corridor's bend the outer wall runs on past one end as a jamb's would). A bump on a wall (a pillar or a bin
    joined to it, a cabinet) lets the space reach past one end by its own depth only."""
    return min(reach) >= widen_px / 2 or (one_jamb and max(reach) >= offset_px - widen_px / 2)


def seed_distance(seed: np.ndarray) -> np.ndarray:
    """Distance (pixels) of every pixel of the window to the nearest pixel of ``seed``."""
    return cv2.distanceTransform((~seed).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def row_gaps(obstacle: np.ndarray, max_gap: int) -> np.ndarray:
    """Free pixels lying between two obstacle pixels of their row at most ``max_gap`` free pixels apart: the
    free pixels that a horizontal opening of length ``max_gap + 1`` removes (runs reaching the map's left or
    right edge are no gaps: the edges are padded with free space)."""
    free = (~obstacle).astype(np.uint8)
    pad = max_gap + 1
    padded = cv2.copyMakeBorder(free, 0, 0, pad, pad, cv2.BORDER_CONSTANT, value=1)
    opened = cv2.morphologyEx(padded, cv2.MORPH_OPEN, np.ones((1, max_gap + 1), np.uint8))[:, pad:-pad]
    return (free > 0) & (opened == 0)


#: A row at a face of a wall (the first or last of a stack of gap rows) is a jamb's corner when its run is more
#: than this many pixels longer than the stack's median run: one pixel of resampling or scan noise at each end.
_CORNER_EXCESS = 2


Piece = tuple[int, int, int, int, np.ndarray]


def gap_pieces(gaps: np.ndarray, thin: np.ndarray, thick: int, corners: bool) -> list[Piece]:
    """The connected pieces (``x, y, w, h`` of the bounding box and the piece's mask in it) of the thin row gaps
    ``thin`` and, with ``corners``, of the stacks that ``is_corner_stack`` admits as well: stacks of ``gaps``
    up to ``thick`` + 2 rows deep, each whole in place of the thin pieces it holds."""
    if not corners:
        return _pieces(thin)
    deep = np.ones((thick + 3, 1), np.uint8)
    relaxed = gaps & ~(cv2.morphologyEx(gaps.astype(np.uint8), cv2.MORPH_OPEN, deep) > 0)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(relaxed.astype(np.uint8), connectivity=8)
    deeper = np.zeros(count, bool)
    deeper[labels[relaxed & ~thin]] = True
    found: list[Piece] = []
    for piece in range(1, count):
        x, y, w, h = (int(v) for v in stats[piece, :4])
        window = (slice(y, y + h), slice(x, x + w))
        mask = labels[window] == piece
        if not deeper[piece] or is_corner_stack(mask, thick):
            found.append((x, y, w, h, mask))
        else:
            found.extend((x + px, y + py, pw, ph, part) for px, py, pw, ph, part in _pieces(thin[window] & mask))
    return found


def _pieces(mask: np.ndarray) -> list[Piece]:
    """The 8-connected pieces of ``mask`` (``x, y, w, h`` of the bounding box and the piece's mask in it)."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    found: list[Piece] = []
    for piece in range(1, count):
        x, y, w, h = (int(v) for v in stats[piece, :4])
        found.append((x, y, w, h, labels[y : y + h, x : x + w] == piece))
    return found


def is_corner_stack(mask: np.ndarray, thick: int) -> bool:
    """Whether a stack of row gaps (``mask``: free pixels between two obstacle pixels of their row, in its
    bounding box) is at most ``thick`` rows deep without its corner rows: at each face of the wall, an end row
    whose run is more than ``_CORNER_EXCESS`` pixels longer than the stack's median run (the row passes the
    ragged corners of the jambs, which a turned frame's resampling or a scan adds to a wall's faces; unturned
    and clean, the jambs' corners are square and the stack is as deep as the wall), when the other rows keep
    the median run within ``_CORNER_EXCESS`` (an opening keeps its width through a wall: a funnel or a passage
    that widens is none). A cross-section of a corridor or a passage keeps its run up to its ends, so it is
    not shortened."""
    runs = mask.sum(axis=1)
    median = float(np.median(runs))
    keep = np.ones(len(runs), bool)
    keep[0] = runs[0] <= median + _CORNER_EXCESS
    keep[-1] = runs[-1] <= median + _CORNER_EXCESS
    if np.abs(runs[keep] - median).max() > _CORNER_EXCESS:
        return False
    return bool(mask[keep].sum(axis=0).max() <= thick)


@dataclass(frozen=True)
class Doorways:
    """The pixels that close a map's wall openings: ``lines`` all of them, ``doors`` the doorways alone (the
    openings at least ``min_passage`` long; the rest are holes in walls)."""

    lines: np.ndarray
    doors: np.ndarray


def doorway_lines(space: np.ndarray, resolution: float, params: SegmentationParams) -> np.ndarray:
    """Pixels of ``space`` that close the doorways of its walls (``find_doorways``)."""
    return find_doorways(space, resolution, params).lines


def find_doorways(space: np.ndarray, resolution: float, params: SegmentationParams) -> Doorways:
    """The doorways of the walls of ``space``: of the walls of every direction that ``wall_directions`` finds,
    each in the frame where those walls are horizontal and vertical (the walls of the strongest direction
    first; the doorways found there stay closed for the next)."""
    lines = np.zeros(space.shape, bool)
    doors = np.zeros(space.shape, bool)
    if params.doorway_max <= 0 or params.jamb_offset <= 0:
        return Doorways(lines, doors)
    directions = wall_directions(space, params.jamb_offset / resolution, params.wall_share) or [0.0]
    for angle in directions:
        if abs(angle) < params.aligned_angle:
            found = axis_doorways(space & ~lines, resolution, params)
            lines |= found.lines
            doors |= found.doors
            continue
        frame = AlignedFrame.turning(space.shape, angle)
        found = axis_doorways(frame.to_canvas(space & ~lines), resolution, params)
        lines |= frame.from_canvas(found.lines) & space
        doors |= frame.from_canvas(found.doors) & space
    return Doorways(lines, doors)


def axis_doorway_lines(space: np.ndarray, resolution: float, params: SegmentationParams) -> np.ndarray:
    """Pixels of ``space`` that close the doorways of horizontal and vertical walls (``axis_doorways``)."""
    return axis_doorways(space, resolution, params).lines


def axis_doorways(space: np.ndarray, resolution: float, params: SegmentationParams) -> Doorways:
    """The doorways of horizontal and vertical walls of ``space`` (see the module doc).

    Candidates are tested from the shortest up, each with the doorways already found closed: a corridor that
    ends where rooms open off it through side doors no longer widens once those doors are closed, so its
    mouth is no doorway.
    """
    lines = np.zeros(space.shape, bool)
    if params.doorway_max <= 0 or params.jamb_offset <= 0:
        return Doorways(lines, lines.copy())
    max_gap = round(params.doorway_max / resolution)
    thick = max(1, round(params.wall_thickness / resolution))
    offset = params.jamb_offset / resolution
    widen = params.jamb_extent / resolution
    shortest = params.min_passage / resolution
    pad = math.ceil(offset) + 2
    candidates = []
    for transpose in (False, True):
        free = np.ascontiguousarray(space.T) if transpose else space
        gaps = row_gaps(~free, max_gap)
        # a wall is thin across: drop the gaps that belong to runs thicker than a wall (a corridor's width)
        across = np.ones((thick + 1, 1), np.uint8)
        thin = gaps & ~(cv2.morphologyEx(gaps.astype(np.uint8), cv2.MORPH_OPEN, across) > 0)
        for x, y, w, h, mask in gap_pieces(gaps, thin, thick, params.jamb_corners):
            if transpose:
                x, y, w, h, mask = y, x, h, w, mask.T
            along = h if transpose else w
            window = (slice(y, y + h), slice(x, x + w))
            if along < shortest:
                lines[window] |= mask
            else:
                candidates.append((along, transpose, x, y, w, h, mask))
    height, width = space.shape
    candidates.sort(key=lambda c: c[:4])
    tests = []
    for _, transpose, x, y, w, h, mask in candidates:
        r0, r1, c0, c1 = max(0, y - pad), min(height, y + h + pad), max(0, x - pad), min(width, x + w + pad)
        seed = np.zeros((r1 - r0, c1 - c0), bool)
        seed[y - r0 : y - r0 + h, x - c0 : x - c0 + w] = mask
        if transpose:
            cols = np.arange(c0, c1)[None, :]
            halves = (cols < x, cols >= x + w)
        else:
            rows = np.arange(r0, r1)[:, None]
            halves = (rows < y, rows >= y + h)
        # the opening's length: the median run across the wall's thickness (a pixel staircase at the jambs of
        # an oblique or resampled wall makes the outer runs and the diagonal longer)
        runs = mask.sum(axis=0 if transpose else 1)
        needed = float(np.median(runs[runs > 0])) + widen
        tests.append(((slice(r0, r1), slice(c0, c1)), seed, halves, needed, seed_distance(seed)))
    holes = lines.copy()

    def is_doorway(test: tuple, closed: np.ndarray) -> bool:
        window, seed, halves, needed, dist = test
        open_ = space[window] & ~closed[window] & ~seed
        return all(side_extent(seed, open_ & half, offset, dist) >= needed for half in halves)

    accepted = []
    for test in tests:
        if is_doorway(test, lines):
            lines[test[0]] |= test[1]
            accepted.append(test)
    for _ in range(2):  # each doorway again, with all the others closed
        lines = holes.copy()
        for test in accepted:
            lines[test[0]] |= test[1]
        kept = []
        for test in accepted:
            window, seed = test[0], test[1]
            before = lines[window].copy()
            lines[window] &= ~seed  # this one open, all others closed
            if is_doorway(test, lines):
                kept.append(test)
            lines[window] = before
        if len(kept) == len(accepted):
            break
        accepted = kept
    doors = np.zeros(space.shape, bool)
    for test in accepted:
        doors[test[0]] |= test[1]
    return Doorways(holes | doors, doors)


def widest_near(seed: np.ndarray, corner: tuple[int, int], sides: np.ndarray, side: int, clearance: np.ndarray,
                reach: float) -> float:
    """Diameter (pixels) of the widest disc centred in segment ``side`` of ``sides`` within ``reach`` pixels of
    the pixels of ``seed`` (a mask whose top-left pixel is ``corner`` of the map); ``clearance`` is the
    distance of every pixel to the nearest obstacle."""
    rows, cols = np.nonzero(seed)
    rows, cols = rows + corner[0], cols + corner[1]
    pad = math.ceil(reach) + 1
    r0, c0 = max(0, int(rows.min()) - pad), max(0, int(cols.min()) - pad)
    r1, c1 = min(sides.shape[0], int(rows.max()) + pad + 1), min(sides.shape[1], int(cols.max()) + pad + 1)
    local = np.zeros((r1 - r0, c1 - c0), bool)
    local[rows - r0, cols - c0] = True
    near = (sides[r0:r1, c0:c1] == side) & (seed_distance(local) <= reach)
    return 2 * float(clearance[r0:r1, c0:c1][near].max()) if near.any() else 0.0


def merge_continuations(
    labels: np.ndarray,
    borders: dict[tuple[int, int], np.ndarray],
    resolution: float,
    params: SegmentationParams,
    sides: np.ndarray | None = None,
    clearance: np.ndarray | None = None,
) -> np.ndarray:
    """Merge segments (``labels`` > 0) along borders across which the space does not widen on both sides: on
    neither side (a cut across a corridor or an open space), or on one side that leads on to further segments
    (a corridor's side branch or a change of its width; a dead end that keeps the border's width, a narrow room
    or a bay entered at full width, stays a segment of its own).

    ``borders`` maps (a, b) to the (row, col, row, col) pixel pairs of their common border (``border_pairs``).
    The space on each side is measured in ``sides`` (``labels`` with the ignored furniture labelled too, so
    that a chair by a door does not hide the room beyond it), ``labels`` when not given. ``clearance`` (the
    distance of every pixel to the nearest obstacle, in pixels), when given, bounds the one-sided merge: the side
    that widens must be a branch of about the same width, not a hall, so the border must be at least
    ``narrowing`` times the widest disc's diameter in that side within the border's length of the border (the
    level tree's own test for a passage, ``leveltree.CoreSelector.is_room``) when ``params.branch_width`` is
    set; when ``params.corridor_side`` is set, the side that keeps the border's width must be a corridor of about
    that width: the widest disc in it within the border's length plus ``jamb_offset`` of the border at most the
    border's length over ``narrowing`` (not a hall whose flood ran into a corridor's mouth). With
    ``params.passage_jambs`` and ``clearance``, a border at least ``narrowing`` times the widest disc's diameter
    of both sides within its length, between two segments that both lead on to others, needs jambs past both
    ends to be a doorway (``jambed`` without its one-jamb case).
    """
    sides = labels if sides is None else sides
    if params.jamb_offset <= 0:
        return labels
    offset = params.jamb_offset / resolution
    widen = params.jamb_extent / resolution
    shortest = params.min_passage / resolution
    pad = math.ceil(offset) + 2
    parent = np.arange(int(labels.max()) + 1)

    def root(node: int) -> int:
        while parent[node] != node:
            parent[node] = parent[parent[node]]
            node = int(parent[node])
        return node

    neighbours: dict[int, set[int]] = {}
    for a, b in borders:
        neighbours.setdefault(a, set()).add(b)
        neighbours.setdefault(b, set()).add(a)
    height, width = labels.shape
    for (a, b), pairs in borders.items():
        points = np.concatenate([pairs[:, :2], pairs[:, 2:]])
        r0, c0 = max(0, int(points[:, 0].min()) - pad), max(0, int(points[:, 1].min()) - pad)
        r1, c1 = min(height, int(points[:, 0].max()) + pad + 1), min(width, int(points[:, 1].max()) + pad + 1)
        window = sides[r0:r1, c0:c1]
        border = np.zeros(window.shape, np.uint8)
        border[points[:, 0] - r0, points[:, 1] - c0] = 1
        count, stretches = cv2.connectedComponents(cv2.dilate(border, _RING), connectivity=8)
        for k in range(1, count):
            seed = (border > 0) & (stretches == k)
            length = extent_px(seed)
            if length < shortest or root(a) == root(b):
                continue
            dist = seed_distance(seed)
            rings = [side_ring(seed, window == side, offset, dist) for side in (a, b)]
            narrow = [extent_px(ring) < length + widen for ring in rings]
            # the one-jamb case does not hold across a passage that keeps the border's width on both sides and
            # leads on beyond it on both (a corridor cut where it bends or turns a corner)
            one_jamb = not (params.jamb_walls and params.passage_jambs and clearance is not None
                            and not all(narrow) and len(neighbours[a]) > 1 and len(neighbours[b]) > 1
                            and all(length >= params.narrowing * widest_near(seed, (r0, c0), sides, side, clearance,
                                                                             length) for side in (a, b)))
            if params.jamb_walls and not all(narrow) and not any(
                    jambed(end_reach(seed, ring), offset, widen, one_jamb) for ring in rings):
                # the space widens past a bump on a wall, not past door jambs: a cut, as if it widened nowhere
                narrow = [True, True]
            # a side that keeps the border's width continues the space beyond when it leads on to other
            # segments (a corridor), not when it is a dead end (a narrow room or bay entered at full width)
            leads_on = params.join_branches and any(
                n and len(neighbours[side]) > 1 for n, side in zip(narrow, (a, b))
            )
            if leads_on and clearance is not None and not all(narrow) and params.branch_width:
                wider = b if narrow[0] else a
                leads_on = length >= params.narrowing * widest_near(seed, (r0, c0), sides, wider, clearance, length)
            if leads_on and clearance is not None and not all(narrow) and params.corridor_side:
                kept = a if narrow[0] else b
                reach = length + offset
                leads_on = length >= params.narrowing * widest_near(seed, (r0, c0), sides, kept, clearance, reach)
            if all(narrow) or leads_on:
                parent[root(a)] = root(b)
    if (parent == np.arange(len(parent))).all():
        return labels
    lut = np.array([root(node) for node in range(len(parent))])
    return lut[labels].astype(labels.dtype)
