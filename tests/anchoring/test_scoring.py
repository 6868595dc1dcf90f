"""The benchmark scoring on tiny synthetic label images with answers worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from elvira_pddl.anchoring.scoring import ground_truth_rooms, score_segmentation
from elvira_pddl.errors import BadInput


def _ground_truth() -> np.ndarray:
    """Two rooms of 20 x 20 = 400 px and 20 x 12 - 1 = 239 px, split by a black doorway line."""
    gt = np.zeros((24, 35), np.uint8)
    gt[1:21, 1:21] = 255
    gt[1:21, 22:34] = 255
    gt[5, 25] = 0  # a speck inside room 2 does not split it
    gt[1:21, 21] = 0
    return gt


def test_ground_truth_rooms_drop_small_regions() -> None:
    gt = _ground_truth()
    gt[23, 0:5] = 255  # a 5 px region, too small, apart from the rooms
    rooms = ground_truth_rooms(gt)
    assert rooms.max() == 2
    assert sorted(np.bincount(rooms.ravel())[1:]) == [239, 400]


def test_perfect_segmentation_scores_one() -> None:
    rooms = ground_truth_rooms(_ground_truth())
    score = score_segmentation(rooms, rooms)
    assert (score.precision, score.recall, score.segments, score.rooms) == (1.0, 1.0, 2, 2)


def test_known_answer_for_a_merged_and_a_split_room() -> None:
    rooms = ground_truth_rooms(_ground_truth())
    labels = np.zeros_like(rooms)
    # segment 1: room 1's left 13 columns (260 px) and room 2's left 5 columns minus the speck (99 px)
    labels[1:21, 1:14] = 1
    labels[1:21, 22:27] = 1
    # segment 2: the rest of room 1 (140 px); segment 3: the rest of room 2 (140 px)
    labels[1:21, 14:21] = 2
    labels[1:21, 27:34] = 3
    labels[rooms == 0] = 0
    score = score_segmentation(labels, rooms)
    assert score.precision == pytest.approx((260 / 359 + 1.0 + 1.0) / 3)
    assert score.recall == pytest.approx((260 / 400 + 140 / 239) / 2)
    assert score.segments == 3


def test_small_segments_are_ignored() -> None:
    rooms = ground_truth_rooms(_ground_truth())
    labels = rooms.copy()
    labels[1:11, 1:11] = 7  # 100 px: not more than 100, ignored as a segment
    score = score_segmentation(labels, rooms)
    assert score.segments == 2
    assert score.precision == 1.0
    assert score.recall == pytest.approx((300 / 400 + 1.0) / 2)


def test_shape_mismatch_is_bad_input() -> None:
    with pytest.raises(BadInput, match="ground truth"):
        score_segmentation(np.zeros((3, 3), int), np.zeros((4, 3), int))
