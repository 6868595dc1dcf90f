"""Which obstacles of a map are furniture: ignored when the rooms are found, so that they fake no passages.

Walls are long and thin (0.1-0.3 m, up to ``wall_thickness`` as a scan draws them) and joined to one another;
furniture stands in a room. An 8-connected obstacle blob that does not touch the map's border is furniture when

- it is *small and compact*: it covers less than ``furniture_area``, its length is under ``furniture_extent``
  and it is less than ``wall_elongation`` times as long as wide (chairs, bins, pillars, small tables; a short
  thin piece of wall between two gaps is elongated, and ignoring it would join the gaps into one wide opening).
  A blob one cell wide counts as two cells wide: its width is not measured (anything up to a cell thick fills
  a row of cells), and on a coarse grid the legs of a table, a cell apart, merge into such a bar of cells,
- or it is *thicker than any wall* and covers less than ``table_area`` (free-standing tables, desks, cabinets):
  no wall is that thick, and a block that large is a room or a building's core.

Length and width are those of the rectangle with the blob's second moments; thickness is twice the largest
distance from a pixel of the blob to its outside.
"""

from __future__ import annotations

import cv2
import numpy as np

from elvira_pddl.anchoring.params import SegmentationParams


def furniture(free: np.ndarray, resolution: float, params: SegmentationParams) -> np.ndarray:
    """The obstacle pixels of ``free`` (True free) that belong to furniture (see the module doc)."""
    count, blobs, stats, _ = cv2.connectedComponentsWithStats((~free).astype(np.uint8), connectivity=8)
    x, y, w, h, area = (stats[:, i] for i in range(5))
    inner = (x > 0) & (y > 0) & (x + w < free.shape[1]) & (y + h < free.shape[0])
    inner[0] = False
    px2 = resolution**2
    small = inner & (area < params.furniture_area / px2)
    if small.any():
        length, width = blob_dimensions(np.where(small[blobs], blobs, 0), count, area)
        # a blob one cell wide has no measured width (anything up to a cell thick fills a row of cells): its
        # elongation is taken against two cells, so that the legs of a table, merged into a bar of cells on a
        # coarse grid, are no piece of wall
        elongated = length >= params.wall_elongation * np.maximum(width, 2)
        small &= (length < params.furniture_extent / resolution) & ~elongated
    thick = params.table_thickness / resolution
    for blob in np.flatnonzero(inner & ~small & (area < params.table_area / px2) & (np.minimum(w, h) > thick)):
        window = (slice(y[blob], y[blob] + h[blob]), slice(x[blob], x[blob] + w[blob]))
        mine = np.pad(blobs[window] == blob, 1).astype(np.uint8)
        depth = cv2.distanceTransform(mine, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        small[blob] = 2 * float(depth.max()) > thick
    return small[blobs]


def blob_dimensions(blobs: np.ndarray, count: int, area: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(length, width) in pixels of every blob of a label image: the sides of the rectangle with the same
    second moments (a straight run of n pixels is n long and 1 wide); ``area`` holds the blobs' pixel counts
    (a blob missing from ``blobs`` is 1 x 1)."""
    rows, cols = np.nonzero(blobs)
    ids = blobs[rows, cols]
    n = np.maximum(area, 1).astype(np.float64)

    def moment(values: np.ndarray) -> np.ndarray:
        return np.bincount(ids, weights=values, minlength=count) / n

    r, c = rows.astype(np.float64), cols.astype(np.float64)
    mr, mc = moment(r), moment(c)
    vrr, vcc, vrc = moment(r * r) - mr**2, moment(c * c) - mc**2, moment(r * c) - mr * mc
    half_trace, det = (vrr + vcc) / 2, vrr * vcc - vrc**2
    root = np.sqrt(np.maximum(half_trace**2 - det, 0.0))
    major, minor = half_trace + root, np.maximum(half_trace - root, 0.0)
    return np.sqrt(12 * major + 1), np.sqrt(12 * minor + 1)
