"""Which obstacles are furniture, and that furniture does not split a room while pieces of wall still do."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from synthetic_buildings import Canvas

from elvira_pddl.anchoring.furniture import blob_dimensions, furniture
from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.rooms import segment_rooms

RES = 0.05


def _room(width: float = 12.0, height: float = 8.0) -> Canvas:
    canvas = Canvas(width, height, RES)
    canvas.free(0.5, 0.5, width - 0.5, height - 0.5)
    return canvas


def _is_furniture(canvas: Canvas, x: float, y: float) -> bool:
    found = furniture(canvas.image >= 250, RES, SegmentationParams())
    return bool(found[round(y / RES), round(x / RES)])


@pytest.mark.parametrize(("block", "expected"), [
    ((2.0, 2.0, 2.5, 2.5), True),  # a 0.5 m chair
    ((2.0, 2.0, 2.6, 2.6), True),  # a 0.6 m pillar
    ((2.0, 2.0, 3.6, 2.8), True),  # a free-standing 1.6 x 0.8 m table
    ((2.0, 2.0, 4.4, 3.0), True),  # a 2.4 x 1 m meeting table
    ((2.0, 2.0, 2.9, 2.15), False),  # a 0.9 m piece of 0.15 m wall: elongated
    ((2.0, 2.0, 3.2, 2.6), False),  # a 1.2 x 0.6 m block: as thin as a thick wall, larger than a chair
    ((2.0, 2.0, 4.0, 4.0), False),  # a 2 x 2 m block: a room's size, not furniture
])
def test_furniture_is_compact_or_thicker_than_a_wall(block: tuple[float, ...], expected: bool) -> None:
    canvas = _room()
    canvas.block(*block)
    assert _is_furniture(canvas, (block[0] + block[2]) / 2, (block[1] + block[3]) / 2) is expected


def test_obstacles_touching_the_border_are_never_furniture() -> None:
    canvas = Canvas(6.0, 6.0, RES)
    canvas.free(0.0, 0.0, 6.0, 6.0)
    canvas.block(0.0, 2.0, 0.4, 2.4)
    assert not _is_furniture(canvas, 0.2, 2.2)


def test_blob_dimensions_are_those_of_the_rectangle() -> None:
    blobs = np.zeros((40, 60), np.int32)
    blobs[5:8, 10:50] = 1  # 40 x 3 px
    blobs[20:30, 20:30] = 2  # 10 x 10 px
    length, width = blob_dimensions(blobs, 3, np.bincount(blobs.ravel()))
    assert length[1] == pytest.approx(40, abs=0.01) and width[1] == pytest.approx(3, abs=0.01)
    assert length[2] == pytest.approx(10, abs=0.01) and width[2] == pytest.approx(10, abs=0.01)


def test_a_table_across_a_room_does_not_split_it() -> None:
    canvas = _room(7.0, 5.0)  # 6 x 4 m
    canvas.block(3.1, 1.2, 3.9, 2.8)  # a 1.6 x 0.8 m table across the room, 0.7 m from the north wall
    grid = OccupancyGrid(canvas.image >= 250, RES)
    assert segment_rooms(grid).count == 1
    # as an obstacle, the table narrows the room to 1.7 m and 0.7 m between its two halves
    no_tables = replace(SegmentationParams(), table_area=0.0)
    assert segment_rooms(grid, no_tables).count == 2


def test_a_wall_with_scan_gaps_keeps_its_rooms_apart() -> None:
    canvas = _room(12.0, 6.0)
    canvas.vwall(6.0, 0.5, 5.5)  # two 5.4 x 5 m rooms ...
    canvas.vdoor(6.0, 1.5)  # ... joined by a door
    for y in np.arange(2.5, 5.5, 0.8):
        canvas.vdoor(6.0, y, width=0.15)  # the wall further on is seen in 0.65 m pieces between scan gaps
    grid = OccupancyGrid(canvas.image >= 250, RES)
    assert segment_rooms(grid).count == 2
    # taken for chairs (small and short, but elongated), the pieces would vanish and the rooms merge
    pieces_as_chairs = replace(SegmentationParams(), wall_elongation=np.inf)
    assert segment_rooms(grid, pieces_as_chairs).count == 1


def _office_with_tables(res: float) -> Canvas:
    """A 3.8 x 3.5 m office with its door, and a table whose legs, a cell apart on a 0.1 m grid, are two bars of
    0.4 x 0.1 m at each end, 0.4 m from the side walls (2.2 m apart across the room, as wide as a doorway)."""
    canvas = Canvas(4.8, 7.0, res)
    canvas.free(0.5, 0.5, 4.3, 4.0)  # the office
    canvas.free(1.9, 4.0, 2.8, 4.2)  # its door ...
    canvas.free(0.5, 4.2, 4.3, 6.5)  # ... onto a hall
    for y in (1.9, 2.2):
        canvas.block(0.9, y, 1.3, y + 0.1)
        canvas.block(3.5, y, 3.9, y + 0.1)
    return canvas


def test_bars_one_cell_wide_are_furniture() -> None:
    canvas = _office_with_tables(0.1)
    found = furniture(canvas.image >= 250, 0.1, SegmentationParams())
    assert found[19, 9:13].all() and found[22, 35:39].all()  # 4 x 1 cells: no measured width, not elongated
    # a piece of wall one cell thick is long: 0.9 m against the 0.6 m that the two-cell width allows
    canvas.block(2.0, 1.0, 2.9, 1.1)
    assert not furniture(canvas.image >= 250, 0.1, SegmentationParams())[10, 20:29].any()
    # at 0.05 m the same 0.4 x 0.1 m legs are two cells wide and measured as they are (four times as long)
    assert not furniture(_office_with_tables(0.05).image >= 250, 0.05, SegmentationParams()).any()


def test_table_legs_do_not_split_an_office_on_a_coarse_grid() -> None:
    res = 0.1
    grid = OccupancyGrid(_office_with_tables(res).image >= 250, res)
    labels = segment_rooms(grid).labels
    office = {int(labels[round(y / res), round(x / res)]) for x, y in ((2.4, 1.0), (2.4, 3.5), (0.7, 2.0))}
    hall = int(labels[round(5.5 / res), round(2.4 / res)])
    assert len(office) == 1 and hall not in office


def test_pieces_of_wall_one_cell_thick_keep_their_rooms_apart() -> None:
    canvas = Canvas(12.0, 6.0, 0.1)
    canvas.free(0.5, 0.5, 11.5, 5.5)
    canvas.block(5.95, 0.5, 6.05, 5.5)  # a 0.1 m wall, one cell thick, between two rooms ...
    canvas.free(5.9, 1.05, 6.1, 1.95)  # ... with a door
    for y in np.arange(2.5, 5.5, 0.8):
        canvas.free(5.9, y - 0.1, 6.1, y + 0.1)  # and 0.6 m pieces between scan gaps further on
    grid = OccupancyGrid(canvas.image >= 250, 0.1)
    assert segment_rooms(grid).count == 2
