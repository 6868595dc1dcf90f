"""Room segmentation on drawn maps with known rooms and doors."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest

from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.rooms import segment_rooms, tidy
from elvira_pddl.errors import BadInput


def _label_at(grid: OccupancyGrid, labels: np.ndarray, point: tuple[float, float]) -> int:
    row, col = grid.world_to_pixel(*point)
    return int(labels[row, col])


def test_office_has_one_room_per_drawn_room(office) -> None:
    rooms = segment_rooms(office.grid)
    assert rooms.count == 5
    found = {name: _label_at(office.grid, rooms.labels, p) for name, p in office.rooms.items()}
    assert len(set(found.values())) == 5 and 0 not in found.values()
    assert rooms.labels[~office.grid.free].max() == 0
    assert (rooms.labels[office.grid.free] > 0).all()
    # the corridor (16 x 2 m less walls) and room D (15 x 3 m) have about their drawn areas
    areas = rooms.areas()
    assert areas[found["corridor"]] == pytest.approx(15.0 * 1.85, rel=0.1)
    assert areas[found["D"]] == pytest.approx(15.0 * 2.85, rel=0.1)


def test_rooms_meet_at_the_doorways(office) -> None:
    rooms = segment_rooms(office.grid)
    borders = rooms.borders()
    name = {_label_at(office.grid, rooms.labels, p): n for n, p in office.rooms.items()}
    touching = {tuple(sorted((name[a], name[b]))) for a, b in borders}
    assert touching == {tuple(sorted(pair)) for pair in office.doors}
    # each border is about one door wide (0.9 m = 18 px)
    assert all(14 <= length <= 24 for length in borders.values())


def test_furniture_does_not_split_a_room(office) -> None:
    image = office.image.copy()
    for col in range(20, 300, 16):  # a row of chairs (0.2 m squares, 0.6 m apart) across room D
        cv2.rectangle(image, (col, 198), (col + 3, 201), 0, -1)
    cv2.rectangle(image, (40, 205), (51, 216), 0, -1)  # a 0.6 x 0.6 m table
    grid = OccupancyGrid(image >= 250, office.grid.resolution, source="furnished")
    assert segment_rooms(grid).count == 5
    # without ignoring small obstacles the chairs form a 0.6 m wide "doorway" splitting room D
    assert segment_rooms(grid, SegmentationParams(furniture_area=0.0)).count == 6


def test_tidy_merges_fragments_into_the_longest_border() -> None:
    free = np.ones((20, 30), bool)
    labels = np.zeros((20, 30), np.uint16)
    labels[:, :12] = 1
    labels[:, 12:30] = 2
    labels[0:3, 10:14] = 3  # 12 px fragment between rooms 1 and 2
    labels[5:7, 20:22] = 4  # 4 px island inside room 2
    out = tidy(labels, free, min_fragment=20, min_area=50)
    assert out.max() == 2
    assert (out[5:7, 20:22] == out[10, 25]).all()


def test_unreached_free_space_becomes_a_room_when_large() -> None:
    free = np.zeros((30, 30), bool)
    free[1:10, 1:10] = True
    free[15:29, 15:29] = True
    labels = np.zeros((30, 30), np.uint16)
    labels[1:10, 1:10] = 1
    out = tidy(labels, free, min_fragment=10, min_area=100)
    assert out.max() == 2 and (out[15:29, 15:29] == 2).all()


def test_map_without_free_space_is_bad_input() -> None:
    with pytest.raises(BadInput, match="no free space"):
        segment_rooms(OccupancyGrid(np.zeros((10, 10), bool), 0.05))


def test_parameters_are_physical(office) -> None:
    # a door-width threshold wider than the doors (2 m) merges rooms A and the corridor ...
    wide = SegmentationParams(door_halfwidth=1.0, narrowing=0.99, enclosed_areas=False)
    rooms = segment_rooms(office.grid, wide)
    assert rooms.count < 5
    # ... unless the closed doorway keeps room A, left without a core, an area of its own
    assert segment_rooms(office.grid, replace(wide, enclosed_areas=True)).count == 5


def test_doorway_parameters_must_not_be_negative() -> None:
    for name in ("doorway_max", "wall_thickness", "jamb_offset", "jamb_extent", "min_passage"):
        with pytest.raises(ValueError, match=name):
            SegmentationParams(**{name: -0.1})
    SegmentationParams(doorway_max=0.0, jamb_offset=0.0)  # 0 switches the doorway rules off


def test_office_is_the_same_with_the_doorway_rules_off(office) -> None:
    # the drawn office has only 0.9 m doors, which the level tree finds on its own
    off = SegmentationParams(doorway_max=0.0, jamb_offset=0.0)
    assert (segment_rooms(office.grid).labels > 0).sum() == (segment_rooms(office.grid, off).labels > 0).sum()
    assert segment_rooms(office.grid).count == segment_rooms(office.grid, off).count == 5
