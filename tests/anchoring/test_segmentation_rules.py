"""The segmentation rules of issue 17, each on a drawn map where it decides: a room smaller than a core behind a
doorway (``enclosed_areas``, off by default), a corridor opening into a hall and a T junction of two corridors
(``branch_width``, off by default), a narrow aisle given up in the clean-up (``regrow_inside``), and a hall's
segment reaching up a corridor to a room's door (``corridor_side``, off by default), and a room entered at its
full width through a gap in a straight corridor wall (``wall_gap_rooms``, on by default), a corridor cut at a
pillar joined to its wall (``jamb_walls``, on by default), and a corridor cut where it turns a corner, whose
outer wall runs on past the cut's end like a jamb's (``passage_jambs``, on by default), and a door whose jambs'
corners are ragged at the wall's faces, as a turned frame draws them (``jamb_corners``, on by default)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from elvira_pddl.anchoring.doorways import find_doorways, merge_continuations
from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.rooms import border_pairs, distance_metres, segment_rooms, tidy
from elvira_pddl.anchoring.wall_gaps import wall_gap_lines
from elvira_pddl.anchoring.walls import AlignedFrame

RES = 0.05


def _px(metres: float) -> int:
    return round(metres / RES)


def _box(free: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> None:
    free[_px(y0) : _px(y1), _px(x0) : _px(x1)] = True


def _labels(free: np.ndarray, points: dict[str, tuple[float, float]], params: SegmentationParams | None = None
            ) -> dict[str, int]:
    labels = segment_rooms(OccupancyGrid(free, RES), params).labels
    return {name: int(labels[_px(y), _px(x)]) for name, (x, y) in points.items()}


def test_a_room_smaller_than_a_core_behind_a_doorway_is_an_area_of_its_own() -> None:
    free = np.zeros((_px(9), _px(16)), bool)
    _box(free, 1, 1, 15, 3)  # a 2 m corridor
    _box(free, 2, 3.15, 4.4, 4.65)  # a 2.4 x 1.5 m store room (3.6 m², under min_room_area) ...
    _box(free, 2.6, 3, 3.4, 3.15)  # ... behind a 0.8 m door in a 0.15 m wall
    _box(free, 5, 3.15, 9, 7)  # an office
    _box(free, 6, 3, 6.9, 3.15)
    points = {"corridor": (8, 2), "store": (3.2, 4.0), "office": (7, 5)}
    found = _labels(free, points, replace(SegmentationParams(), enclosed_areas=True))
    assert len(set(found.values())) == 3 and 0 not in found.values(), found
    # without the rule (the default) the store room has no core and the corridor grows into it through its door
    off = _labels(free, points)
    assert off["store"] == off["corridor"] != off["office"]


def _hall() -> tuple[np.ndarray, dict[str, tuple[float, float]]]:
    free = np.zeros((_px(14), _px(24)), bool)
    _box(free, 1, 1, 11, 11)  # a 10 x 10 m hall
    _box(free, 11.15, 5, 20, 7)  # a 2 m corridor that opens into it at its full width
    _box(free, 11, 5, 11.15, 7)
    _box(free, 14, 7.15, 18, 11)  # an office off the corridor, so that the corridor leads on
    _box(free, 15, 7, 15.9, 7.15)
    return free, {"hall": (6, 6), "corridor": (16, 6), "office": (16, 9)}


def test_with_the_branch_width_test_a_corridor_opening_into_a_hall_stays_apart_from_it() -> None:
    free, points = _hall()
    found = _labels(free, points, replace(SegmentationParams(), branch_width=True))
    assert len(set(found.values())) == 3 and 0 not in found.values(), found
    # the corridor does not widen into the hall and leads on: without the width test (the default) it joins
    # the hall
    off = _labels(free, points)
    assert off["corridor"] == off["hall"] != off["office"]


def test_a_t_junction_of_two_corridors_is_one_segment() -> None:
    free = np.zeros((_px(12), _px(24)), bool)
    _box(free, 1, 1, 23, 3)  # a 2 m corridor ...
    _box(free, 11, 3, 13, 11)  # ... with a 2 m branch: a T junction
    _box(free, 4, 3.15, 8, 7)  # offices off both
    _box(free, 5, 3, 5.9, 3.15)
    _box(free, 13.15, 5, 17, 9)
    _box(free, 13, 6, 13.15, 6.9)
    points = {"west": (5, 2), "east": (20, 2), "branch": (12, 8), "office": (6, 5), "office2": (15, 7)}
    for params in (SegmentationParams(), replace(SegmentationParams(), branch_width=True)):
        found = _labels(free, points, params)
        assert found["west"] == found["east"] == found["branch"], found
        assert len({found["west"], found["office"], found["office2"]}) == 3


def test_an_aisle_given_up_joins_the_corridor_it_opens_into_not_the_rooms_along_it() -> None:
    free = np.zeros((41, 41), bool)
    free[0:23, :] = True  # a room (rows 0-15), its 2 px doorway line (16-17) and an aisle (18-22)...
    free[18:41, 0:5] = True  # ...that opens at its west end into a corridor
    free[30:41, 10:41] = True  # a second, larger piece of the aisle's label, walled off from it
    labels = np.zeros(free.shape, np.uint16)
    labels[0:18, :] = 2  # the room, grown across its doorway line
    labels[18:23, 5:] = 1  # the aisle: the smaller piece of label 1
    labels[30:41, 10:41] = 1
    labels[18:41, 0:5] = 3  # the corridor
    inside = free.copy()
    inside[16:18, :] = False  # the free space with the doorway closed
    out = tidy(labels, free, min_fragment=10, min_area=1, inside=inside)
    corridor, room = out[25, 2], out[5, 20]
    assert (out[18:23, 5:] == corridor).all() and corridor != room
    # without the free space inside the doorways the room, which lines the aisle, takes most of it
    before = tidy(labels, free, min_fragment=10, min_area=1)
    assert (before[18:23, 5:] == before[5, 20]).mean() > 0.5


def _mouth(stub: float) -> tuple[np.ndarray, np.ndarray, dict[str, tuple[float, float]]]:
    """A 4 x 4 m room (segment 1) entered at the full width of a 1.6 m corridor ``stub`` metres long whose
    segment (2) goes on into a 6 x 6 m hall, and an office (3) off the hall: the labels a hall's flood leaves
    when it runs up a corridor to the room's door."""
    free = np.zeros((_px(9), _px(6 + stub + 9)), bool)
    _box(free, 1, 1, 5, 5)  # the room
    _box(free, 5, 2.2, 5 + stub, 3.8)  # the corridor
    hall = 5 + stub
    _box(free, hall, 0.5, hall + 6, 6.5)  # the hall
    _box(free, hall + 6, 2.5, hall + 7, 3.5)  # a door and an office beyond it
    _box(free, hall + 7, 1, hall + 8.5, 5)
    labels = np.zeros(free.shape, np.uint16)
    labels[:, : _px(5)] = 1
    labels[:, _px(5) : _px(hall + 6)] = 2
    labels[:, _px(hall + 6) :] = 3
    labels[~free] = 0
    return free, labels, {"room": (3, 3), "corridor": (5 + stub / 2, 3), "office": (hall + 7.5, 3)}


