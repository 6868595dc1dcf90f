"""Pictures of an anchored map: rooms in colours with places and connections, and the 16-bit label image."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from elvira_pddl.anchoring.imageio import write_png_atomic
from elvira_pddl.anchoring.places import AnchoredMap

#: BGR colours of the place kinds.
KIND_COLOURS = {"room-centre": (0, 0, 200), "door": (200, 80, 0), "place": (0, 140, 0)}


def room_colours(count: int) -> np.ndarray:
    """``count + 1`` BGR colours: index 0 (no room) light grey, rooms in well-spread light hues."""
    hues = (np.arange(count + 1) * 0.618034 % 1.0 * 179).astype(np.uint8)
    hsv = np.stack([hues, np.full_like(hues, 90), np.full_like(hues, 235)], axis=1)[None]
    colours = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0]
    colours[0] = (215, 215, 215)
    return colours


def render_rooms(anchored: AnchoredMap) -> np.ndarray:
    """BGR picture: obstacles dark, rooms coloured, connections as lines and places as dots."""
    labels = anchored.rooms.labels
    image = room_colours(anchored.rooms.count)[labels]
    image[~anchored.grid.free] = (60, 60, 60)
    world = anchored.world
    if world is None:
        return image
    radius = max(2, round(min(labels.shape) / 250))
    for link in world.connections:
        (ra, ca), (rb, cb) = anchored.pixels[link.a], anchored.pixels[link.b]
        cv2.line(image, (ca, ra), (cb, rb), (90, 90, 90), 1, cv2.LINE_AA)
    for pid, (row, col) in anchored.pixels.items():
        cv2.circle(image, (col, row), radius, KIND_COLOURS[world.places[pid].kind], -1, cv2.LINE_AA)
    return image


def save_render(anchored: AnchoredMap, path: str | Path) -> None:
    """Write ``render_rooms`` as a PNG, atomically."""
    write_png_atomic(path, render_rooms(anchored))


def save_labels(anchored: AnchoredMap, path: str | Path) -> None:
    """Write the segmentation as a 16-bit PNG of the map's size: 0 off the rooms, room k as value k."""
    write_png_atomic(path, anchored.rooms.labels.astype(np.uint16))
