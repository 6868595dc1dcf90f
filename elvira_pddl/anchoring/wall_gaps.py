"""Gaps in straight wall lines that close off a dead end: rooms entered at (nearly) their full width.

A room that opens onto a corridor at its full width shows no narrowing of the free space and no door jamb:
neither the level tree nor the doorway test (``doorways``) can tell it from a stub of the corridor. What still
marks it is the corridor's wall: it runs on, straight, beside the opening, and the space behind the opening is
a dead end that closing the opening encloses.

``wall_gap_lines`` closes such gaps, for every wall direction in the frame where its walls run along rows and
columns (``walls.AlignedFrame``, as ``doorways.find_doorways`` does):

- a *straight wall piece* is a run of a row (column) of obstacle pixels at most ``wall_thickness`` across from
  free space (a wall's body, not the inside of a large block or of the unknown space around the building), at
  least ``sqrt(min_room_area)`` long: a wall that runs on beside an opening belongs to a neighbouring room or
  to the corridor, so it is at least as long as the side of the smallest room (a desk or a shelf against a wall
  is shorter). Closed doorways and holes count as wall (a corridor's wall continues across its doors);
- a *gap* is the stretch of a row between two straight wall pieces at most twice ``passage_max`` apart (the
  widest passage that may separate two spaces), at most ``wall_thickness`` thick across and at least
  ``min_passage`` long; its free pixels form its *pieces* (a pillar or the end of a partition standing in the
  gap splits it). A piece counts when the free space on one side of it runs along the wall past one of its
  ends, flush with the wall's face: a line across the inside of a room meets the room's own walls, a line set
  back from a wall's face is not in the wall's line;
- with all pieces closed, a gap is closed when a space beside it touches (along at least ``min_passage``)
  pieces of this gap only, lies beside no door (a doorway of ``find_doorways`` between two spaces), covers at
  least ``min_room_area`` and is not alone beside the gap (a dead end that this gap alone opens: a corridor
  branch has doors along it, a room open on two sides touches two gaps), and when the opening is at least
  ``narrowing`` times the diameter of the widest disc in that space: entered at (nearly) its full width; a
  narrower opening is a passage the level tree sees (and a hall behind a wide opening stays open).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from elvira_pddl.anchoring.doorways import Doorways, extent_px, row_gaps
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.walls import AlignedFrame, wall_directions

_RING = np.ones((3, 3), np.uint8)


def wall_gap_lines(space: np.ndarray, doorways: Doorways, resolution: float, params: SegmentationParams
                   ) -> np.ndarray:
    """Pixels of ``space`` (free space, furniture ignored) that close the gaps in straight wall lines behind
    which lies a dead end; ``doorways`` are the openings already closed (``doorways.find_doorways``)."""
    found = np.zeros(space.shape, bool)
    if params.jamb_offset <= 0:
        return found
    directions = wall_directions(space, params.jamb_offset / resolution, params.wall_share) or [0.0]
    for angle in directions:
        open_space = space & ~doorways.lines & ~found
        if abs(angle) < params.aligned_angle:
            found |= axis_wall_gaps(open_space, doorways.doors, resolution, params)
            continue
        frame = AlignedFrame.turning(space.shape, angle)
        canvas = frame.to_canvas(open_space)
        # a door stays a door where it covers any part of a canvas pixel (inside the map)
        doors = ~frame.to_canvas(~doorways.doors) & frame.to_canvas(np.ones(space.shape, bool))
        turned = np.zeros(canvas.shape, bool)
        rows, cols = np.nonzero(canvas.any(axis=1))[0], np.nonzero(canvas.any(axis=0))[0]
        if len(rows):  # the work is done in the bounding box of the free space on the canvas
            box = (slice(max(0, rows[0] - 1), rows[-1] + 2), slice(max(0, cols[0] - 1), cols[-1] + 2))
            turned[box] = axis_wall_gaps(np.ascontiguousarray(canvas[box]), np.ascontiguousarray(doors[box]),
                                         resolution, params)
        found |= frame.from_canvas(turned) & space & ~doorways.lines
    return found


def axis_wall_gaps(open_space: np.ndarray, doorways: np.ndarray, resolution: float, params: SegmentationParams
                   ) -> np.ndarray:
    """Pixels of ``open_space`` closing the gaps of horizontal and vertical wall lines (see the module doc);
    ``doorways`` are the closed doorway pixels."""
    out = np.zeros(open_space.shape, bool)
    pieces, groups = gap_pieces(open_space, resolution, params)
    for gap in dead_end_gaps(open_space, doorways, pieces, groups, resolution, params):
        out.ravel()[pieces[gap]] = True
    return out


def gap_pieces(open_space: np.ndarray, resolution: float, params: SegmentationParams
               ) -> tuple[list[np.ndarray], list[int]]:
    """The gaps of the horizontal and vertical wall lines of ``open_space`` along which the free space runs on
    one side: the flat indices of the free pixels of each connected piece of a gap, and for each piece the
    gap it is part of (a pillar or the end of a partition wall standing in a gap splits it into pieces)."""
    # a wall that runs on beside an opening belongs to a neighbouring room or the corridor: it is at least as
    # long as the side of the smallest room (a desk or a shelf against a wall is shorter)
    wall_px = max(2, round(math.sqrt(params.min_room_area) / resolution))
    max_gap = round(2 * params.passage_max / resolution)
    thick = max(1, round(params.wall_thickness / resolution))
    shortest = params.min_passage / resolution
    band = max(1, round(params.min_passage / resolution))
    obstacle = ~open_space
    pieces: list[np.ndarray] = []
    groups: list[int] = []
    group = 0
    for transpose in (False, True):
        walls = np.ascontiguousarray(obstacle.T) if transpose else obstacle
        free = np.ascontiguousarray(open_space.T) if transpose else open_space
        # the body of a wall: obstacle pixels at most a wall's thickness across from free space (not the
        # inside of a large obstacle block or of the unknown space around the building)
        body = walls & (cv2.dilate(free.view(np.uint8), np.ones((2 * thick + 1, 1), np.uint8)) > 0)
        # an odd kernel: OpenCV's opening with an even one is shifted by a pixel
        straight = cv2.morphologyEx(body.view(np.uint8), cv2.MORPH_OPEN, np.ones((1, wall_px | 1), np.uint8)) > 0
        gaps = row_gaps(straight, max_gap)
        across = np.ones((thick + 1 | 1, 1), np.uint8)
        thin = gaps & ~(cv2.morphologyEx(gaps.view(np.uint8), cv2.MORPH_OPEN, across) > 0)
        count, labels, stats, _ = cv2.connectedComponentsWithStats(thin.view(np.uint8), connectivity=8)
        for piece in range(1, count):
            x, y, w, h = (int(v) for v in stats[piece, :4])
            if w < shortest:
                continue
            window = (slice(y, y + h), slice(x, x + w))
            parts, split, boxes, _ = cv2.connectedComponentsWithStats(
                ((labels[window] == piece) & free[window]).view(np.uint8), connectivity=8)
            group += 1
            for part in range(1, parts):
                px, py, pw, ph = (int(v) for v in boxes[part, :4])
                if not _runs_along(free, x + px, y + py, pw, ph, wall_px, band):
                    continue
                rows, cols = np.nonzero(split == part)
                rows, cols = rows + y, cols + x
                if transpose:
                    rows, cols = cols, rows
                pieces.append(rows * open_space.shape[1] + cols)
                groups.append(group)
    return pieces, groups


def dead_end_gaps(open_space: np.ndarray, doorways: np.ndarray, pieces: list[np.ndarray], groups: list[int],
                  resolution: float, params: SegmentationParams) -> list[int]:
    """The indices of the ``pieces`` of gaps (``groups``: the gap of each) beside which, with all of them
    closed, lies a space that touches pieces of no other gap and no doorway of ``doorways``, covers at least
    ``min_room_area``, is not the only space beside them, and whose widest disc is at most the opening's
    length over ``narrowing`` (entered at nearly its full width)."""
    if not pieces:
        return []
    gap_id = np.zeros(open_space.shape, np.int32)
    for index, flat in enumerate(pieces, start=1):
        gap_id.ravel()[flat] = index
    rest = open_space & (gap_id == 0)
    count, spaces, stats, _ = cv2.connectedComponentsWithStats(rest.view(np.uint8), connectivity=8)
    # the spaces each gap touches along at least ``min_passage`` (a space that meets a gap at a corner only does
    # not lie beside it), and the gaps each space touches so
    contact = _contacts(gap_id, len(pieces), rest, spaces)
    shortest = params.min_passage / resolution
    sides: dict[int, set[int]] = {}
    gaps_of: dict[int, set[int]] = {}
    for (gap, space), pixels in contact.items():
        if pixels >= shortest:
            sides.setdefault(gap, set()).add(space)
            gaps_of.setdefault(space, set()).add(gap)
    at_door = _beside_doors(doorways, rest, spaces, count, shortest)
    min_px = params.min_room_area / resolution**2
    clearance = cv2.distanceTransform(rest.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    found: set[int] = set()
    for space, mine in gaps_of.items():
        if at_door[space] or stats[space, cv2.CC_STAT_AREA] < min_px:
            continue
        if len({groups[gap - 1] for gap in mine}) > 1 or all(len(sides[gap]) < 2 for gap in mine):
            continue
        # entered at (nearly) its full width: the opening is at least ``narrowing`` times the widest disc of the
        # space (a narrower one is a passage the level tree sees)
        flat = np.concatenate([pieces[gap - 1] for gap in mine])
        rows, cols = np.unravel_index(flat, open_space.shape)
        seed = np.zeros((int(rows.max() - rows.min()) + 1, int(cols.max() - cols.min()) + 1), bool)
        seed[rows - rows.min(), cols - cols.min()] = True
        x, y, w, h = (int(v) for v in stats[space, :4])
        widest = float(clearance[y : y + h, x : x + w][spaces[y : y + h, x : x + w] == space].max())
        if extent_px(seed) >= params.narrowing * 2 * widest:
            found |= {gap - 1 for gap in mine}
    return sorted(found)


def _runs_along(free: np.ndarray, x: int, y: int, w: int, h: int, wall_px: int, band: int) -> bool:
    """Whether the free space on one side of the gap in rows ``y``..``y + h - 1``, columns ``x``..``x + w - 1``
    runs along the wall past one of its ends: a band ``band`` rows deep beside the gap holds a connected piece
    of ``free`` that touches the gap and reaches ``wall_px`` beyond its left or its right end, and at least
    half the band's first row is free there, flush with the gap (the corridor whose wall continues beside the
    opening; a line across the inside of a room meets the room's walls, a line set back from a wall's face is
    not in the wall's line)."""
    c0, c1 = max(0, x - wall_px), min(free.shape[1], x + w + wall_px)
    for r0, r1, first in ((y + h, y + h + band, 0), (y - band, y, band - 1)):
        if r0 < 0 or r1 > free.shape[0]:
            continue
        count, parts = cv2.connectedComponents(free[r0:r1, c0:c1].view(np.uint8), connectivity=8)
        if count < 2:
            continue
        touching = set(parts[first, x - c0 : x - c0 + w].tolist()) - {0}
        ends = []
        if c0 == x - wall_px:
            ends.append((parts[:, 0], parts[first, :wall_px]))
        if c1 == x + w + wall_px:
            ends.append((parts[:, -1], parts[first, -wall_px:]))
        for edge, beside in ends:
            if set(edge.tolist()) & touching and 2 * np.count_nonzero(beside) >= len(beside):
                return True
    return False