def _merged(free: np.ndarray, labels: np.ndarray, params: SegmentationParams) -> np.ndarray:
    clearance = distance_metres(free, RES) / RES
    return merge_continuations(labels, border_pairs(labels), RES, params, None, clearance)


def test_with_the_corridor_side_test_a_hall_reaching_into_a_corridor_mouth_keeps_apart_from_the_room() -> None:
    # the border widens on the room's side only, and the segment beyond it leads on to the office: the default
    # one-sided merge takes the room into the hall's segment
    free, labels, points = _mouth(1.0)
    at = {name: (_px(y), _px(x)) for name, (x, y) in points.items()}
    default = _merged(free, labels, SegmentationParams())
    assert default[at["room"]] == default[at["corridor"]] != default[at["office"]]
    # 1.8 m beyond the border the hall holds a disc wider than the 1.6 m border over ``narrowing``: no corridor
    found = _merged(free, labels, replace(SegmentationParams(), corridor_side=True))
    assert len({int(found[p]) for p in at.values()}) == 3


def test_with_the_corridor_side_test_a_long_corridor_still_takes_the_room_it_continues_into() -> None:
    # the same, with 4 m of corridor before the hall: within 2.6 m of the border the corridor keeps its width
    free, labels, points = _mouth(4.0)
    at = {name: (_px(y), _px(x)) for name, (x, y) in points.items()}
    found = _merged(free, labels, replace(SegmentationParams(), corridor_side=True))
    assert found[at["room"]] == found[at["corridor"]] != found[at["office"]]


