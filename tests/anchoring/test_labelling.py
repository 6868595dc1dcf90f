"""Every free pixel ends in exactly one segment: wedges of scanned space, alcoves, specks; and which areas get
places in the world."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from synthetic_buildings import Building, scanned_room_building

from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.places import anchor_places
from elvira_pddl.anchoring.rooms import nearest_labels, segment_rooms, tidy
from elvira_pddl.errors import BadInput


@pytest.fixture(scope="module")
def scanned() -> Building:
    return scanned_room_building()


def _labels_at(building: Building, labels: np.ndarray) -> dict[str, set[int]]:
    res = building.resolution
    return {name: {int(labels[int(y / res), int(x / res)]) for x, y in points}
            for name, points in building.rooms.items()}


def test_every_free_pixel_of_a_scanned_room_is_in_one_segment(scanned) -> None:
    grid = scanned.grid()
    rooms = segment_rooms(grid)
    assert (rooms.labels[grid.free] > 0).all()
    assert (rooms.labels[~grid.free] == 0).all()
    found = _labels_at(scanned, rooms.labels)
    assert all(len(labels) == 1 for labels in found.values()), found  # the alcove is part of the room
    # the wedge seen through the window is cut off from the room: an area of its own (3 m², no core)
    assert found["window_wedge"] != found["room"]
    # the wedge through the open door is one segment, whichever it joins
    window = (slice(round(5.0 / 0.05), round(8.0 / 0.05)), slice(round(8.2 / 0.05), round(11.2 / 0.05)))
    wedge = rooms.labels[window][grid.free[window]]
    assert len(wedge) > 1000 and len(set(np.unique(wedge))) == 1


def test_specks_join_the_nearest_area_and_cut_off_pieces_are_areas(scanned) -> None:
    grid = scanned.grid()
    rooms = segment_rooms(grid)
    speck = rooms.labels[round(10.55 / 0.05), round(12.55 / 0.05)]
    assert speck > 0
    # with the robot's footprint larger than the window wedge, the wedge joins its nearest area too
    huge = replace(SegmentationParams(), min_area=10.0)
    coarse = segment_rooms(grid, huge)
    assert (coarse.labels[grid.free] > 0).all() and coarse.count == rooms.count - 1


def test_tidy_labels_unreached_free_space() -> None:
    free = np.zeros((40, 40), bool)
    free[1:20, 1:20] = True  # a room
    free[25:35, 25:35] = True  # a cut-off piece of 100 px
    free[37, 2:4] = True  # a 2 px speck
    labels = np.zeros((40, 40), np.uint16)
    labels[5:10, 5:10] = 1
    out = tidy(labels, free, min_fragment=10, min_area=50)
    assert (out[free] > 0).all()
    assert out[30, 30] == 2 and out.max() == 2
    assert out[37, 2] == 1  # nearer the room than the piece


def test_nearest_labels_takes_the_closest_labelled_pixel() -> None:
    labels = np.zeros((10, 30), np.uint16)
    labels[5, 2] = 1
    labels[5, 27] = 2
    near = nearest_labels(labels)
    assert near[5, 10] == 1 and near[0, 20] == 2 and near[9, 14] == 1


def test_places_for_areas_the_robot_fits_in(scanned) -> None:
    grid = scanned.grid()
    rooms = segment_rooms(grid)
    world = anchor_places(grid, rooms).world
    assert world is not None
    found = _labels_at(scanned, rooms.labels)
    rooms_with_places = {place.room for place in world.places.values()}
    # the room, the door wedge and the window wedge (cut off, but 1.2 m deep) are rooms of the world
    assert {f"r{k}" for labels in found.values() for k in labels} <= rooms_with_places
    # a 0.3 m wide sliver cut off from everything is an area, but too narrow for the robot: no place
    free = grid.free.copy()
    free[round(11.0 / 0.05):round(11.3 / 0.05), round(2.0 / 0.05):round(6.0 / 0.05)] = True
    sliver = OccupancyGrid(free, grid.resolution)
    split = segment_rooms(sliver)
    label = split.labels[round(11.15 / 0.05), round(4.0 / 0.05)]
    assert label > 0 and label not in {split.labels[round(y / 0.05), round(x / 0.05)] for x, y in scanned.rooms["room"]}
    sliver_world = anchor_places(sliver, split).world
    assert sliver_world is not None
    assert f"r{label}" not in {place.room for place in sliver_world.places.values()}


def test_a_map_without_room_for_the_robot_is_bad_input() -> None:
    free = np.zeros((40, 40), bool)
    free[10:30, 18:22] = True  # a 0.2 m wide strip
    grid = OccupancyGrid(free, 0.05, source="strip")
    with pytest.raises(BadInput, match="strip: no free area is large enough for the robot"):
        anchor_places(grid, segment_rooms(grid))
