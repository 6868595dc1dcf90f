"""Where and on what grid a map is segmented: the free area's window, and a working grid no finer than needed.

- ``free_window``: the bounding box of the free pixels with one pixel of obstacle around it (where the map has
  it). Everything outside is obstacle, so distances, gaps in walls and furniture (obstacles that do not reach
  the border) are the same in the window as in the whole map: a map that is mostly unknown space around a
  building is segmented at the building's size.
- ``working_factor``: the integer factor by which the window is pooled before it is segmented. The method's
  rules are in metres and need no grid finer than ``working_resolution`` (its levels are 0.05 m apart, its
  narrowest passage is 0.5 m), so a finer map is pooled to it; a window of more than ``max_work_pixels`` is
  pooled further, to at most ``coarsest_resolution``, on which the method keeps its figures (the benchmark's
  maps at 0.1 m per pixel score as at 0.05 m, see docs/anchoring.md). Larger maps are ``BadInput``.
- ``pool_all``: a cell of the working grid is free only when all its pixels are, as a mapper marking a cell
  occupied on any hit would; walls stay closed.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.errors import BadInput

Window = tuple[slice, slice]


def free_window(free: np.ndarray, align: int = 1) -> Window:
    """The rows and columns of the free pixels, one more on every side where the map has one (the whole map
    when nothing is free); the window starts on a multiple of ``align`` pixels, so that grids sampled or pooled
    every ``align`` pixels from the window's corner fall on the same pixels as from the map's."""
    rows, cols = np.flatnonzero(free.any(axis=1)), np.flatnonzero(free.any(axis=0))
    if not len(rows):
        return slice(0, free.shape[0]), slice(0, free.shape[1])
    top, left = max(0, int(rows[0]) - 1), max(0, int(cols[0]) - 1)
    return (slice(top - top % align, min(free.shape[0], int(rows[-1]) + 2)),
            slice(left - left % align, min(free.shape[1], int(cols[-1]) + 2)))


def working_factor(window: Window, resolution: float, params: SegmentationParams, source: str = "map") -> int:
    """The pooling factor of a window of ``resolution`` metres per pixel (1: the map's own grid)."""
    shape = (window[0].stop - window[0].start, window[1].stop - window[1].start)
    eps = 1e-9

    def work(f: int) -> int:
        return math.ceil(shape[0] / f) * math.ceil(shape[1] / f)

    factor = max(1, math.floor(params.working_resolution / resolution + eps))
    coarsest = max(1, math.floor(params.coarsest_resolution / resolution + eps))
    if work(factor) > params.max_work_pixels:
        # the smallest factor that fits, from the estimate sqrt(pixels / budget) upwards
        factor = max(factor, min(coarsest, math.floor(math.sqrt(shape[0] * shape[1] / params.max_work_pixels))))
        while factor < coarsest and work(factor) > params.max_work_pixels:
            factor += 1
    if work(factor) > params.max_work_pixels:
        raise BadInput(
            f"{source}: the free area spans {shape[1]} x {shape[0]} pixels ({shape[0] * shape[1]:,}); at "
            f"{resolution * factor:g} m per pixel that is {work(factor):,} pixels, more than the "
            f"{params.max_work_pixels:,.0f} this segmentation works on"
        )
    return factor


def pool_all(mask: np.ndarray, factor: int) -> np.ndarray:
    """``mask`` reduced by ``factor``: a cell is true when all its pixels are (pixels past the map's edge are
    false, so a mask smaller than one cell pools to a single false cell)."""
    if factor == 1:
        return mask
    if factor > min(mask.shape):
        # a cell reaches past the edge: only rows (columns) of whole cells can be free
        rows, cols = mask.shape[0] // factor, mask.shape[1] // factor
        out = np.zeros((math.ceil(mask.shape[0] / factor), math.ceil(mask.shape[1] / factor)), bool)
        if rows and cols:
            whole = mask[: rows * factor, : cols * factor].reshape(rows, factor, cols, factor)
            out[:rows, :cols] = whole.all(axis=(1, 3))
        return out
    block = np.ones((factor, factor), np.uint8)
    low = cv2.erode(np.ascontiguousarray(mask).view(np.uint8), block, anchor=(0, 0),
                    borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return np.asarray(low[::factor, ::factor] > 0)


def pool_max(labels: np.ndarray, factor: int) -> np.ndarray:
    """``labels`` (uint16) reduced by ``factor``: a cell holds the largest label of its pixels."""
    if factor == 1:
        return labels
    block = np.ones((factor, factor), np.uint8)
    high = cv2.dilate(labels, block, anchor=(0, 0), borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return np.ascontiguousarray(high[::factor, ::factor])


def repeat(coarse: np.ndarray, factor: int, shape: tuple[int, int]) -> np.ndarray:
    """``coarse`` back on a ``shape`` grid, each cell repeated ``factor`` times along both axes."""
    if factor == 1:
        return coarse
    size = (coarse.shape[1] * factor, coarse.shape[0] * factor)
    return np.ascontiguousarray(cv2.resize(coarse, size, interpolation=cv2.INTER_NEAREST_EXACT)[: shape[0], : shape[1]])
