"""Box detection, tracking and anchoring on synthetic frame sequences with known box trajectories."""

from __future__ import annotations

import math

import numpy as np
import pytest
from anchoring_synthetic import SceneBox, render_frame

from elvira_pddl.anchoring.anchors import FIND, REACQUIRE, TRACK, AnchorStore, BoxAnchoring
from elvira_pddl.anchoring.boxes import DEFAULT_COLOURS, BoxTracker, Camera, Colour
from elvira_pddl.errors import BadInput

RED, GREEN, BLUE = (0, 0, 220), (0, 200, 0), (220, 0, 0)


def _run(camera, poses, scenes, occluders=None):
    """Feed frames to a fresh pipeline; return it, the events per frame and the anchor positions per frame."""
    pipeline = BoxAnchoring(camera)
    events, positions = [], []
    for i, (pose, scene) in enumerate(zip(poses, scenes)):
        image = render_frame(camera, pose, scene, (occluders or {}).get(i, []))
        events.append(pipeline.observe(0.1 * i, pose, image))
        positions.append({a.id: (a.x, a.y) for a in pipeline.store.anchors.values()})
    return pipeline, events, positions


def test_floor_projection_inverts_the_pinhole_model() -> None:
    camera = Camera(fx=500, fy=500, cx=320, cy=240, height=0.6, forward=0.2, box_size=0.3)
    # a box 3 m ahead of the camera: its front face (2.85 m) meets the floor 500 * 0.6 / 2.85 px below cy
    v = 240 + 500 * 0.6 / 2.85
    x, y = camera.box_position(320, v, (1.0, 2.0, math.pi / 2))
    assert (x, y) == pytest.approx((1.0, 2.0 + 0.2 + 3.0))
    assert camera.box_position(320, 239, (0, 0, 0)) is None  # above the horizon: not on the floor


def test_static_boxes_are_found_once_and_tracked() -> None:
    camera = Camera()
    poses = [(0.1 * i, 0.0, 0.02 * i) for i in range(8)]
    scene = [SceneBox(4.0, 0.5, RED), SceneBox(3.0, -0.8, GREEN)]
    pipeline, events, _ = _run(camera, poses, [scene] * 8)
    anchors = pipeline.store.anchors
    assert sorted((a.colour, a.id) for a in anchors.values()) == [("green", "b2"), ("red", "b1")]
    assert [e.kind for e in events[0]] == [FIND, FIND]
    assert all(e.kind == TRACK for frame_events in events[1:] for e in frame_events)
    assert (anchors["b1"].x, anchors["b1"].y) == pytest.approx((4.0, 0.5), abs=0.08)
    assert (anchors["b2"].x, anchors["b2"].y) == pytest.approx((3.0, -0.8), abs=0.08)


def test_a_moving_box_keeps_its_anchor() -> None:
    camera = Camera()
    trajectory = [(3.0 + 0.15 * i, -0.6 + 0.25 * i) for i in range(8)]  # 29 cm per frame, beyond 20 cm
    scenes = [[SceneBox(x, y, RED)] for x, y in trajectory]
    pipeline, events, positions = _run(camera, [(0.0, 0.0, 0.0)] * 8, scenes)
    assert list(pipeline.store.anchors) == ["b1"]
    assert all(e.kind == TRACK for frame_events in events[1:] for e in frame_events)
    for (x, y), seen in zip(trajectory, positions):
        assert seen["b1"] == pytest.approx((x, y), abs=0.1)


def test_occluded_box_keeps_its_position_and_is_reacquired() -> None:
    camera = Camera()
    poses = [(0.0, 0.0, 0.0)] * 12
    scene = [SceneBox(3.5, 0.3, GREEN)]
    wall = {i: [(0, 0, 640, 480)] for i in range(4, 8)}  # frames 4-7: something passes in front
    pipeline, events, positions = _run(camera, poses, [scene] * 12, wall)
    assert list(pipeline.store.anchors) == ["b1"]
    assert [len(events[i]) for i in range(4, 8)] == [0, 0, 0, 0]
    assert positions[7]["b1"] == positions[3]["b1"]
    assert [e.kind for e in events[8]] == [REACQUIRE]
    assert pipeline.store.anchors["b1"].last_seen == pytest.approx(1.1)


def test_box_out_of_view_is_reacquired_when_the_robot_turns_back() -> None:
    camera = Camera()
    angles = [0.0, 0.0, 0.6, 1.2, 1.8, 1.2, 0.6, 0.0]
    poses = [(0.0, 0.0, a) for a in angles]
    scene = [SceneBox(3.0, 0.0, RED), SceneBox(0.0, 3.0, GREEN)]  # ahead, and on the left
    pipeline, events, _ = _run(camera, poses, [scene] * len(poses))
    kinds = {(e.anchor, e.kind) for frame_events in events for e in frame_events}
    assert (("b1", FIND) in kinds) and (("b1", REACQUIRE) in kinds)
    assert len(pipeline.store.anchors) == 2
    assert pipeline.store.anchors["b1"].x == pytest.approx(3.0, abs=0.08)
    assert pipeline.store.anchors["b2"].y == pytest.approx(3.0, abs=0.1)


def test_colours_are_configurable() -> None:
    blue = Colour("blue", (((100, 120, 70), (130, 255, 255)),))
    tracker = BoxTracker(colours=(*DEFAULT_COLOURS, blue))
    pipeline = BoxAnchoring(Camera(), tracker)
    image = render_frame(Camera(), (0, 0, 0), [SceneBox(3.0, 0.0, BLUE), SceneBox(3.0, 1.0, RED)])
    pipeline.observe(0.0, (0.0, 0.0, 0.0), image)
    assert sorted(a.colour for a in pipeline.store.anchors.values()) == ["blue", "red"]
    only_green = BoxAnchoring(Camera(), BoxTracker(colours=(DEFAULT_COLOURS[1],)))
    only_green.observe(0.0, (0.0, 0.0, 0.0), image)
    assert only_green.store.anchors == {}


def test_small_blobs_and_grey_images_are_not_boxes() -> None:
    tracker = BoxTracker()
    image = np.full((480, 640, 3), 128, np.uint8)
    image[100:104, 100:104] = RED  # 16 px, below min_pixels
    assert tracker.step(image) == []
    with pytest.raises(BadInput, match="colour"):
        tracker.step(np.zeros((10, 10), np.uint8))


def test_observations_closer_than_20_cm_are_one_box() -> None:
    store = AnchorStore()
    store.update(0.0, [(1, "red", 1.0, 1.0)])
    # a new track 15 cm away: the same box (reacquired); 30 cm away: another box
    assert [e.kind for e in store.update(1.0, [(2, "red", 1.15, 1.0)])] == [REACQUIRE]
    assert [e.kind for e in store.update(2.0, [(3, "red", 1.45, 1.0)])] == [FIND]
    assert sorted(store.anchors) == ["b1", "b2"]
    # two detections 10 cm apart in one frame are one box; another colour is another box
    events = store.update(3.0, [(4, "green", 5.0, 5.0), (5, "green", 5.1, 5.0), (6, "red", 5.05, 5.0)])
    assert [e.kind for e in events] == [FIND, FIND]
    assert sorted(a.colour for a in store.anchors.values()) == ["green", "red", "red", "red"]


def test_20_cm_is_configurable() -> None:
    store = AnchorStore(same_box=0.5)
    store.update(0.0, [(1, "red", 0.0, 0.0)])
    assert [e.kind for e in store.update(1.0, [(2, "red", 0.4, 0.0)])] == [REACQUIRE]