def _open_room(door_to_office: bool = False, corridor_turns: bool = False) -> np.ndarray:
    """A 2 m corridor with offices off it through 0.9 m doors in a 0.2 m wall, and between two of them a
    1.8 x 4 m room entered at its full width: the corridor's wall runs on, straight, on both sides of the
    opening. ``door_to_office``: the room also has a door into the office beside it; ``corridor_turns``: the
    corridor ends at the room, which it turns into (no wall continues beyond the opening on that side)."""
    free = np.zeros((_px(9), _px(22)), bool)
    _box(free, 1, 1, 9.8 if corridor_turns else 21, 3)
    _box(free, 2, 3.2, 7.8, 7)  # an office and its door
    _box(free, 3, 3, 3.9, 3.2)
    _box(free, 8, 3, 9.8, 7)  # the room, open over its full width
    if not corridor_turns:
        _box(free, 10, 3.2, 14, 7)
        _box(free, 11, 3, 11.9, 3.2)
    if door_to_office:
        _box(free, 9.8, 5, 10, 5.9)
    return free


_OPEN_ROOM = {"corridor": (5, 2), "room": (8.9, 5.5), "office": (4, 5.5)}
_WALL_GAPS = SegmentationParams()
_NO_WALL_GAPS = replace(SegmentationParams(), wall_gap_rooms=False)


def _gap_closed(free: np.ndarray) -> bool:
    """Whether ``wall_gap_lines`` closes the room's opening (the wall line y = 3-3.2 m, x = 8-9.8 m)."""
    lines = wall_gap_lines(free, find_doorways(free, RES, SegmentationParams()), RES, SegmentationParams())
    return bool(lines[_px(3) : _px(3.2), _px(8.2) : _px(9.6)].any())


def test_a_room_entered_at_its_full_width_through_a_gap_in_a_straight_corridor_wall_is_a_room() -> None:
    free = _open_room()
    assert _gap_closed(free)
    found = _labels(free, _OPEN_ROOM, _WALL_GAPS)
    assert len(set(found.values())) == 3 and 0 not in found.values(), found
    # without the rule nothing narrows between the room and the corridor: it is a stub of the corridor
    off = _labels(free, _OPEN_ROOM, _NO_WALL_GAPS)
    assert off["room"] == off["corridor"] != off["office"]


def test_a_space_behind_a_wall_gap_that_has_a_door_further_on_is_no_dead_end() -> None:
    # the room leads on through a door into the office beside it: the gap stays open (it may be a corridor
    # branch with doors along it)
    free = _open_room(door_to_office=True)
    assert not _gap_closed(free)
    assert _labels(free, _OPEN_ROOM, _WALL_GAPS) == _labels(free, _OPEN_ROOM, _NO_WALL_GAPS)


def test_no_gap_is_closed_where_the_corridor_turns_into_the_space() -> None:
    # the corridor ends at the room: on the east side of the opening no wall runs on, the outside is no wall
    free = _open_room(corridor_turns=True)
    assert not _gap_closed(free)
    found = _labels(free, _OPEN_ROOM, _WALL_GAPS)
    assert found["room"] == found["corridor"] != found["office"]


