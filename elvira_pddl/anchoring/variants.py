"""Robustness variants of an occupancy map and its ground truth: what a real scan of the same floor might give.

Every variant takes the free mask of a map (``True`` free), the mask of its ground-truth rooms (``True`` inside
a room, ``False`` on walls, obstacles and the ground truth's door lines), the resolution (m per pixel) and a
``numpy`` random generator, and returns the three transformed. Geometric variants (rotation, resolution)
transform map and ground truth alike; a pixel stays free (inside a room) only when everything it covers was,
as a mapper that marks a cell occupied on any hit would, so thin walls and the ground truth's one-pixel door
lines stay closed. Noise variants (speckle, missing wall pixels, clutter) change the map only: the rooms are
the same.

- ``rotate``: the whole map turned by an angle (degrees) about its centre, on a canvas large enough to hold it;
- ``rescale``: another resolution (0.025-0.1 m per pixel from the benchmark's 0.05);
- ``speckle``: isolated occupied pixels in free space (false hits, people's legs) and ragged walls (free pixels
  next to a wall turned occupied);
- ``missing_wall``: short gaps in the walls between spaces where the laser saw nothing (glass, dark surfaces);
- ``clutter``: furniture: free-standing tables and chairs, and desks and shelves against walls, each leaving a
  person-wide passage around it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from elvira_pddl.anchoring.walls import AlignedFrame

Masks = tuple[np.ndarray, np.ndarray, float]
_FULL = 1.0 - 1e-4


def _all_covered(values: np.ndarray) -> np.ndarray:
    """Interpolated coverage -> True only where everything covered was True."""
    return values >= _FULL


def rotate(free: np.ndarray, rooms: np.ndarray, resolution: float, angle: float) -> Masks:
    """Both masks turned by ``angle`` degrees (counter-clockwise on the screen) on a canvas that holds the
    whole map (``AlignedFrame.turning``)."""
    frame = AlignedFrame.turning(free.shape, angle)
    return frame.to_canvas(free), frame.to_canvas(rooms), resolution


def rescale(free: np.ndarray, rooms: np.ndarray, resolution: float, target: float) -> Masks:
    """Both masks at ``target`` metres per pixel: finer by pixel repetition, coarser by area coverage."""
    scale = resolution / target
    size = (max(1, round(free.shape[1] * scale)), max(1, round(free.shape[0] * scale)))

    def resize(mask: np.ndarray) -> np.ndarray:
        if scale >= 1:
            return cv2.resize(mask.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST) > 0
        return _all_covered(cv2.resize(mask.astype(np.float32), size, interpolation=cv2.INTER_AREA))

    return resize(free), resize(rooms), target


def speckle(free: np.ndarray, rooms: np.ndarray, resolution: float, rng: np.random.Generator,
            per_m2: float = 0.5, ragged: float = 0.05) -> Masks:
    """``per_m2`` isolated occupied pixels per m² of free space, and a share ``ragged`` of the free pixels next
    to a wall turned occupied."""
    out = free.copy()
    ys, xs = np.nonzero(free)
    count = rng.poisson(per_m2 * len(ys) * resolution**2)
    pick = rng.choice(len(ys), size=min(count, len(ys)), replace=False)
    out[ys[pick], xs[pick]] = False
    edge = free & (cv2.erode(free.astype(np.uint8), np.ones((3, 3), np.uint8)) == 0)
    ey, ex = np.nonzero(edge)
    hit = rng.random(len(ey)) < ragged
    out[ey[hit], ex[hit]] = False
    return out, rooms, resolution


def missing_wall(free: np.ndarray, rooms: np.ndarray, resolution: float, rng: np.random.Generator,
                 per_m: float = 0.25, gap: float = 0.2, thin: float = 0.35) -> Masks:
    """Gaps of about ``gap`` metres cleared in walls thinner than ``thin`` metres (walls between two spaces,
    not the unknown outside of the map) at ``per_m`` places per metre of wall face: glass and dark surfaces the
    laser does not see."""
    out = free.copy()
    wall = (~free).astype(np.uint8)
    size = max(3, round(thin / resolution) | 1)
    solid = cv2.morphologyEx(wall, cv2.MORPH_OPEN, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size)))
    face = (wall > 0) & (solid == 0) & (cv2.dilate(free.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0)
    fy, fx = np.nonzero(face)
    count = rng.poisson(per_m * len(fy) * resolution)
    pick = rng.choice(len(fy), size=min(count, len(fy)), replace=False)
    radius = max(1, round(gap / 2 / resolution))
    holes = np.zeros(free.shape, np.uint8)
    for y, x in zip(fy[pick], fx[pick]):
        cv2.circle(holes, (int(x), int(y)), radius, 1, -1)
    out |= (holes > 0) & (solid == 0)
    return out, rooms, resolution


@dataclass(frozen=True)
class _Item:
    """A piece of furniture: depth x length in metres, and whether it stands against a wall."""

    depth: tuple[float, float]
    length: tuple[float, float]
    against_wall: bool


_ITEMS = (
    _Item((0.4, 0.5), (0.4, 0.5), False),  # chairs, bins
    _Item((0.7, 1.0), (1.2, 2.0), False),  # tables
    _Item((0.4, 0.8), (0.8, 2.0), True),  # desks, shelves, cabinets
)


def clutter(free: np.ndarray, rooms: np.ndarray, resolution: float, rng: np.random.Generator,
            share: float = 0.04, passage: float = 0.6) -> Masks:
    """Furniture covering about ``share`` of the free space: axis-parallel rectangles of the ``_ITEMS`` kinds
    that leave ``passage`` metres free around them (on the room side only for those against a wall, which
    stand against a wall along their whole length, never across a door)."""
    out = free.copy()
    rows, cols = free.shape
    target = share * free.sum()
    margin = round(passage / resolution)
    covered, tries = 0, 0
    ys, xs = np.nonzero(free)
    while covered < target and tries < 20000:
        tries += 1
        item = _ITEMS[int(rng.integers(len(_ITEMS)))]
        d = max(1, round(rng.uniform(*item.depth) / resolution))
        n = max(1, round(rng.uniform(*item.length) / resolution))
        h, w = (d, n) if rng.random() < 0.5 else (n, d)
        k = int(rng.integers(len(ys)))
        r0, c0 = int(ys[k]) - h // 2, int(xs[k]) - w // 2
        side = int(rng.integers(4)) if item.against_wall else -1
        if side >= 0:
            r0, c0 = _against_wall(out, r0, c0, h, w, side)
        if r0 < 1 or c0 < 1 or r0 + h >= rows - 1 or c0 + w >= cols - 1:
            continue
        top, bottom = max(0, r0 - margin), min(rows, r0 + h + margin)
        left, right = max(0, c0 - margin), min(cols, c0 + w + margin)
        # the room side of the item must be free; the side it was pushed to is the wall
        if side == 0:
            top = r0
        elif side == 1:
            bottom = r0 + h
        elif side == 2:
            left = c0
        elif side == 3:
            right = c0 + w
        if not out[top:bottom, left:right].all():
            continue
        if side >= 0 and out[_beyond(r0, c0, h, w, side)].any():
            continue  # against a wall along its whole length, not across a door

        out[r0 : r0 + h, c0 : c0 + w] = False
        covered += h * w
    return out, rooms, resolution


def _beyond(r0: int, c0: int, h: int, w: int, side: int) -> tuple[slice, slice]:
    """The row or column just beyond the rectangle's ``side`` (0 up, 1 down, 2 left, 3 right)."""
    if side == 0:
        return slice(r0 - 1, r0), slice(c0, c0 + w)
    if side == 1:
        return slice(r0 + h, r0 + h + 1), slice(c0, c0 + w)
    if side == 2:
        return slice(r0, r0 + h), slice(c0 - 1, c0)
    return slice(r0, r0 + h), slice(c0 + w, c0 + w + 1)


