"""Large maps made of smaller ones: tiles laid out row by row, every other one mirrored, cut at the canvas's edge.

A mosaic of real maps is a campus of buildings with the structure of real scans, and of known ground truth
when the same layout is applied to the tiles' ground-truth masks. It is how the segmentation is tried on maps
far larger than any single benchmark map (``bench/segmentation.py --large``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def mosaic(tiles: Sequence[np.ndarray], shape: tuple[int, int], gap: int = 0) -> np.ndarray:
    """A ``shape`` mask (False outside the tiles) covered by copies of ``tiles`` in turn, left to right and top
    to bottom, ``gap`` pixels apart; a shelf is as high as its highest tile. The copies are mirrored left-right
    on every other shelf and top-bottom on every other position of a shelf, so that neighbours differ; the last
    row and column of copies are cut at the canvas's edge."""
    if not tiles:
        raise ValueError("a mosaic needs at least one tile")
    rows, cols = shape
    out = np.zeros(shape, dtype=tiles[0].dtype)
    top, index, shelf = 0, 0, 0
    while top < rows:
        left, height, position = 0, 0, 0
        while left < cols:
            tile = tiles[index % len(tiles)]
            index += 1
            if shelf % 2:
                tile = tile[:, ::-1]
            if position % 2:
                tile = tile[::-1, :]
            h, w = min(tile.shape[0], rows - top), min(tile.shape[1], cols - left)
            out[top : top + h, left : left + w] = tile[:h, :w]
            left += tile.shape[1] + gap
            height = max(height, tile.shape[0])
            position += 1
        top += height + gap
        shelf += 1
    return out