def test_a_hall_behind_a_wide_gap_in_a_corridor_wall_stays_open() -> None:
    # a 9 x 6 m hall behind a 3 m gap: the opening is under ``narrowing`` times the hall's widest disc (6 m), a
    # passage the level tree sees; the rule leaves it to the level tree
    free = np.zeros((_px(11), _px(22)), bool)
    _box(free, 1, 1, 21, 3)
    _box(free, 2, 3.2, 7.8, 7)
    _box(free, 3, 3, 3.9, 3.2)
    _box(free, 8, 3.2, 17, 9.2)  # the hall ...
    _box(free, 11, 3, 14, 3.2)  # ... entered through a 3 m gap in the corridor's wall
    lines = wall_gap_lines(free, find_doorways(free, RES, SegmentationParams()), RES, SegmentationParams())
    assert not lines[_px(3) : _px(3.2), _px(11.2) : _px(13.8)].any()
    # the same gap in front of a 3.2 m wide room is closed
    narrow = free.copy()
    narrow[:, _px(14.2) :] = False
    narrow[_px(1) : _px(3), _px(14.2) : _px(21)] = True  # the corridor runs on
    narrow[_px(3.2) :, _px(10.8) : _px(11)] = False  # the room between walls at x = 10.8 and 14.2 m
    narrow[_px(3.2) :, _px(8) : _px(10.8)] = False
    lines = wall_gap_lines(narrow, find_doorways(narrow, RES, SegmentationParams()), RES, SegmentationParams())
    assert lines[_px(3) : _px(3.2), _px(11.2) : _px(13.8)].any()


_JAMB_WALLS, _NO_JAMB_WALLS = SegmentationParams(), replace(SegmentationParams(), jamb_walls=False)


