"""Synthetic buildings drawn with OpenCV (metres, y down from the image's top-left corner), with known rooms.

Each drawing returns the map image (255 free, 0 wall) and named interior points of the rooms, so that tests
can check which points share a room. Walls are 0.15 m thick, doors 0.9 m unless stated.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import cv2
import numpy as np

from elvira_pddl.anchoring.gridmap import OccupancyGrid

WALL = 0.15


@dataclass(frozen=True)
class Building:
    """A drawn map: image, the grid at ``resolution`` and interior points (metres, image frame) per room."""

    image: np.ndarray
    resolution: float
    rooms: dict[str, list[tuple[float, float]]]

    def grid(self, resolution: float | None = None) -> OccupancyGrid:
        """The map as a grid, optionally resampled to another resolution (a cell is free only when all of the
        map's pixels it covers are free, as a mapper would mark it)."""
        free = self.image >= 250
        if resolution is None or resolution == self.resolution:
            return OccupancyGrid(free, self.resolution, source="drawn")
        factor = round(resolution / self.resolution)
        rows, cols = (free.shape[0] // factor) * factor, (free.shape[1] // factor) * factor
        coarse = free[:rows, :cols].reshape(rows // factor, factor, cols // factor, factor).all(axis=(1, 3))
        return OccupancyGrid(coarse, self.resolution * factor, source="drawn")


class Canvas:
    """A drawing of ``width`` x ``height`` metres, all obstacle until free areas are drawn."""

    def __init__(self, width: float, height: float, resolution: float = 0.05) -> None:
        self.res = resolution
        self.image = np.zeros((self.px(height), self.px(width)), np.uint8)

    def px(self, metres: float) -> int:
        return round(metres / self.res)

    def free(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """Free rectangle [x0, x1] x [y0, y1] (metres)."""
        cv2.rectangle(self.image, (self.px(x0), self.px(y0)), (self.px(x1) - 1, self.px(y1) - 1), 255, -1)

    def block(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """Obstacle rectangle (walls, furniture)."""
        cv2.rectangle(self.image, (self.px(x0), self.px(y0)), (self.px(x1) - 1, self.px(y1) - 1), 0, -1)

    def hwall(self, y: float, x0: float, x1: float) -> None:
        """Horizontal wall from x0 to x1, centred on y."""
        self.block(x0, y - WALL / 2, x1, y + WALL / 2)

    def vwall(self, x: float, y0: float, y1: float) -> None:
        """Vertical wall from y0 to y1, centred on x."""
        self.block(x - WALL / 2, y0, x + WALL / 2, y1)

    def hdoor(self, y: float, x: float, width: float = 0.9) -> None:
        """Opening of ``width`` centred on x in a horizontal wall at y."""
        self.free(x - width / 2, y - WALL, x + width / 2, y + WALL)

    def vdoor(self, x: float, y: float, width: float = 0.9) -> None:
        """Opening of ``width`` centred on y in a vertical wall at x."""
        self.free(x - WALL, y - width / 2, x + WALL, y + width / 2)

    def building(self, rooms: dict[str, list[tuple[float, float]]]) -> Building:
        return Building(self.image.copy(), self.res, rooms)


def ring_building() -> Building:
    """A 30 x 20 m floor: a ring corridor around a solid core, offices outside it.

    Between the walls the corridor is 1.5 m wide on the north side, 2.5 m on the east side and 1.2 m on the
    south side (width steps at the corners, no doors); the west side tapers from 1.9 to 1.5 m. Six offices on
    the north side, four on the south side, each with a 0.9 m door; a room on the west side with a 0.9 m door
    and one on the east side with 1.8 m double doors.
    """
    c = Canvas(30, 20)
    c.free(0.5, 0.5, 29.5, 19.5)
    # the solid core; corridor: north y 5-6.6, east x 24.4-27, south y 15.2-16.5, west tapering
    core = np.array([[c.px(4.5), c.px(6.6)], [c.px(24.4), c.px(6.6)], [c.px(24.4), c.px(15.2)],
                     [c.px(4.1), c.px(15.2)]], np.int32)
    cv2.fillPoly(c.image, [core], 0)
    c.hwall(16.5, 2.5, 27.0)  # south offices' wall
    c.hwall(5.0, 2.5, 27.0)  # north offices' wall
    c.vwall(2.5, 0.5, 19.5)  # west offices' wall (the west strip is one long room)
    c.vwall(27.0, 0.5, 19.5)  # east room's wall
    rooms: dict[str, list[tuple[float, float]]] = {}
    xs = [2.5, 6.6, 10.7, 14.8, 18.9, 23.0, 27.0]
    for i, (x0, x1) in enumerate(itertools.pairwise(xs)):
        if i:
            c.vwall(x0, 0.5, 5.0)
        c.hdoor(5.0, (x0 + x1) / 2)
        rooms[f"north{i}"] = [((x0 + x1) / 2, 2.5)]
    xs = [2.5, 9.0, 15.5, 22.0, 27.0]
    for i, (x0, x1) in enumerate(itertools.pairwise(xs)):
        if i:
            c.vwall(x0, 16.5, 19.5)
        c.hdoor(16.5, (x0 + x1) / 2)
        rooms[f"south{i}"] = [((x0 + x1) / 2, 18.0)]
    c.vdoor(27.0, 10.0, width=1.8)
    c.vdoor(2.5, 10.0)
    rooms["east"] = [(28.2, 10.0)]
    rooms["west"] = [(1.5, 10.0)]
    rooms["corridor"] = [(12.0, 5.8), (25.7, 10.0), (14.0, 15.85), (3.5, 10.0), (25.7, 5.8), (3.3, 15.8)]
    return c.building(rooms)


def cubicle_building() -> Building:
    """A 1.6 m aisle (y 3-4.6) with open-front cubicles 3 m wide and 2.2 m deep on both sides.

    Each cubicle's front has a 1 m stub of wall at one end and a 2.0 m opening; a room at the aisle's east end
    has a 0.9 m door.
    """
    c = Canvas(20, 8)
    c.free(0.5, 0.5, 19.5, 7.5)
    c.hwall(0.5 + 2.2 + WALL / 2, 0.5, 15.5)
    rooms: dict[str, list[tuple[float, float]]] = {}
    north_front, south_front = 2.75, 4.85
    for i in range(5):
        x0 = 0.5 + 3.0 * i
        c.vwall(x0, 0.5, north_front)
        c.vwall(x0, south_front, 7.5)
        c.hwall(north_front, x0, x0 + 1.0)  # front stub, 2 m open
        c.hwall(south_front, x0, x0 + 1.0)
        rooms[f"n{i}"] = [(x0 + 1.5, 1.5)]
        rooms[f"s{i}"] = [(x0 + 1.5, 6.3)]
    c.vwall(15.5, 0.5, north_front)
    c.vwall(15.5, south_front, 7.5)
    c.vwall(16.5, 0.5, 7.5)
    c.vdoor(16.5, 3.8)
    c.block(15.5, 0.5, 16.5, north_front)
    c.block(15.5, south_front, 16.5, 7.5)
    rooms["aisle"] = [(2.0, 3.8), (8.0, 3.8), (14.0, 3.8)]
    rooms["end"] = [(18.0, 4.0)]
    return c.building(rooms)


def l_room_building(arm_width: float) -> Building:
    """An L-shaped room (a 5 x 5 m part and a 4 m arm of ``arm_width``) with a 0.9 m door to a 2 m corridor."""
    c = Canvas(14, 10)
    c.free(0.5, 0.5, 5.5, 5.5)
    c.free(5.5, 0.5, 9.5, 0.5 + arm_width)
    c.free(0.5, 5.5 + WALL, 13.5, 7.5 + WALL)  # corridor below
    c.hdoor(5.5 + WALL / 2, 3.0)
    c.free(10.0, 0.5, 13.5, 5.5)  # another room east, door into the corridor
    c.hdoor(5.5 + WALL / 2, 11.5)
    return c.building({"L": [(3.0, 3.0), (8.5, 0.5 + arm_width / 2)], "corridor": [(1.5, 6.6), (12.5, 6.6)],
                       "east": [(11.75, 3.0)]})


def furnished_office_building() -> Building:
    """Two 5 x 4 m offices off a 2 m corridor: desks along the walls, a 2 x 1 m table in the middle, chairs."""
    c = Canvas(12, 9)
    c.free(0.5, 0.5, 11.5, 8.5)
    c.hwall(4.5, 0.5, 11.5)
    c.hwall(6.5, 0.5, 11.5)
    c.vwall(6.0, 0.5, 4.5)
    c.hdoor(4.5, 3.0)
    c.hdoor(4.5, 9.0)
    for x0 in (0.5, 6.0 + WALL / 2):
        c.block(x0, 0.5, x0 + 0.8, 4.0)  # a desk row along the west wall, 0.8 m deep
        c.block(x0 + 2.0, 1.8, x0 + 4.0, 2.8)  # a 2 x 1 m table
        for k in range(4):  # chairs around it
            c.block(x0 + 2.1 + 0.5 * k, 1.45, x0 + 2.4 + 0.5 * k, 1.7)
    c.free(0.5, 6.5 + WALL / 2, 11.5, 8.5)
    c.hdoor(6.5, 6.0, width=1.0)
    return c.building({"west": [(2.0, 1.0), (4.5, 3.5)], "east": [(7.5, 1.0), (10.0, 3.5)],
                       "corridor": [(1.0, 5.5), (11.0, 5.5)], "south": [(6.0, 7.6)]})


def wide_section_corridor() -> Building:
    """A 1.6 m corridor (y 3-4.6) with two 4 m long sections widened to 2.6 m (waiting areas), ten 3.3 m offices
    north of it with 0.9 m doors, except office ``o5`` which opens with 1.8 m double doors."""
    c = Canvas(34, 9)
    c.free(0.5, 0.5, 33.5, 8.5)
    c.block(0.5, 4.6, 33.5, 8.5)
    for x0 in (4.0, 18.0):
        c.free(x0, 4.5, x0 + 4.0, 5.6)
    c.hwall(3.0, 0.5, 33.5)
    rooms: dict[str, list[tuple[float, float]]] = {}
    xs = [0.5 + 3.3 * i for i in range(10)] + [33.5]
    for i, (x0, x1) in enumerate(itertools.pairwise(xs)):
        if i:
            c.vwall(x0, 0.5, 3.0)
        c.hdoor(3.0, (x0 + x1) / 2, width=1.8 if i == 5 else 0.9)
        rooms[f"o{i}"] = [((x0 + x1) / 2, 1.5)]
    rooms["corridor"] = [(1.5, 3.8), (6.0, 4.6), (13.0, 3.8), (20.0, 4.6), (30.0, 3.8)]
    return c.building(rooms)


def scanned_room_building() -> Building:
    """A 6 x 5 m room as a laser scan sees it: through its open 0.9 m door in the east wall a wedge of free
    space fans out outside the building (3 m long, 2.4 m wide at its end); behind the glass of a window in the
    north wall a wedge of scanned space 1.2 m deep and 3 m² large (cut off from the room by the window's frame line); a
    0.8 x 1.0 m alcove off the south wall; free specks of a few pixels in the unknown space around."""
    c = Canvas(14, 12)
    c.free(2.0, 4.0, 8.0, 9.0)  # the room
    c.free(3.0, 9.0, 4.0, 9.8)  # the alcove
    c.free(8.0, 6.05, 8.15, 6.95)  # the door through the 0.15 m east wall: x 8.0-8.15
    wedge = np.array([[c.px(8.15), c.px(6.05)], [c.px(11.15), c.px(5.3)], [c.px(11.15), c.px(7.7)],
                      [c.px(8.15), c.px(6.95)]], np.int32)
    cv2.fillPoly(c.image, [wedge], 255)
    window = np.array([[c.px(4.0), c.px(3.85)], [c.px(6.0), c.px(3.85)], [c.px(6.5), c.px(2.65)],
                       [c.px(3.5), c.px(2.65)]], np.int32)
    cv2.fillPoly(c.image, [window], 255)  # beyond the window line at y 3.85-4.0 (an obstacle)
    for x, y in ((1.0, 1.0), (12.5, 10.5), (1.2, 10.8), (12.8, 1.5)):
        c.free(x, y, x + 0.1, y + 0.1)  # 2 x 2 px specks
    return c.building({"room": [(3.0, 5.0), (7.0, 8.0), (3.5, 9.5)], "door_wedge": [(8.5, 6.5), (10.8, 6.5)],
                       "window_wedge": [(5.0, 3.3)]})

