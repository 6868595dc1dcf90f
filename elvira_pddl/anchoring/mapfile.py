"""From a map file to an anchored map (rooms, places, doors), and the room around a point of it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from elvira_pddl.anchoring.gridmap import IMAGE_SUFFIXES, load_map
from elvira_pddl.anchoring.places import AnchoredMap, anchor_places
from elvira_pddl.anchoring.rooms import segment_rooms
from elvira_pddl.errors import UsageError


def anchor_map_file(map_path: Path, resolution: float | None) -> AnchoredMap:
    """Load a map (YAML, or bare image with ``resolution``), segment it and anchor its places."""
    is_image = map_path.suffix.lower() in IMAGE_SUFFIXES
    if is_image and resolution is None:
        raise UsageError(f"{map_path}: a bare image needs --resolution (metres per pixel)")
    if not is_image and resolution is not None and map_path.suffix.lower() in (".yaml", ".yml"):
        raise UsageError("--resolution is only for bare images; a map YAML gives its own")
    grid = load_map(map_path, resolution)
    return anchor_places(grid, segment_rooms(grid))


def room_near(labels: np.ndarray, row: int, col: int, radius: int) -> int:
    """The room at (row, col), or the most common room within ``radius`` pixels (boxes stand on obstacles)."""
    top, left = max(0, row - radius), max(0, col - radius)
    window = labels[top : row + radius + 1, left : col + radius + 1]
    if window.size == 0:
        return 0
    if 0 <= row < labels.shape[0] and 0 <= col < labels.shape[1] and labels[row, col]:
        return int(labels[row, col])
    counts = np.bincount(window.ravel())
    counts[0] = 0
    return int(np.argmax(counts)) if counts.any() else 0
