"""The same drawn buildings turned by arbitrary angles, at other resolutions and with scan noise give the same
rooms: the segmentation works in metres and along the walls' own directions, not along the pixel grid."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_buildings import (
    Building,
    cubicle_building,
    furnished_office_building,
    l_room_building,
    ring_building,
    wide_section_corridor,
)

from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.rooms import segment_rooms
from elvira_pddl.anchoring.variants import rescale, speckle
from elvira_pddl.anchoring.walls import AlignedFrame

BUILDINGS = {"ring": ring_building, "cubicles": cubicle_building, "l_room": lambda: l_room_building(1.4),
             "furnished": furnished_office_building, "wide_sections": wide_section_corridor}


def _points(building: Building) -> dict[tuple[str, int], tuple[float, float]]:
    """Every drawn interior point as (row, col) pixels."""
    res = building.resolution
    return {(name, i): (y / res, x / res) for name, points in building.rooms.items() for i, (x, y) in enumerate(points)}


def _partition(labels: np.ndarray, points: dict[tuple[str, int], tuple[float, float]]) -> set[frozenset]:
    """The drawn points grouped by the room they fall in (the most common label within 3 px: a point may land
    on a pixel that resampling turned into wall)."""
    groups: dict[int, set] = {}
    for key, (row, col) in points.items():
        r, c = round(row), round(col)
        near = labels[r - 3 : r + 4, c - 3 : c + 4]
        near = near[near > 0]
        assert len(near), key
        groups.setdefault(int(np.bincount(near).argmax()), set()).add(key)
    return {frozenset(group) for group in groups.values()}


@pytest.fixture(scope="module", params=list(BUILDINGS))
def building(request) -> tuple[Building, set[frozenset], int]:
    drawn = BUILDINGS[request.param]()
    rooms = segment_rooms(drawn.grid())
    return drawn, _partition(rooms.labels, _points(drawn)), rooms.count


@pytest.mark.parametrize("angle", [10.0, 30.0, 45.0, 77.0])
def test_a_turned_map_gives_the_same_rooms(building, angle: float) -> None:
    drawn, expected, count = building
    frame = AlignedFrame.turning(drawn.image.shape, angle)
    turned = segment_rooms(OccupancyGrid(frame.to_canvas(drawn.image >= 250), drawn.resolution))
    points = {key: frame.canvas_point(*p) for key, p in _points(drawn).items()}
    assert turned.count == count
    assert _partition(turned.labels, points) == expected


@pytest.mark.parametrize("resolution", [0.025, 0.075, 0.1])
def test_another_resolution_gives_the_same_rooms(building, resolution: float) -> None:
    drawn, expected, count = building
    free, _, res = rescale(drawn.image >= 250, drawn.image >= 250, drawn.resolution, resolution)
    rooms = segment_rooms(OccupancyGrid(free, res))
    scale = drawn.resolution / res
    points = {key: (r * scale, c * scale) for key, (r, c) in _points(drawn).items()}
    assert rooms.count == count
    assert _partition(rooms.labels, points) == expected


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_speckle_noise_gives_the_same_rooms(building, seed: int) -> None:
    drawn, expected, count = building
    free, _, res = speckle(drawn.image >= 250, drawn.image >= 250, drawn.resolution, np.random.default_rng(seed))
    rooms = segment_rooms(OccupancyGrid(free, res))
    assert (rooms.labels[free] > 0).all()
    assert rooms.count == count
    assert _partition(rooms.labels, _points(drawn)) == expected
