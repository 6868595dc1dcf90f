"""The robustness variants of a map: geometry changes map and ground truth alike, noise only the map."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from anchoring_synthetic import Office

from elvira_pddl.anchoring.scoring import ground_truth_rooms
from elvira_pddl.anchoring.variants import clutter, missing_wall, rescale, rotate, speckle, standard_variants

RES = 0.05


@pytest.fixture(scope="module")
def masks(office: Office) -> tuple[np.ndarray, np.ndarray]:
    gt = office.image.copy()
    for (x0, y0), (x1, y1) in [((58, 130), (82, 130)), ((163, 130), (187, 130)),
                               ((220, 58), (220, 82)), ((228, 170), (252, 170))]:
        cv2.line(gt, (x0, y0), (x1, y1), 0, 1)  # one-pixel door lines, as the benchmark's ground truth has
    return office.image >= 250, gt > 250


def _rooms(mask: np.ndarray) -> int:
    return int(ground_truth_rooms(mask.astype(np.uint8) * 255).max())


@pytest.mark.parametrize("angle", [7.0, 23.0, 45.0, 61.0])
def test_rotation_keeps_area_and_ground_truth_rooms(masks, angle: float) -> None:
    free, rooms = masks
    turned, turned_rooms, res = rotate(free, rooms, RES, angle)
    assert res == RES
    assert turned.sum() == pytest.approx(free.sum(), rel=0.05)
    assert _rooms(turned_rooms) == _rooms(rooms) == 5  # the one-pixel door lines stay closed


@pytest.mark.parametrize("target", [0.025, 0.075, 0.1])
def test_rescaling_keeps_the_metric_size_and_the_rooms(masks, target: float) -> None:
    free, rooms = masks
    scaled, scaled_rooms, res = rescale(free, rooms, RES, target)
    assert res == target
    assert scaled.shape[0] == round(free.shape[0] * RES / target)
    assert scaled.sum() * target**2 == pytest.approx(free.sum() * RES**2, rel=0.1)
    assert _rooms(scaled_rooms) == 5


@pytest.mark.parametrize("variant", [speckle, missing_wall, clutter], ids=lambda v: v.__name__)
def test_noise_changes_the_map_only_and_is_seeded(masks, variant) -> None:
    free, rooms = masks
    one = variant(free, rooms, RES, np.random.default_rng(4))
    two = variant(free, rooms, RES, np.random.default_rng(4))
    other = variant(free, rooms, RES, np.random.default_rng(5))
    assert np.array_equal(one[0], two[0]) and not np.array_equal(one[0], other[0])
    assert one[1] is rooms and one[2] == RES
    assert not np.array_equal(one[0], free)


def test_missing_wall_gaps_are_in_walls_between_spaces(masks) -> None:
    free, rooms = masks
    holed, _, _ = missing_wall(free, rooms, RES, np.random.default_rng(0), per_m=1.0)
    opened = holed & ~free
    assert opened.any() and not (holed & ~free)[:8].any()  # the unknown outside keeps its edge
    assert not (free & ~holed).any()


def test_clutter_covers_its_share_and_blocks_no_passage(masks) -> None:
    free, rooms = masks
    cluttered, _, _ = clutter(free, rooms, RES, np.random.default_rng(1), share=0.04)
    assert not (cluttered & ~free).any()
    assert (free & ~cluttered).sum() == pytest.approx(0.04 * free.sum(), rel=0.25)
    count = cv2.connectedComponents(free.astype(np.uint8), connectivity=8)[0]
    assert cv2.connectedComponents(cluttered.astype(np.uint8), connectivity=8)[0] == count


def test_standard_variants_cover_rotation_resolution_and_noise() -> None:
    names = list(standard_variants())
    assert [n for n in names if n.startswith("rotate")] == ["rotate7", "rotate23", "rotate45", "rotate61"]
    assert [n for n in names if n.startswith("res")] == ["res0.025", "res0.075", "res0.1"]
    assert {"speckle", "missing_wall", "clutter"} <= set(names)
