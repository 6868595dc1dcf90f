"""Wall directions of a map and the frame turned to them."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from synthetic_buildings import Canvas, cubicle_building

from elvira_pddl.anchoring.walls import AlignedFrame, wall_directions


def _turned(free: np.ndarray, angle: float) -> np.ndarray:
    return AlignedFrame.turning(free.shape, angle).to_canvas(free)


@pytest.mark.parametrize("angle", [0.0, 3.0, 17.0, 45.0, 61.0])
def test_wall_directions_of_a_turned_map(angle: float) -> None:
    free = cubicle_building().image >= 250
    found = wall_directions(_turned(free, angle), min_wall_px=20, min_share=0.15)
    # turning the map counter-clockwise on the screen by a turns its walls to -a (image y points down)
    expected = (-angle + 45) % 90 - 45
    assert len(found) == 1
    assert abs((found[0] - expected + 45) % 90 - 45) < 0.5  # 2 cm over a 2.2 m opening


def test_a_wing_at_another_angle_is_a_second_direction() -> None:
    canvas = Canvas(30, 30)
    canvas.free(1, 1, 14, 14)
    for y in (4, 7, 10):
        canvas.hwall(y, 1, 14)
    wing = np.zeros_like(canvas.image)
    cv2.rectangle(wing, (20, 20), (240, 240), 255, -1)
    for y in (80, 140):
        cv2.rectangle(wing, (20, y), (240, y + 2), 0, -1)
    frame = AlignedFrame.turning(wing.shape, 30.0)
    turned = frame.to_canvas(wing >= 250)[: canvas.image.shape[0] - 300, : canvas.image.shape[1] - 300]
    free = canvas.image >= 250
    free[300 : 300 + turned.shape[0], 300 : 300 + turned.shape[1]] |= turned
    found = sorted(wall_directions(free, min_wall_px=20, min_share=0.15))
    assert len(found) == 2
    assert abs(found[0] + 30) < 0.5 and abs(found[1]) < 0.5


def test_a_map_without_straight_walls_has_no_direction() -> None:
    free = np.zeros((200, 200), bool)
    cv2.circle(free.view(np.uint8), (100, 100), 9, 1, -1)
    assert wall_directions(free, min_wall_px=20, min_share=0.15) == []


def test_aligned_frame_turns_points_and_masks_back_and_forth() -> None:
    mask = np.zeros((60, 100), bool)
    mask[20:40, 30:70] = True
    frame = AlignedFrame.turning(mask.shape, 30.0)
    canvas = frame.to_canvas(mask)
    row, col = frame.canvas_point(30, 50)
    assert canvas[round(row), round(col)]
    assert canvas.sum() == pytest.approx(mask.sum(), rel=0.15)  # only pixels wholly inside stay
    back = frame.from_canvas(canvas)
    assert back[25:35, 35:65].all() and not back[:10].any()
