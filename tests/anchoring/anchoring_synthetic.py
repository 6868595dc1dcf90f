"""Synthetic maps and camera frames drawn with OpenCV, with known rooms, doors and box positions."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from elvira_pddl.anchoring.boxes import Camera
from elvira_pddl.anchoring.gridmap import OccupancyGrid

RES = 0.05
IPA_MAPS = Path(__file__).resolve().parents[2] / ".." / "shared" / "maps" / "ipa"


@dataclass(frozen=True)
class Office:
    """A drawn office: the map image (255 free, 0 wall), its grid, room interior points and door centres (m)."""

    image: np.ndarray
    grid: OccupancyGrid
    rooms: dict[str, tuple[float, float]]
    doors: dict[tuple[str, str], tuple[float, float]]


def _px(value: float) -> int:
    return round(value / RES)


def draw_office() -> Office:
    """16 x 12 m: rooms A, B, C on top, a 2 m corridor, room D below; 0.9 m doors; C opens only into B.

    Coordinates in metres from the image's top-left corner, y downwards (the grid's world frame has y up).
    """
    image = np.zeros((_px(12), _px(16)), np.uint8)
    cv2.rectangle(image, (_px(0.5), _px(0.5)), (_px(15.5), _px(11.5)), 255, -1)
    wall = 3  # 0.15 m

    def hline(y: float, x0: float, x1: float) -> None:
        cv2.rectangle(image, (_px(x0), _px(y) - 1), (_px(x1), _px(y) + wall - 2), 0, -1)

    def vline(x: float, y0: float, y1: float) -> None:
        cv2.rectangle(image, (_px(x) - 1, _px(y0)), (_px(x) + wall - 2, _px(y1)), 0, -1)

    def door_h(y: float, x: float) -> None:
        cv2.rectangle(image, (_px(x - 0.45), _px(y) - 1), (_px(x + 0.45), _px(y) + wall - 2), 255, -1)

    def door_v(x: float, y: float) -> None:
        cv2.rectangle(image, (_px(x) - 1, _px(y - 0.45)), (_px(x) + wall - 2, _px(y + 0.45)), 255, -1)

    hline(6.5, 0.5, 15.5)
    hline(8.5, 0.5, 15.5)
    vline(6.5, 0.5, 6.5)
    vline(11.0, 0.5, 6.5)
    door_h(6.5, 3.5)
    door_h(6.5, 8.75)
    door_v(11.0, 3.5)
    door_h(8.5, 12.0)
    grid = OccupancyGrid(free=image >= 250, resolution=RES, origin=(0.0, 0.0, 0.0), source="office")

    def world(x: float, y: float) -> tuple[float, float]:
        return x, 12.0 - y

    rooms = {"A": world(3.5, 3.5), "B": world(8.75, 3.5), "C": world(13.25, 3.5),
             "corridor": world(8.0, 7.5), "D": world(8.0, 10.0)}
    doors = {("A", "corridor"): world(3.5, 6.55), ("B", "corridor"): world(8.75, 6.55),
             ("B", "C"): world(11.05, 3.5), ("D", "corridor"): world(12.0, 8.55)}
    return Office(image, grid, rooms, doors)


@dataclass(frozen=True)
class SceneBox:
    """A cube on the floor at world (x, y) (metres) of colour ``bgr``."""

    x: float
    y: float
    bgr: tuple[int, int, int]


def render_frame(
    camera: Camera,
    pose: tuple[float, float, float],
    boxes: list[SceneBox],
    occluders: list[tuple[int, int, int, int]] = (),
    size: tuple[int, int] = (480, 640),
) -> np.ndarray:
    """A grey-floor camera image of ``boxes`` seen from ``pose``, with grey occluder rectangles on top."""
    image = np.full((size[0], size[1], 3), (120, 110, 100), np.uint8)
    image[: int(camera.cy)] = (200, 190, 180)
    x, y, theta = pose
    cam_x, cam_y = x + camera.forward * math.cos(theta), y + camera.forward * math.sin(theta)
    c, s = math.cos(theta), math.sin(theta)
    for box in sorted(boxes, key=lambda b: -math.hypot(b.x - cam_x, b.y - cam_y)):
        dx, dy = box.x - cam_x, box.y - cam_y
        ahead, right = c * dx + s * dy, s * dx - c * dy
        if ahead <= camera.box_size:
            continue
        shrink = 1.0 - 0.5 * camera.box_size / math.hypot(ahead, right)
        ahead, right = ahead * shrink, right * shrink
        u = camera.cx + camera.fx * right / ahead
        half = camera.fx * 0.5 * camera.box_size / ahead
        bottom = camera.cy + camera.fy * camera.height / ahead
        top = camera.cy + camera.fy * (camera.height - camera.box_size) / ahead
        cv2.rectangle(image, (round(u - half), round(top)), (round(u + half), round(bottom)), box.bgr, -1)
    for ox, oy, ow, oh in occluders:
        cv2.rectangle(image, (ox, oy), (ox + ow, oy + oh), (90, 90, 90), -1)
    return image
