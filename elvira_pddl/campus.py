"""A deterministic, seeded campus generator: buildings of several floors, stairs and lifts, outdoor paths.

Each building has one floor plan (the office generator's corridors and offices, ``generator.office_layout``)
repeated on every floor, with its own places on each floor: a room centre, door places, 5-11 places a room in
all. The first corridor segment of every floor has a ``lift`` place, and the first and last segments a
``stairs`` place; the lift and stairs places of consecutive floors are connected (``LIFT_M`` and ``STAIRS_M``
metres: what a floor costs the robot). The first corridor segment of the ground floor (floor 0) has the
entrance, a door to the building's yard outdoors. Buildings stand on a grid; the yards of neighbouring
buildings are joined by outdoor paths, rooms of their own with a waypoint every ``WAYPOINT_M`` metres.
Outdoor places have no ``building``/``floor``. Boxes stand in stacks of one to three in offices.

Place ids: ``bld3-f2-r17-c`` (centre of room 17 on floor 2 of building 3), ``...-d5`` (its door to room 5),
``...-p4``, ``...-lift``, ``...-s1``/``-s2`` (stairs), ``bld3-f0-r0-e`` (the entrance); ``yard3-c``,
``path1-2-w3``. The robot starts at the centre of the entrance corridor of building 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from elvira_pddl.capacity import check_fits
from elvira_pddl.errors import UsageError
from elvira_pddl.generator import (
    RoomRect,
    check_size,
    door_points,
    office_layout,
    place_boxes,
    room_connections,
)
from elvira_pddl.world import Connection, Place, World

LIFT_M = 5.0
STAIRS_M = 8.0
ENTRANCE_M = 2.0
WAYPOINT_M = 15.0
#: open space between the footprints of neighbouring buildings (metres)
GAP_M = 30.0
#: places a room (centre and doors included), drawn uniformly
PLACES_PER_ROOM = (5, 11)
#: memory a place costs once loaded, with its hierarchy and ground problem (measured on campus-l, see the docs)
BYTES_PER_PLACE = 6_000
BYTES_PER_BOX = 2_000


@dataclass(frozen=True)
class CampusSize:
    """The numbers of a campus: buildings, floors a building, rooms a floor, boxes."""

    buildings: int
    floors: int
    rooms: int
    boxes: int

    def estimated_places(self) -> int:
        """About how many places the campus will have (the mean room size, stairs, lift and paths)."""
        per_room = sum(PLACES_PER_ROOM) / 2 + 0.5
        per_floor = self.rooms * per_room + 3
        outdoor = self.buildings * 2 + 2 * self.buildings * 4
        return int(self.buildings * self.floors * per_floor + outdoor)

    def estimated_bytes(self) -> float:
        return self.estimated_places() * BYTES_PER_PLACE + self.boxes * BYTES_PER_BOX


def _prefixed(rect: RoomRect, prefix: str, dx: float, dy: float) -> RoomRect:
    return RoomRect(f"{prefix}{rect.id}", rect.x0 + dx, rect.y0 + dy, rect.x1 + dx, rect.y1 + dy, rect.corridor)


class _Builder:
    """Accumulates places and connections."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.places: dict[str, Place] = {}
        self.connections: list[Connection] = []
        self.room_places: dict[str, list[str]] = {}

    def add(self, pid: str, x: float, y: float, room: str, kind: str, building: str | None = None,
            floor: int | None = None) -> str:
        self.places[pid] = Place(pid, round(x, 3), round(y, 3), room, kind, building, floor)
        self.room_places.setdefault(room, []).append(pid)
        return pid

    def connect(self, a: str, b: str, length: float) -> None:
        self.connections.append(Connection(a, b, round(length, 3)))


