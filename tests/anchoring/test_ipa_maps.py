"""On a real benchmark map (skipped when ../shared/maps/ipa beside the repository is absent)."""

from __future__ import annotations

import time

import pytest
from anchoring_synthetic import IPA_MAPS

from elvira_pddl.anchoring.gridmap import load_map
from elvira_pddl.anchoring.places import anchor_places
from elvira_pddl.anchoring.rooms import segment_rooms
from elvira_pddl.anchoring.scoring import read_ground_truth, score_segmentation
from elvira_pddl.graphs import is_connected
from elvira_pddl.world import World

pytestmark = pytest.mark.skipif(not (IPA_MAPS / "lab_ipa.png").is_file(), reason="shared IPA maps absent")


@pytest.fixture(scope="module")
def lab_ipa():
    grid = load_map(IPA_MAPS / "lab_ipa.png", resolution=0.05)
    start = time.perf_counter()
    rooms = segment_rooms(grid)
    return grid, rooms, time.perf_counter() - start


def test_lab_ipa_world_is_connected(lab_ipa) -> None:
    grid, rooms, _ = lab_ipa
    world = World.from_dict(anchor_places(grid, rooms).world.to_dict())
    assert is_connected(world.graph())
    assert len([p for p in world.places.values() if p.kind == "room-centre"]) == rooms.count


def test_lab_ipa_segmentation_quality_and_speed(lab_ipa) -> None:
    _, rooms, seconds = lab_ipa
    score = score_segmentation(rooms.labels, read_ground_truth(IPA_MAPS / "lab_ipa_gt_segmentation.png"))
    assert score.precision >= 0.9 and score.recall >= 0.9
    assert seconds < 2.0  # 1 s target on an idle core; slack for a shared machine
