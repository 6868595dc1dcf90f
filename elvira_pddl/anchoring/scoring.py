"""Room-segmentation scoring, as the IPA benchmark's ``evaluation_segmentation.cpp`` does it.

Ground-truth rooms are the 8-connected regions of ground-truth pixels brighter than 250 with more than
100 pixels. Computed segments are the non-zero labels with more than 100 pixels. A segment's precision is
its largest overlap with one ground-truth room over its size; a room's recall is its largest overlap with
one segment over its size. A map scores the mean over segments and the mean over rooms.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from elvira_pddl.errors import BadInput

#: Ground-truth pixels must be brighter than this to belong to a room.
GT_FREE_GREY = 250
#: Regions (ground truth or segments) of this many pixels or fewer are ignored.
MIN_REGION_PX = 100


@dataclass(frozen=True)
class SegmentationScore:
    """Precision and recall (fractions in [0, 1]) of one segmentation against its ground truth."""

    precision: float
    recall: float
    segments: int
    rooms: int


def ground_truth_rooms(gt_grey: np.ndarray) -> np.ndarray:
    """Label image of the ground-truth rooms (0 elsewhere) from the grey ground-truth image."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats(
        (gt_grey > GT_FREE_GREY).astype(np.uint8), connectivity=8, ltype=cv2.CV_32S
    )
    keep = np.zeros(count, dtype=np.int32)
    big = np.flatnonzero(stats[:, cv2.CC_STAT_AREA] > MIN_REGION_PX)
    big = big[big > 0]
    keep[big] = np.arange(1, len(big) + 1)
    return keep[labels]


def read_ground_truth(path: str | Path) -> np.ndarray:
    """Read a ground-truth image as grey and label its rooms."""
    grey = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if grey is None:
        raise BadInput(f"{path}: cannot read the ground-truth image")
    return ground_truth_rooms(grey)


def score_segmentation(labels: np.ndarray, gt_rooms: np.ndarray) -> SegmentationScore:
    """Score a label image (0 = unlabelled) against a ground-truth room label image of the same shape."""
    if labels.shape != gt_rooms.shape:
        raise BadInput(f"segmentation is {labels.shape[::-1]} px but the ground truth is {gt_rooms.shape[::-1]} px")
    seg = np.asarray(labels, dtype=np.int64).ravel()
    gt = np.asarray(gt_rooms, dtype=np.int64).ravel()
    seg_ids, seg_index = np.unique(seg, return_inverse=True)
    gt_ids, gt_index = np.unique(gt, return_inverse=True)
    overlap = np.bincount(
        seg_index * len(gt_ids) + gt_index, minlength=len(seg_ids) * len(gt_ids)
    ).reshape(len(seg_ids), len(gt_ids))
    seg_size = overlap.sum(axis=1)
    gt_size = overlap.sum(axis=0)
    seg_ok = (seg_ids != 0) & (seg_size > MIN_REGION_PX)
    gt_ok = gt_ids != 0
    inner = overlap[np.ix_(seg_ok, gt_ok)]
    if inner.size == 0:
        return SegmentationScore(0.0, 0.0, int(seg_ok.sum()), int(gt_ok.sum()))
    precision = float(np.mean(inner.max(axis=1) / seg_size[seg_ok]))
    recall = float(np.mean(inner.max(axis=0) / gt_size[gt_ok]))
    return SegmentationScore(precision, recall, int(seg_ok.sum()), int(gt_ok.sum()))