def _one_segment(labels: np.ndarray, params: SegmentationParams, a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether ``merge_continuations`` gives the points ``a`` and ``b`` (x, y in metres) one segment."""
    merged = merge_continuations(labels, border_pairs(labels), RES, params)
    return bool(merged[_px(a[1]), _px(a[0])] == merged[_px(b[1]), _px(b[0])])


def _corridor_with_bump(depth: float) -> np.ndarray:
    """A 2.4 m corridor (y 1-3.4) cut in two segments at x = 6 m, where a 0.45 m wide bump ``depth`` deep stands
    against its north wall (a pillar or a bin that the grid joins to the wall): the border runs from the bump's
    tip to the south wall."""
    labels = np.zeros((_px(4.4), _px(12)), np.uint16)
    labels[_px(1) : _px(3.4), _px(0.5) : _px(6)] = 1
    labels[_px(1) : _px(3.4), _px(6) : _px(11.5)] = 2
    labels[_px(1) : _px(1 + depth), _px(5.55) : _px(6.45)] = 0  # the bump, centred on the cut
    return labels


def test_a_corridor_cut_at_a_bump_on_its_wall_is_one_segment() -> None:
    # past the 0.6 m bump the corridor's space at 1 m from the 1.8 m border reaches 2.4 m across: it widens by
    # more than ``jamb_extent`` on both sides, like a doorway's, but past one end only and by the bump's depth
    labels = _corridor_with_bump(0.6)
    assert _one_segment(labels, _JAMB_WALLS, (2, 2), (10, 2))
    assert not _one_segment(labels, _NO_JAMB_WALLS, (2, 2), (10, 2))


def test_a_door_in_a_rooms_corner_and_a_door_between_jambs_stay_doorways() -> None:
    # two 4 m rooms side by side, y 1-5, with a 0.15 m partition at x = 5 m from y = 2.2 m down: the 1.2 m opening
    # between them is flush with the north wall (one jamb on both sides), and the partition runs on for 2.8 m
    corner = np.zeros((_px(6), _px(10.5)), np.uint16)
    corner[_px(1) : _px(5), _px(1) : _px(5)] = 1
    corner[_px(1) : _px(5), _px(5.15) : _px(9.15)] = 2
    corner[_px(1) : _px(2.2), _px(5) : _px(5.15)] = 1
    for params in (_JAMB_WALLS, _NO_JAMB_WALLS):
        assert not _one_segment(corner, params, (3, 3), (7, 3))
    # the same opening in the middle of the partition (jambs at both ends)
    middle = corner.copy()
    middle[_px(1) : _px(2.2), _px(5) : _px(5.15)] = 0
    middle[_px(2.4) : _px(3.6), _px(5) : _px(5.15)] = 1
    for params in (_JAMB_WALLS, _NO_JAMB_WALLS):
        assert not _one_segment(middle, params, (3, 3), (7, 3))
    # a stub of wall half across the corridor runs on past the space's reach at ``jamb_offset``: a jamb, the
    # 1.2 m border beside it stays a doorway
    assert not _one_segment(_corridor_with_bump(1.2), _JAMB_WALLS, (2, 2.8), (10, 2.8))


def _bins_by_a_corridor_wall() -> np.ndarray:
    """A 13 m corridor (y 4.575-6.925) between two rows of three offices with 0.9 m doors; two 0.45 m bins stand
    0.05 m (a pixel) off its north wall, which a turned grid joins to the wall."""
    free = np.zeros((_px(12), _px(14)), bool)
    _box(free, 0.5, 0.5, 13.5, 11.5)
    for y in (4.5, 7.0):
        free[_px(y - 0.075) : _px(y + 0.075), :] = False
        for x in (2.5, 6.75, 11.25):
            _box(free, x - 0.45, y - 0.15, x + 0.45, y + 0.15)
    for x in (4.5, 9.0):
        free[:, _px(x - 0.075) : _px(x + 0.075)] &= np.arange(free.shape[0])[:, None] >= _px(4.5)
        free[_px(7.0) :, _px(x - 0.075) : _px(x + 0.075)] = False
    for x in (4.0, 9.5):
        free[_px(4.625) : _px(5.075), _px(x) : _px(x + 0.45)] = False
    return free


def test_a_corridor_with_bins_by_its_wall_is_one_segment_however_the_map_is_turned() -> None:
    drawn = _bins_by_a_corridor_wall()
    corridor = [(1.5, 5.75), (6.75, 5.75), (12.5, 5.75)]
    offices = [(2.5, 2.5), (6.75, 2.5), (11.25, 2.5), (2.5, 9), (6.75, 9), (11.25, 9)]
    split_without = 0
    for angle in (0.0, 23.0, 61.0):
        frame = AlignedFrame.turning(drawn.shape, angle)
        free = frame.to_canvas(drawn)
        for params in (_JAMB_WALLS, _NO_JAMB_WALLS):
            labels = segment_rooms(OccupancyGrid(free, RES), params).labels
            found = []
            for x, y in corridor + offices:
                row, col = frame.canvas_point(y / RES, x / RES)
                found.append(int(labels[round(row), round(col)]))
            if params.jamb_walls:
                assert len(set(found[:3])) == 1, (angle, found)
                assert len(set(found)) == 1 + len(offices), (angle, found)  # every office apart
            else:
                split_without += len(set(found[:3])) > 1
    assert split_without  # without the rule the corridor is cut at a bin at some angle


_NO_PASSAGE_JAMBS = replace(SegmentationParams(), passage_jambs=False)


def _merged_with_clearance(labels: np.ndarray, params: SegmentationParams, a: tuple[float, float],
                           b: tuple[float, float]) -> bool:
    """Whether ``merge_continuations``, given the free space's clearance, gives the points ``a`` and ``b`` (x, y
    in metres) one segment."""
    clearance = distance_metres(labels > 0, RES) / RES
    merged = merge_continuations(labels, border_pairs(labels), RES, params, None, clearance)
    return bool(merged[_px(a[1]), _px(a[0])] == merged[_px(b[1]), _px(b[0])])


def _corridor_bend() -> np.ndarray:
    """A 3 m corridor (x 6-9 m, down to y = 8 m: segment 1) that turns a corner into a 2.5 m corridor (y 8-10.5 m,
    x 1-9 m: segment 2, with the corner square), cut at y = 8 m from the end of a 0.6 m lip of the inner wall
    (x 6-6.6 m) to the outer wall; each corridor leads on to an office through a 0.9 m door (segments 3 and 4)."""
    labels = np.zeros((_px(15), _px(13)), np.uint16)
    labels[_px(1) : _px(8), _px(6) : _px(9)] = 1
    labels[_px(7.85) : _px(8), _px(6) : _px(6.6)] = 0  # the lip
    labels[_px(8) : _px(10.5), _px(1) : _px(9)] = 2
    labels[_px(2) : _px(6), _px(9.15) : _px(12)] = 3
    labels[_px(3) : _px(3.9), _px(9) : _px(9.15)] = 3
    labels[_px(10.65) : _px(14), _px(1) : _px(5)] = 4
    labels[_px(10.5) : _px(10.65), _px(2) : _px(2.9)] = 4
    return labels


def test_a_corridor_cut_where_it_turns_a_corner_is_one_segment() -> None:
    # beyond the 2.4 m cut the space widens on both sides: past the lip by 0.6 m above it, and below it past the
    # lip's end by the whole 1 m, along the other corridor, as the space beside a jamb whose wall runs on would;
    # but the cut is at least 0.7 times the widest disc on both sides (3 m above, 2.9 m in the corner) and both
    # segments lead on to offices: a passage, not a door
    labels = _corridor_bend()
    assert _merged_with_clearance(labels, _JAMB_WALLS, (7.5, 4), (3, 9.25))
    assert not _merged_with_clearance(labels, _NO_PASSAGE_JAMBS, (7.5, 4), (3, 9.25))
    # the offices stay apart from the corridor
    for office in ((10.5, 4), (3, 12)):
        assert not _merged_with_clearance(labels, _JAMB_WALLS, office, (7.5, 4))


def test_a_door_or_a_wide_opening_in_a_rooms_corner_stays_a_doorway_across_passages() -> None:
    # the 1.2 m door in the corner of two 4 m rooms, both rooms leading on to a corridor (y 5.15-7) through
    # doors: the door is narrower than 0.7 times either room's widest disc, so the one-jamb case holds
    corner = np.zeros((_px(8), _px(10.5)), np.uint16)
    corner[_px(1) : _px(5), _px(1) : _px(5)] = 1
    corner[_px(1) : _px(5), _px(5.15) : _px(9.15)] = 2
    corner[_px(1) : _px(2.2), _px(5) : _px(5.15)] = 1
    corner[_px(5.15) : _px(7), _px(1) : _px(9.15)] = 3
    corner[_px(5) : _px(5.15), _px(2) : _px(2.9)] = 1
    corner[_px(5) : _px(5.15), _px(7) : _px(7.9)] = 2
    for params in (_JAMB_WALLS, _NO_PASSAGE_JAMBS):
        assert not _merged_with_clearance(corner, params, (3, 3), (7, 3))
    # two 3 m rooms (x 1-4 and 4.15-7.15, y 1-8) open to each other through 2.4 m at the north wall, wider than
    # 0.7 times their 3 m disc; the west room is a dead end (the east one has a door to a corridor, y 9.15-11):
    # the opening leads on on one side only, so it stays a doorway
    wide = np.zeros((_px(12), _px(8.5)), np.uint16)
    wide[_px(1) : _px(8), _px(1) : _px(4)] = 1
    wide[_px(1) : _px(8), _px(4.15) : _px(7.15)] = 2
    wide[_px(1) : _px(3.4), _px(4) : _px(4.15)] = 1
    wide[_px(9.15) : _px(11), _px(1) : _px(7.15)] = 3
    wide[_px(8) : _px(9.15), _px(5) : _px(5.9)] = 2
    for params in (_JAMB_WALLS, _NO_PASSAGE_JAMBS):
        assert not _merged_with_clearance(wide, params, (2.5, 5), (5.5, 5))


def _door_in_thick_wall(wall: float, corners: bool) -> tuple[np.ndarray, slice, slice]:
    """A 2 m corridor and an office behind a wall ``wall`` metres thick with a 0.9 m door; with ``corners``,
    the jambs' corners are ragged at both faces of the wall (a bump of three pixels set back one pixel from
    each jamb, as a turned frame's resampling draws them), one row more across the wall on each side."""
    free = np.zeros((_px(9), _px(10)), bool)
    _box(free, 1, 1, 9, 3)  # the corridor
    _box(free, 2, 3 + wall, 8, 7.6)  # the office
    _box(free, 4.5, 3, 5.4, 3 + wall)  # the door
    rows, cols = slice(_px(3), _px(3 + wall)), slice(_px(4.5), _px(5.4))
    if corners:
        for row in (_px(3) - 1, _px(3 + wall)):
            free[row, cols.start - 6 : cols.start - 3] = False
            free[row, cols.stop + 2 : cols.stop + 5] = False
    return free, rows, cols


