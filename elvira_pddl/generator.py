"""A deterministic, seeded office-building world generator.

The building has rows of corridor segments; each segment has up to two offices on each side. Every room
(office or corridor segment) gets a centre place, a door place for each doorway, and further places up to a
total of 4-10 per room. A doorway is two door places, one in each room, joined by a short connection. Boxes of
two colours stand in stacks of one to three at places inside offices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from elvira_pddl.errors import UsageError
from elvira_pddl.world import Box, Connection, Place, World

SEGMENT_LENGTH = 8.0  # metres of corridor per segment
CORRIDOR_WIDTH = 2.4
OFFICE_DEPTH = 5.0
ROW_PITCH = CORRIDOR_WIDTH + 2 * OFFICE_DEPTH + 1.0
COLOURS = ("red", "green")


@dataclass(frozen=True)
class RoomRect:
    """A rectangular room of a floor plan (metres); ``corridor`` for corridor segments."""

    id: str
    x0: float
    y0: float
    x1: float
    y1: float
    corridor: bool


def office_layout(n_rooms: int, rng: np.random.Generator) -> tuple[list[RoomRect], list[tuple[str, str]]]:
    """Rooms as rectangles (ids ``r0``, ``r1``, ...; corridor segments first) and the doorways between them."""
    segments = max(1, math.ceil(n_rooms / 5))
    per_row = max(1, math.ceil(math.sqrt(segments * 2)))
    rooms: list[RoomRect] = []
    doors: list[tuple[str, str]] = []
    seg_ids: list[list[str]] = []
    offices_left = n_rooms - segments
    counter = 0
    for s in range(segments):
        row, col = divmod(s, per_row)
        x0, yc = col * SEGMENT_LENGTH, row * ROW_PITCH
        seg = RoomRect(f"r{counter}", x0, yc, x0 + SEGMENT_LENGTH, yc + CORRIDOR_WIDTH, True)
        counter += 1
        rooms.append(seg)
        if col == 0:
            seg_ids.append([])
        elif seg_ids[-1]:
            doors.append((seg_ids[-1][-1], seg.id))
        seg_ids[-1].append(seg.id)
    # rows are joined at their first segment, and at their last one when the row above is as long
    for r in range(1, len(seg_ids)):
        doors.append((seg_ids[r - 1][0], seg_ids[r][0]))
        if len(seg_ids[r]) == len(seg_ids[r - 1]) and rng.random() < 0.5:
            doors.append((seg_ids[r - 1][-1], seg_ids[r][-1]))
    by_id = {r.id: r for r in rooms}
    slots = []
    for seg_row in seg_ids:
        for sid in seg_row:
            seg = by_id[sid]
            for side in (-1, 1):
                for half in (0, 1):
                    slots.append((sid, side, half))
    order = rng.permutation(len(slots))[:offices_left]
    previous: dict[tuple[str, int], str] = {}
    for idx in sorted(int(i) for i in order):
        sid, side, half = slots[idx]
        seg = by_id[sid]
        x0 = seg.x0 + half * SEGMENT_LENGTH / 2
        x1 = x0 + SEGMENT_LENGTH / 2
        if side < 0:
            y0, y1 = seg.y0 - OFFICE_DEPTH, seg.y0
        else:
            y0, y1 = seg.y1, seg.y1 + OFFICE_DEPTH
        office = RoomRect(f"r{counter}", x0, y0, x1, y1, False)
        counter += 1
        rooms.append(office)
        doors.append((sid, office.id))
        key = (sid, side)
        if half == 1 and key in previous and rng.random() < 0.3:
            doors.append((previous[key], office.id))
        if half == 0:
            previous[key] = office.id
    return rooms, doors


def door_points(a: RoomRect, b: RoomRect) -> tuple[tuple[float, float], tuple[float, float]]:
    """Points just inside ``a`` and ``b`` on either side of their shared wall."""
    ox0, ox1 = max(a.x0, b.x0), min(a.x1, b.x1)
    oy0, oy1 = max(a.y0, b.y0), min(a.y1, b.y1)
    inset = 0.5
    if ox1 - ox0 >= oy1 - oy0:  # horizontal wall
        x = (ox0 + ox1) / 2
        wall = oy0
        ya = wall - inset if a.y0 < wall else wall + inset
        yb = wall - inset if b.y0 < wall else wall + inset
        return (x, ya), (x, yb)
    y = (oy0 + oy1) / 2
    wall = ox0
    xa = wall - inset if a.x0 < wall else wall + inset
    xb = wall - inset if b.x0 < wall else wall + inset
    return (xa, y), (xb, y)


#: what a generated world may hold: beyond this, memory (about 2 kB per place while generating and planning) and
#: time become unreasonable on a robot's computer
MAX_PLACES = 1_000_000
MAX_BOXES = 100_000
#: the most places the generator puts in one room by default
MAX_PLACES_PER_ROOM = 10


def check_size(places: int, boxes: int) -> None:
    """``UsageError`` up front, with the estimate, when a world of this size is too large to generate."""
    if places > MAX_PLACES:
        raise UsageError(f"a world of up to {places:,} places is too large (at most {MAX_PLACES:,}; "
                         f"about {places * 2 / 1e6:,.0f} GB of memory)")
    if boxes > MAX_BOXES:
        raise UsageError(f"{boxes:,} boxes are too many (at most {MAX_BOXES:,})")


def generate_world(
    n_rooms: int,
    seed: int,
    n_places: int | None = None,
    n_boxes: int = 5,
    name: str | None = None,
) -> World:
    """Generate an office building with ``n_rooms`` rooms, about ``n_places`` places and ``n_boxes`` boxes."""
    if n_rooms < 1:
        raise UsageError("--rooms must be at least 1")
    if n_boxes < 0:
        raise UsageError("--boxes must be >= 0")
    check_size(max(n_rooms, n_places) if n_places is not None else MAX_PLACES_PER_ROOM * n_rooms, n_boxes)
    rng = np.random.default_rng(seed)
    rooms, doors = office_layout(n_rooms, rng)
    by_id = {r.id: r for r in rooms}
    places: dict[str, Place] = {}
    connections: list[Connection] = []
    room_places: dict[str, list[str]] = {r.id: [] for r in rooms}

    def add(pid: str, x: float, y: float, room: str, kind: str) -> None:
        places[pid] = Place(pid, round(x, 3), round(y, 3), room, kind)
        room_places[room].append(pid)

    for r in rooms:
        add(f"{r.id}-c", (r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2, r.id, "room-centre")
    for a_id, b_id in doors:
        (ax, ay), (bx, by) = door_points(by_id[a_id], by_id[b_id])
        add(f"{a_id}-d{b_id[1:]}", ax, ay, a_id, "door")
        add(f"{b_id}-d{a_id[1:]}", bx, by, b_id, "door")
        connections.append(Connection(f"{a_id}-d{b_id[1:]}", f"{b_id}-d{a_id[1:]}", 1.0))
    fixed = len(places)
    minimum = {r.id: max(0, 4 - len(room_places[r.id])) for r in rooms}
    extras = dict(minimum)
    target = n_places if n_places is not None else sum(int(rng.integers(4, 11)) for _ in rooms)
    budget = target - fixed - sum(minimum.values())
    room_ids = [r.id for r in rooms]
    while budget > 0:
        open_rooms = [r for r in room_ids if len(room_places[r]) + extras[r] < 10]
        if not open_rooms:
            break
        pick = open_rooms[int(rng.integers(len(open_rooms)))]
        extras[pick] += 1
        budget -= 1
    for r in rooms:
        for k in range(extras[r.id]):
            x = rng.uniform(r.x0 + 0.6, r.x1 - 0.6)
            y = rng.uniform(r.y0 + 0.6, r.y1 - 0.6)
            add(f"{r.id}-p{k + 1}", x, y, r.id, "place")
    for r in rooms:
        connections.extend(room_connections(places, room_places[r.id], rng))

    boxes = place_boxes(places, room_places, rooms, n_boxes, rng)
    return World(
        name=name or f"office-{n_rooms}r-s{seed}",
        places=places,
        connections=connections,
        boxes=boxes,
        robot=f"{rooms[0].id}-c",
    )


def room_connections(places: dict[str, Place], ids: list[str], rng: np.random.Generator) -> list[Connection]:
    """Each place is joined to the room centre and to its nearest other place (lengths slightly above straight)."""
    centre = ids[0]
    edges: set[tuple[str, str]] = set()
    others = ids[1:]
    for p in others:
        edges.add(tuple(sorted((centre, p))))  # type: ignore[arg-type]
        near = min((q for q in others if q != p), default=None, key=lambda q: _dist(places, p, q))
        if near is not None:
            edges.add(tuple(sorted((p, near))))  # type: ignore[arg-type]
    result = []
    for a, b in sorted(edges):
        length = _dist(places, a, b) * float(rng.uniform(1.0, 1.15))
        result.append(Connection(a, b, round(length, 3)))
    return result


def _dist(places: dict[str, Place], a: str, b: str) -> float:
    return math.dist((places[a].x, places[a].y), (places[b].x, places[b].y))


def place_boxes(
    places: dict[str, Place],
    room_places: dict[str, list[str]],
    rooms: list[RoomRect],
    n_boxes: int,
    rng: np.random.Generator,
) -> dict[str, Box]:
    """Boxes in stacks of 1-3 at non-door places of offices (corridors too when there are no offices)."""
    offices = [r.id for r in rooms if not r.corridor] or [r.id for r in rooms]
    spots = [p for r in offices for p in room_places[r] if places[p].kind != "door"]
    order = [spots[int(i)] for i in rng.permutation(len(spots))]
    boxes: dict[str, Box] = {}
    number = 1
    for spot in order:
        if number > n_boxes:
            break
        height = min(int(rng.integers(1, 4)), n_boxes - number + 1)
        below: str | None = None
        for _ in range(height):
            bid = f"b{number}"
            colour = COLOURS[int(rng.integers(len(COLOURS)))]
            boxes[bid] = Box(bid, colour, at=spot) if below is None else Box(bid, colour, on=below)
            below = bid
            number += 1
    if number <= n_boxes:
        raise UsageError(f"not enough places for {n_boxes} boxes")
    return boxes
