"""The directions of a map's walls, and a frame in which they are horizontal and vertical.

Buildings are mostly built at right angles, but a map is rarely drawn aligned with them (a scan starts wherever
the robot stood) and some buildings have a wing at another angle. ``wall_directions`` finds the directions of
the straight stretches of the free space's outline: the outline is simplified to a polygon (``cv2.approxPolyDP``
at a pixel's tolerance, which removes the staircase of an oblique wall), its edges at least ``min_wall`` long
vote with their length for their direction modulo 90 degrees, and the peaks of the votes are the wall
directions. Edges of pixel staircases are not straight stretches, so the estimate is accurate to about 0.1
degree on a rotated map, where the direction of a pixel gradient is biased towards the axes by several degrees.

``AlignedFrame`` turns a mask so that walls of one direction run along rows and columns, on a canvas that
holds the whole map, and turns masks computed there back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

#: Votes are binned every half degree and smoothed over about a degree.
_BINS_PER_DEGREE = 2
_SMOOTH_BINS = 2.0


def wall_directions(free: np.ndarray, min_wall_px: float, min_share: float, separation: float = 15.0) -> list[float]:
    """Wall directions in degrees in [-45, 45), the strongest first: every peak of the length-weighted
    direction votes that holds at least ``min_share`` of all votes and lies at least ``separation`` degrees
    (modulo 90) from a stronger one. Empty when the outline has no straight stretch ``min_wall_px`` long."""
    contours, _ = cv2.findContours(free.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    angles, weights = [], []
    for contour in contours:
        if len(contour) < min_wall_px:
            continue
        corners = cv2.approxPolyDP(contour, 2.0, True).reshape(-1, 2).astype(np.float64)
        step = np.roll(corners, -1, axis=0) - corners
        length = np.hypot(step[:, 0], step[:, 1])
        keep = length >= min_wall_px
        angles.append(np.degrees(np.arctan2(step[keep, 1], step[keep, 0])) % 90.0)
        weights.append(length[keep])
    if not angles or not sum(len(a) for a in angles):
        return []
    angle, weight = np.concatenate(angles), np.concatenate(weights)
    bins = 90 * _BINS_PER_DEGREE
    votes = np.bincount((angle * _BINS_PER_DEGREE).astype(int) % bins, weights=weight, minlength=bins)
    reach = int(3 * _SMOOTH_BINS)
    kernel = np.exp(-0.5 * (np.arange(-reach, reach + 1) / _SMOOTH_BINS) ** 2)
    smooth = np.convolve(np.concatenate([votes[-reach:], votes, votes[:reach]]), kernel, "valid")
    found: list[float] = []
    for peak in np.argsort(-smooth, kind="stable"):
        if smooth[peak] < smooth[peak - 1] or smooth[peak] < smooth[(peak + 1) % bins]:
            continue  # not a local maximum
        centre = peak / _BINS_PER_DEGREE
        if any(abs((centre - f + 45) % 90 - 45) < separation for f in found):
            continue
        offset = (angle - centre + 45) % 90 - 45
        if found and _peak_share(offset, weight) < min_share:
            break
        near = np.abs(offset) <= 1.5
        if not weight[near].sum():
            continue
        # refine: the length-weighted mean direction of the votes within a degree and a half of the peak
        found.append(((centre + float(np.average(offset[near], weights=weight[near])) + 45) % 90) - 45)
    return found


def _peak_share(offset: np.ndarray, weight: np.ndarray) -> float:
    """Share of all votes within three degrees of a direction (``offset``: each vote's angle from it)."""
    return float(weight[np.abs(offset) <= 3.0].sum() / weight.sum())


@dataclass(frozen=True)
class AlignedFrame:
    """A rotation of a ``shape`` grid by ``angle`` degrees onto a canvas that holds all of it."""

    shape: tuple[int, int]
    angle: float
    forward: np.ndarray
    size: tuple[int, int]  # (width, height) of the canvas

    @classmethod
    def turning(cls, shape: tuple[int, int], angle: float) -> AlignedFrame:
        """The frame in which a direction of ``angle`` degrees (image coordinates, y down) runs along rows."""
        rows, cols = shape
        rad = math.radians(angle)
        width = math.ceil(abs(cols * math.cos(rad)) + abs(rows * math.sin(rad))) + 2
        height = math.ceil(abs(cols * math.sin(rad)) + abs(rows * math.cos(rad))) + 2
        # cv2 turns counter-clockwise on the screen for positive angles, which undoes a direction of +angle
        matrix = cv2.getRotationMatrix2D(((cols - 1) / 2, (rows - 1) / 2), angle, 1.0)
        matrix[0, 2] += (width - cols) / 2
        matrix[1, 2] += (height - rows) / 2
        return cls(shape, angle, matrix, (width, height))

    def canvas_point(self, row: float, col: float) -> tuple[float, float]:
        """The (row, col) on the canvas of the grid point (row, col)."""
        x, y = self.forward @ np.array([col, row, 1.0])
        return float(y), float(x)

    def to_canvas(self, mask: np.ndarray) -> np.ndarray:
        """``mask`` turned onto the canvas; a canvas pixel is true only when everything it covers is."""
        out = cv2.warpAffine(mask.astype(np.float32), self.forward, self.size, flags=cv2.INTER_LINEAR,
                             borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
        return out >= 1.0 - 1e-4

    def from_canvas(self, mask: np.ndarray) -> np.ndarray:
        """A canvas mask turned back onto the grid; a grid pixel is true when anything it covers is."""
        out = cv2.warpAffine(mask.astype(np.float32), self.forward, (self.shape[1], self.shape[0]),
                             flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT,
                             borderValue=0.0)
        return out > 1e-4