def test_a_door_whose_jambs_have_ragged_corners_measures_as_deep_as_the_wall() -> None:
    # a 0.6 m wall (12 pixels, wall_thickness) with a ragged corner row at each face: 14 rows across the door
    free, rows, cols = _door_in_thick_wall(0.6, corners=True)
    doors = find_doorways(free, RES, SegmentationParams()).doors
    assert doors[rows, cols].all(), "the door is a doorway"
    # without the rule the corner rows count: 14 rows, thicker than a wall, no candidate
    off = find_doorways(free, RES, replace(SegmentationParams(), jamb_corners=False)).doors
    assert not off[rows, cols].any()
    # the same door with square corners is a doorway either way
    square, rows, cols = _door_in_thick_wall(0.6, corners=False)
    assert find_doorways(square, RES, replace(SegmentationParams(), jamb_corners=False)).doors[rows, cols].all()


def test_an_opening_as_deep_as_its_corner_rows_without_corners_stays_out() -> None:
    # a 0.7 m deep opening (14 rows, each of the door's width): no corner rows to leave out, thicker than a wall
    free, rows, cols = _door_in_thick_wall(0.7, corners=False)
    assert not find_doorways(free, RES, SegmentationParams()).doors[rows, cols].any()


def test_doors_in_a_turned_half_metre_wall_are_doorways() -> None:
    # four offices off a corridor behind a 0.5 m wall (10 pixels, under wall_thickness), each with a 0.9 m door;
    # turned, the doorway frame's resampling thickens the wall and makes the jambs' corners ragged
    free = np.zeros((_px(12), _px(20)), bool)
    _box(free, 1, 2, 19, 4)
    centres = []
    for i in range(4):
        x0 = 1.5 + 4.3 * i
        _box(free, x0, 4.5, x0 + 4, 8)
        _box(free, x0 + 1.5, 4, x0 + 2.4, 4.5)
        centres.append(((_px(4) + _px(4.5)) / 2, (_px(x0 + 1.5) + _px(x0 + 2.4)) / 2))
    for angle in (7.0, 77.0):
        frame = AlignedFrame.turning(free.shape, angle)
        turned = frame.to_canvas(free)
        points = [(round(r), round(c)) for r, c in (frame.canvas_point(r, c) for r, c in centres)]
        assert _doors_at(turned, points, SegmentationParams()) == 4, angle
        assert _doors_at(turned, points, replace(SegmentationParams(), jamb_corners=False)) == 0, angle


def _doors_at(free: np.ndarray, points: list[tuple[int, int]], params: SegmentationParams) -> int:
    """How many of ``points`` have a doorway pixel within two pixels."""
    doors = find_doorways(free, RES, params).doors
    return sum(bool(doors[r - 2 : r + 3, c - 2 : c + 3].any()) for r, c in points)