def _against_wall(free: np.ndarray, r0: int, c0: int, h: int, w: int, side: int) -> tuple[int, int]:
    """Slide the rectangle from (r0, c0) towards ``side`` (0 up, 1 down, 2 left, 3 right) until it touches an
    obstacle; (-1, -1) when it leaves the map or starts on an obstacle."""
    rows, cols = free.shape
    dr, dc = ((-1, 0), (1, 0), (0, -1), (0, 1))[side]
    for _ in range(max(rows, cols)):
        if r0 < 1 or c0 < 1 or r0 + h >= rows - 1 or c0 + w >= cols - 1:
            return -1, -1
        if not free[r0 : r0 + h, c0 : c0 + w].all():
            return -1, -1
        nr, nc = r0 + dr, c0 + dc
        if not free[nr : nr + h, nc : nc + w].all():
            return r0, c0
        r0, c0 = nr, nc
    return -1, -1


Variant = Callable[[np.ndarray, np.ndarray, float, np.random.Generator], Masks]


def _rotated(angle: float) -> Variant:
    def variant(free: np.ndarray, rooms: np.ndarray, resolution: float, _rng: np.random.Generator) -> Masks:
        return rotate(free, rooms, resolution, angle)

    return variant


def _rescaled(target: float) -> Variant:
    def variant(free: np.ndarray, rooms: np.ndarray, resolution: float, _rng: np.random.Generator) -> Masks:
        return rescale(free, rooms, resolution, target)

    return variant


def standard_variants() -> dict[str, Variant]:
    """The robustness variants of ``bench/segmentation.py --robustness``, by name."""
    variants: dict[str, Variant] = {f"rotate{angle:g}": _rotated(angle) for angle in (7.0, 23.0, 45.0, 61.0)}
    variants.update({f"res{target:g}": _rescaled(target) for target in (0.025, 0.075, 0.1)})
    variants["speckle"] = speckle
    variants["missing_wall"] = missing_wall
    variants["clutter"] = clutter
    return variants