def _floor(builder: _Builder, rooms: list[RoomRect], doors: list[tuple[str, str]], building: str, floor: int,
           prefix: str) -> list[RoomRect]:
    """The places and connections of one floor; returns its rooms (ids with the floor's prefix)."""
    rng = builder.rng
    by_id = {r.id: r for r in rooms}
    floor_rooms = [_prefixed(r, prefix, 0.0, 0.0) for r in rooms]
    for r in floor_rooms:
        builder.add(f"{r.id}-c", (r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2, r.id, "room-centre", building, floor)
    for a, b in doors:
        (ax, ay), (bx, by) = door_points(by_id[a], by_id[b])
        da = builder.add(f"{prefix}{a}-d{b[1:]}", ax, ay, prefix + a, "door", building, floor)
        db = builder.add(f"{prefix}{b}-d{a[1:]}", bx, by, prefix + b, "door", building, floor)
        builder.connect(da, db, 1.0)
    corridors = [r for r in floor_rooms if r.corridor]
    first, last = corridors[0], corridors[-1]
    builder.add(f"{first.id}-lift", first.x0 + 1.0, first.y1 - 0.6, first.id, "lift", building, floor)
    builder.add(f"{first.id}-s1", first.x0 + 2.5, first.y1 - 0.6, first.id, "stairs", building, floor)
    if last is not first:
        builder.add(f"{last.id}-s2", last.x1 - 1.0, last.y1 - 0.6, last.id, "stairs", building, floor)
    if floor == 0:
        builder.add(f"{first.id}-e", first.x0 + 0.5, (first.y0 + first.y1) / 2, first.id, "door", building, floor)
    low, high = PLACES_PER_ROOM
    for r in floor_rooms:
        have = len(builder.room_places[r.id])
        for k in range(max(0, int(rng.integers(low, high + 1)) - have)):
            x = rng.uniform(r.x0 + 0.6, r.x1 - 0.6)
            y = rng.uniform(r.y0 + 0.6, r.y1 - 0.6)
            builder.add(f"{r.id}-p{k + 1}", x, y, r.id, "place", building, floor)
        builder.connections.extend(room_connections(builder.places, builder.room_places[r.id], rng))
    return floor_rooms


def _link_floors(builder: _Builder, below: str, above: str, last_corridor: str | None) -> None:
    """Lift and stairs between two consecutive floors (prefixes ``below`` and ``above``)."""
    builder.connect(f"{below}r0-lift", f"{above}r0-lift", LIFT_M)
    builder.connect(f"{below}r0-s1", f"{above}r0-s1", STAIRS_M)
    if last_corridor is not None:
        builder.connect(f"{below}{last_corridor}-s2", f"{above}{last_corridor}-s2", STAIRS_M)


def generate_campus(buildings: int, floors: int, rooms: int, seed: int, n_boxes: int = 0,
                    name: str | None = None) -> World:
    """A campus of ``buildings`` buildings of ``floors`` floors with ``rooms`` rooms a floor and ``n_boxes`` boxes.

    Sizes that would not fit in this machine's memory are refused before anything is built (``UsageError``).
    """
    for value, option in ((buildings, "--buildings"), (floors, "--floors"), (rooms, "--rooms")):
        if value < 1:
            raise UsageError(f"{option} must be at least 1")
    if n_boxes < 0:
        raise UsageError("--boxes must be >= 0")
    size = CampusSize(buildings, floors, rooms, n_boxes)
    check_size(size.estimated_places(), n_boxes)
    check_fits(f"a campus of {buildings} x {floors} x {rooms} rooms (about {size.estimated_places():,} places)",
               size.estimated_bytes(), UsageError)
    rng = np.random.default_rng(seed)
    builder = _Builder(rng)
    plans = [office_layout(rooms, rng) for _ in range(buildings)]
    widths = [max(r.x1 for r in p[0]) - min(r.x0 for r in p[0]) for p in plans]
    heights = [max(r.y1 for r in p[0]) - min(r.y0 for r in p[0]) for p in plans]
    columns = max(1, math.ceil(math.sqrt(buildings)))
    pitch_x, pitch_y = max(widths) + GAP_M, max(heights) + GAP_M
    offices: list[RoomRect] = []
    for b, (layout_rooms, doors) in enumerate(plans):
        row, col = divmod(b, columns)
        dx, dy = col * pitch_x + GAP_M, row * pitch_y + GAP_M
        shifted = [_prefixed(r, "", dx, dy) for r in layout_rooms]
        corridors = [r.id for r in shifted if r.corridor]
        last_corridor = corridors[-1] if len(corridors) > 1 else None
        building = f"bld{b}"
        for f in range(floors):
            prefix = f"{building}-f{f}-"
            floor_rooms = _floor(builder, shifted, doors, building, f, prefix)
            offices.extend(r for r in floor_rooms if not r.corridor)
            if f > 0:
                _link_floors(builder, f"{building}-f{f - 1}-", prefix, last_corridor)
        entrance = builder.places[f"{building}-f0-r0-e"]
        yard = f"yard{b}"
        door = builder.add(f"{yard}-d", entrance.x - ENTRANCE_M, entrance.y, yard, "door")
        centre = builder.add(f"{yard}-c", entrance.x - ENTRANCE_M - 4.0, entrance.y, yard, "room-centre")
        builder.connect(entrance.id, door, ENTRANCE_M)
        builder.connect(door, centre, 4.0)
    for b in range(buildings):
        row, col = divmod(b, columns)
        for other in (b + 1 if col + 1 < columns else -1, b + columns):
            if 0 <= other < buildings:
                _path(builder, b, other)
    boxes = place_boxes(builder.places, builder.room_places, offices, n_boxes, rng)
    return World(
        name=name or f"campus-{buildings}x{floors}x{rooms}-s{seed}",
        places=builder.places,
        connections=builder.connections,
        boxes=boxes,
        robot="bld0-f0-r0-c",
    )


def _path(builder: _Builder, a: int, b: int) -> None:
    """An outdoor path from the yard of building ``a`` to that of building ``b``, a waypoint every WAYPOINT_M."""
    start, end = builder.places[f"yard{a}-c"], builder.places[f"yard{b}-c"]
    length = math.hypot(end.x - start.x, end.y - start.y)
    count = max(1, round(length / WAYPOINT_M) - 1)
    room = f"path{a}-{b}"
    previous = start.id
    for k in range(1, count + 1):
        t = k / (count + 1)
        kind = "room-centre" if k == (count + 1) // 2 else "place"
        pid = builder.add(f"{room}-w{k}", start.x + t * (end.x - start.x), start.y + t * (end.y - start.y), room,
                          kind)
        builder.connect(previous, pid, length / (count + 1))
        previous = pid
    builder.connect(previous, end.id, length / (count + 1))

