"""Room segmentation on drawn buildings that stress what the six benchmark maps only show a few times:
ring corridors whose width changes, open-front cubicles, L-shaped rooms, wide doors, furniture, and a coarser
map resolution. Each test checks which drawn interior points share a room."""

from __future__ import annotations

from dataclasses import replace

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

from elvira_pddl.anchoring.doorways import doorway_lines, merge_continuations
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.rooms import border_pairs, segment_rooms

#: The segmentation as it was before doorway closing and cut merging (both switched off).
WITHOUT_NEW_RULES = replace(SegmentationParams(), doorway_max=0.0, jamb_offset=0.0)


def room_labels(building: Building, resolution: float | None = None,
                params: SegmentationParams | None = None) -> tuple[dict[str, list[int]], int]:
    """Room label of every drawn point (0 = no room) and the number of rooms."""
    grid = building.grid(resolution)
    labels = segment_rooms(grid, params).labels
    res = grid.resolution
    found = {name: [int(labels[int(y / res), int(x / res)]) for x, y in points]
             for name, points in building.rooms.items()}
    return found, int(labels.max())


def assert_separate(found: dict[str, list[int]], names: list[str]) -> None:
    """Every named room is labelled, in one room, and no two of them share a room."""
    first = {}
    for name in names:
        assert 0 not in found[name], name
        assert len(set(found[name])) == 1, (name, found[name])
        first[name] = found[name][0]
    assert len(set(first.values())) == len(names), first


@pytest.fixture(scope="module")
def ring() -> Building:
    return ring_building()


def test_ring_offices_are_rooms_of_their_own(ring) -> None:
    found, count = room_labels(ring)
    offices = [n for n in ring.rooms if n != "corridor"]
    assert_separate(found, offices)
    assert not set(found["corridor"]) & {found[n][0] for n in offices}
    assert count <= len(offices) + 2


def test_ring_corridor_is_one_room_where_its_width_changes_gradually(ring) -> None:
    found, _ = room_labels(ring)
    north, _, south, west, _, south_west = found["corridor"]
    # 1.5 m north side, west side tapering from 1.9 to 1.5 m, 1.2 m south side: one corridor
    assert north == south == west == south_west
    # the 1.8 m double doors of the east room are a doorway although wider than a door
    assert found["east"][0] not in found["corridor"]


def test_ring_corridor_is_one_room_across_width_steps(ring) -> None:
    # the cuts at the corners where the width steps from 1.5 to 2.5 m widen on one side only; the narrow side
    # leads on to the offices, so it is a corridor continuing, not a dead end
    found, _ = room_labels(ring)
    assert len(set(found["corridor"])) == 1


def test_cubicles_open_to_an_aisle_are_rooms() -> None:
    building = cubicle_building()
    found, count = room_labels(building)
    assert_separate(found, list(building.rooms))
    assert count == len(building.rooms)
    # the level tree alone cannot see a 2 m opening into a 3 m wide cubicle: some merge with the aisle
    old, _ = room_labels(building, params=WITHOUT_NEW_RULES)
    assert any(old[f"s{i}"][0] == old["aisle"][0] for i in range(5))


@pytest.mark.parametrize("arm_width", [1.4, 2.0, 2.6])
def test_l_shaped_room_with_a_narrow_arm_is_one_room(arm_width: float) -> None:
    building = l_room_building(arm_width)
    found, count = room_labels(building)
    assert_separate(found, list(building.rooms))
    assert count == 3


def test_furniture_along_walls_and_a_table_do_not_split_offices() -> None:
    building = furnished_office_building()
    found, count = room_labels(building)
    assert_separate(found, list(building.rooms))
    assert count == 4


def test_corridor_with_wider_sections_stays_whole_and_offices_keep_out() -> None:
    building = wide_section_corridor()
    found, _ = room_labels(building)
    offices = [f"o{i}" for i in range(10)]
    assert_separate(found, offices)  # o5 with 1.8 m double doors included
    corridor = found["corridor"]
    assert not set(corridor) & {found[n][0] for n in offices}
    # west end, first wide section, the 10 m between the sections, the second section and the east end are
    # one corridor
    assert len(set(corridor)) == 1
    old, _ = room_labels(building, params=WITHOUT_NEW_RULES)
    assert len(set(old["corridor"][:4])) > 1


@pytest.mark.parametrize("draw", [ring_building, cubicle_building, furnished_office_building,
                                  wide_section_corridor], ids=lambda f: f.__name__)
def test_a_coarser_map_gives_the_same_rooms(draw) -> None:
    building = draw()
    fine, fine_count = room_labels(building)
    coarse, coarse_count = room_labels(building, resolution=0.1)
    assert coarse_count == fine_count

    def partition(found: dict[str, list[int]]) -> set[frozenset[tuple[str, int]]]:
        groups: dict[int, set[tuple[str, int]]] = {}
        for name, labels in found.items():
            for i, label in enumerate(labels):
                groups.setdefault(label, set()).add((name, i))
        return {frozenset(g) for g in groups.values()}

    assert partition(coarse) == partition(fine)


def test_doorway_lines_close_wall_openings_but_not_corridor_cross_sections() -> None:
    res = 0.05
    free = np.zeros((120, 200), bool)
    free[10:110, 10:190] = True  # 9 x 5 m
    free[10:110, 99:102] = False  # a 0.15 m wall splitting it in two 4.5 m wide rooms...
    free[40:80, 99:102] = True  # ...with a 2 m opening
    free[10:42, 40:43] = False  # a stub making a 1.6 m wide corridor-like bay in the west room
    lines = doorway_lines(free, res, SegmentationParams())
    rows, cols = np.nonzero(lines[:, 60:140])
    # exactly the opening in the wall: 40 rows of the wall's 3 columns
    assert set(cols + 60) == {99, 100, 101} and rows.min() == 40 and rows.max() == 79
    assert not lines[60, 10:99].any()  # no line across the west room


def test_merge_continuations_joins_a_corridor_cut_but_not_a_doorway() -> None:
    res = 0.05
    labels = np.zeros((60, 240), np.uint16)
    labels[10:42, 10:120] = 1  # a 1.6 m corridor cut straight across at x = 6 m...
    labels[10:42, 120:230] = 2
    labels[42:45, 60:78] = 3  # ...with a 0.9 m door (in a wall 3 px thick) to a room below
    labels[45:58, 30:110] = 3
    merged = merge_continuations(labels, border_pairs(labels), res, SegmentationParams())
    assert merged[20, 50] == merged[20, 200]
    assert merged[50, 70] != merged[20, 50]


def test_merge_continuations_joins_a_side_corridor_but_keeps_a_dead_end_bay() -> None:
    res = 0.05
    labels = np.zeros((200, 400), np.uint16)
    labels[100:180, 10:390] = 1  # a 4 m wide hall
    labels[10:100, 100:128] = 2  # a 1.4 m corridor off it at its full width ...
    labels[40:58, 128:131] = 3  # ... with a 0.9 m door (in a 3 px wall) to an office
    labels[10:90, 131:230] = 3
    labels[10:100, 300:328] = 4  # a 1.4 m bay off the hall at its full width, leading nowhere
    merged = merge_continuations(labels, border_pairs(labels), res, SegmentationParams())
    assert merged[150, 200] == merged[50, 114]  # the corridor leads on: it continues the hall
    assert merged[50, 314] != merged[150, 200]  # the bay is a dead end: a space of its own
    assert merged[50, 180] != merged[150, 200]  # the office is behind a doorway