def _contacts(ids: np.ndarray, top: int, rest: np.ndarray, spaces: np.ndarray) -> dict[tuple[int, int], int]:
    """(piece, space) -> the number of pixels of ``rest`` (labelled ``spaces``) next to that piece of ``ids``
    (1..``top``; 0 elsewhere), 8-connected. A pixel next to two pieces counts for both (the largest and the
    smallest id around it)."""
    largest = cv2.dilate(ids.astype(np.float32), _RING)
    smallest = cv2.erode(np.where(ids > 0, ids, top + 1).astype(np.float32), _RING)
    keys = []
    for neighbour, other in ((largest, None), (smallest, largest)):
        near = rest & (neighbour > 0) & (neighbour <= top)
        if other is not None:
            near &= neighbour != other  # the same piece seen twice
        keys.append(neighbour[near].astype(np.int64) * (int(spaces.max()) + 1) + spaces[near])
    found, counts = np.unique(np.concatenate(keys), return_counts=True)
    base = int(spaces.max()) + 1
    return {(int(k // base), int(k % base)): int(n) for k, n in zip(found, counts)}


def _beside_doors(doorways: np.ndarray, rest: np.ndarray, spaces: np.ndarray, count: int, shortest: float
                  ) -> np.ndarray:
    """For each of the ``count`` labels of ``spaces`` (the connected pieces of ``rest``): whether it lies beside
    a door, a piece of ``doorways`` at least ``shortest`` pixels long between two of the spaces (shorter pieces
    are holes in a wall; a piece with one space beside it closes a ragged wall's notches)."""
    at_door = np.zeros(count, bool)
    at_door[0] = True
    pieces, ids, stats, _ = cv2.connectedComponentsWithStats(doorways.view(np.uint8), connectivity=8)
    if pieces < 2:
        return at_door
    long_enough = np.maximum(stats[:, cv2.CC_STAT_WIDTH], stats[:, cv2.CC_STAT_HEIGHT]) >= math.ceil(shortest)
    long_enough[0] = False
    ids = np.where(long_enough[ids], ids, 0)
    beside: dict[int, set[int]] = {}
    for piece, space in _contacts(ids, pieces - 1, rest, spaces):
        beside.setdefault(piece, set()).add(space)
    for found in beside.values():
        if len(found) >= 2:
            at_door[list(found)] = True
    return at_door
