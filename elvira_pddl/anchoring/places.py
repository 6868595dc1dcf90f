"""Distinctive places and their connections from a room segmentation, as an elvira ``World``.

Every area of the segmentation where the robot fits (a pixel ``min_clearance`` from every obstacle) is a room
``r<k>`` of the world; slivers and specks where it does not fit get no places. Per room ``r<k>``: its centre ``r<k>-c`` (the pixel nearest the centroid among the room's most open pixels),
distinctive places ``r<k>-p<i>`` in large rooms (k-means centres of the room's open pixels, one per
``area_per_place`` m^2, at most ``max_places`` places with the centre, at least ``spacing`` apart from every other
place), and per doorway to room ``<j>`` a door place ``d<k>-<j>`` inside room k next to the doorway (``-2``,
``-3``... for further doorways between the same rooms). Places of one room are connected when their geodesic
Voronoi cells inside the room touch, with the geodesic length on the grid; the two door places of a doorway
are connected straight through it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import networkx as nx
import numpy as np
from scipy import ndimage

from elvira_pddl.anchoring.extent import free_window, pool_all
from elvira_pddl.anchoring.geodesic import GridGraph
from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.rooms import RoomSegmentation, border_pairs, distance_metres
from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import component_labels
from elvira_pddl.world import Connection, Place, World

#: k-means of a room's distinctive places runs on at most about this many of its pixels (a regular grid)
_KMEANS_POINTS = 4000
#: a room is looked at on a regular sample of at most about this many pixels of its window (a room of
#: 100 x 100 m at 0.05 m per pixel is seen whole)
_SAMPLE_PIXELS = 4_000_000


@dataclass(frozen=True)
class PlaceParams:
    """Where places go, in metres."""

    spacing: float = 2.0  #: minimum distance between a distinctive place and any other place of its room
    area_per_place: float = 12.0  #: one place (centre included) per this much room area (m^2)
    max_places: int = 6  #: at most this many centre + distinctive places per room (the paper has about six)
    door_offset: float = 0.5  #: a door place lies within this distance of its doorway's centre
    #: distinctive places keep this clearance from obstacles (half a robot); an area without a pixel this far from
    #: every obstacle is too small for the robot and gets no places
    min_clearance: float = 0.25
    min_doorway: float = 0.5  #: a common border narrower than this is no doorway (no robot passes)
    graph_cell: float = 0.1  #: grid cell (m) of the geodesic computations
    #: a room's geodesic graph has at most about this many cells: a larger room gets coarser cells (its at most
    #: ``max_places`` places are ``spacing`` apart; in a 50 x 50 m room cells stay 0.1 m)
    graph_cells: int = 250_000


@dataclass(frozen=True)
class Doorway:
    """A passage between rooms ``a`` < ``b``: its centre pixel and its width in metres."""

    a: int
    b: int
    row: int
    col: int
    width: float


@dataclass
class AnchoredMap:
    """The result of anchoring a map: segmentation, doorways, the place pixels and the world."""

    grid: OccupancyGrid
    rooms: RoomSegmentation
    doorways: list[Doorway]
    pixels: dict[str, tuple[int, int]] = field(default_factory=dict)
    world: World | None = None


def find_doorways(rooms: RoomSegmentation, clearance: np.ndarray, params: PlaceParams) -> list[Doorway]:
    """Every connected stretch of common border between two rooms that is at least ``min_doorway`` wide."""
    doorways = []
    for (a, b), pairs in sorted(border_pairs(rooms.labels).items()):
        top, left = pairs[:, [0, 2]].min(), pairs[:, [1, 3]].min()
        height = pairs[:, [0, 2]].max() - top + 1
        width = pairs[:, [1, 3]].max() - left + 1
        canvas = np.zeros((height, width), np.uint8)
        canvas[pairs[:, 0] - top, pairs[:, 1] - left] = 1
        canvas[pairs[:, 2] - top, pairs[:, 3] - left] = 1
        _, groups = cv2.connectedComponents(canvas, connectivity=8)
        group_of = groups[pairs[:, 0] - top, pairs[:, 1] - left]
        span = np.minimum(clearance[pairs[:, 0], pairs[:, 1]], clearance[pairs[:, 2], pairs[:, 3]])
        for group in np.unique(group_of):
            members = np.flatnonzero(group_of == group)
            best = members[np.argmax(span[members])]
            passage = 2.0 * float(span[best])
            if passage >= params.min_doorway:
                doorways.append(Doorway(a, b, int(pairs[best, 0]), int(pairs[best, 1]), passage))
    return doorways


def places_rooms(rooms: RoomSegmentation, clearance: np.ndarray, params: PlaceParams) -> np.ndarray:
    """Which areas are large enough to be a room of the world: those where the robot fits, i.e. with a pixel
    at least ``min_clearance`` from every obstacle (index 0: no room)."""
    placed = np.bincount(rooms.labels[clearance >= params.min_clearance], minlength=rooms.count + 1) > 0
    placed[0] = False
    return placed


def anchor_places(
    grid: OccupancyGrid, rooms: RoomSegmentation, params: PlaceParams | None = None, name: str | None = None
) -> AnchoredMap:
    """Places, connections and a world (robot at the centre of the largest connected room) for ``rooms``."""
    params = params or PlaceParams()
    # everything happens in the free area's window (``free_window``: distances are the same there)
    window = free_window(grid.free)
    top, left = window[0].start, window[1].start
    crop = RoomSegmentation(rooms.labels[window], rooms.count, rooms.resolution)
    clearance = distance_metres(np.ascontiguousarray(grid.free[window]), grid.resolution)
    placed = places_rooms(crop, clearance, params)
    if not placed.any():
        raise BadInput(f"{grid.source}: no free area is large enough for the robot "
                       f"(none has a point {params.min_clearance} m from every obstacle)")
    doorways = [d for d in find_doorways(crop, clearance, params) if placed[d.a] and placed[d.b]]
    result = AnchoredMap(grid, rooms, [Doorway(d.a, d.b, d.row + top, d.col + left, d.width) for d in doorways])
    places: dict[str, Place] = {}
    connections: list[Connection] = []
    windows = ndimage.find_objects(crop.labels)
    door_ids: dict[int, list[tuple[str, tuple[int, int]]]] = {}
    seen_pairs: dict[tuple[int, int], int] = {}
    for door in doorways:
        seen_pairs[(door.a, door.b)] = seen_pairs.get((door.a, door.b), 0) + 1
        suffix = "" if seen_pairs[(door.a, door.b)] == 1 else f"-{seen_pairs[(door.a, door.b)]}"
        ends = []
        for room, other in ((door.a, door.b), (door.b, door.a)):
            pixel = _door_pixel(crop.labels, clearance, room, door, params.door_offset / grid.resolution)
            pid = f"d{room}-{other}{suffix}"
            door_ids.setdefault(room, []).append((pid, pixel))
            ends.append((pid, pixel))
        (pa, (ra, ca)), (pb, (rb, cb)) = ends
        connections.append(Connection(pa, pb, math.hypot(ra - rb, ca - cb) * grid.resolution))
    areas: dict[str, int] = {}
    for room in range(1, rooms.count + 1):
        box = windows[room - 1] if room <= len(windows) else None
        if box is None or not placed[room]:
            continue
        mask = crop.labels[box] == room
        areas[f"r{room}"] = int(mask.sum())
        doors = door_ids.get(room, [])
        avoid = [(r - box[0].start, c - box[1].start) for _, (r, c) in doors]
        own = _room_places(room, mask, clearance[box], grid.resolution, params, avoid)
        local = [(pid, (r + box[0].start, c + box[1].start)) for pid, (r, c) in own] + doors
        for pid, (row, col) in local:
            result.pixels[pid] = (row + top, col + left)
            x, y = grid.pixel_to_world(row + top, col + left)
            kind = "door" if pid.startswith("d") else ("room-centre" if pid.endswith("-c") else "place")
            places[pid] = Place(pid, x, y, f"r{room}", kind)
        connections.extend(_room_connections(mask, box, local, grid.resolution, params))
    graph = nx.Graph()
    graph.add_nodes_from(places)
    graph.add_edges_from((c.a, c.b) for c in connections)
    biggest = max(nx.connected_components(graph), key=lambda comp: (len(comp), sorted(comp)))
    centres = [pid for pid in biggest if places[pid].kind == "room-centre"] or sorted(biggest)
    robot = max(centres, key=lambda pid: (areas[places[pid].room], pid))
    result.world = World(
        name=name or Path(grid.source).stem, places=places, connections=connections, boxes={}, robot=robot
    )
    return result


def _door_pixel(labels: np.ndarray, clearance: np.ndarray, room: int, door: Doorway, radius: float) -> tuple[int, int]:
    """The most open pixel of ``room`` within ``radius`` pixels of the doorway centre (or the nearest one)."""
    r = math.ceil(radius) + 1
    top, left = max(0, door.row - r), max(0, door.col - r)
    sub = labels[top : door.row + r + 1, left : door.col + r + 1] == room
    rows, cols = np.nonzero(sub)
    near = (rows + top - door.row) ** 2 + (cols + left - door.col) ** 2 <= radius * radius
    if near.any():
        rows, cols = rows[near], cols[near]
        best = np.argmax(clearance[rows + top, cols + left])
    else:
        best = np.argmin((rows + top - door.row) ** 2 + (cols + left - door.col) ** 2)
    return int(rows[best] + top), int(cols[best] + left)


def _room_places(
    room: int,
    mask: np.ndarray,
    clearance: np.ndarray,
    res: float,
    params: PlaceParams,
    avoid: list[tuple[int, int]],
) -> list[tuple[str, tuple[int, int]]]:
    """The centre and the distinctive places of one room, as (id, (row, col)) in the room's window;
    distinctive places keep ``spacing`` from the centre, from each other and from the ``avoid`` pixels."""
    # a room whose window exceeds _SAMPLE_PIXELS is looked at on every ``stride``-th row and column
    stride = max(1, math.ceil(math.sqrt(mask.size / _SAMPLE_PIXELS)))
    if stride > 1 and not mask[::stride, ::stride].any():
        stride = 1
    rows, cols = np.nonzero(mask[::stride, ::stride])
    depth = clearance[::stride, ::stride][rows, cols]
    rows *= stride
    cols *= stride
    open_ = depth >= 0.7 * depth.max()
    cy, cx = rows.mean(), cols.mean()
    pick = np.flatnonzero(open_)[np.argmin((rows[open_] - cy) ** 2 + (cols[open_] - cx) ** 2)]
    chosen = [(f"r{room}-c", (int(rows[pick]), int(cols[pick])))]
    area = np.count_nonzero(mask) * res * res
    wanted = min(params.max_places, max(1, round(area / params.area_per_place)))
    usable = depth >= params.min_clearance
    if wanted < 2 or usable.sum() < wanted:
        return chosen
    # k-means on the usable pixels of a regular grid of at most about _KMEANS_POINTS of them
    grid = max(1, math.ceil(math.sqrt(usable.sum() / _KMEANS_POINTS)))
    usable &= (rows % grid == 0) & (cols % grid == 0)
    points = np.stack([rows[usable], cols[usable]], axis=1).astype(np.float32)
    if len(points) < wanted:
        return chosen
    centres = _kmeans(points, wanted)
    spacing = params.spacing / res
    taken = [np.array(p, np.float32) for p in [chosen[0][1], *avoid]]
    for centre in centres:
        snap = points[np.argmin(((points - centre) ** 2).sum(axis=1))]
        if min(np.hypot(*(snap - t)) for t in taken) >= spacing:
            taken.append(snap)
            chosen.append((f"r{room}-p{len(chosen)}", (int(snap[0]), int(snap[1]))))
    return chosen


def _kmeans(points: np.ndarray, k: int) -> np.ndarray:
    """k-means centres of ``points``, seeded deterministically by farthest-point sampling, largest first."""
    seeds = [int(np.argmin(((points - points.mean(axis=0)) ** 2).sum(axis=1)))]
    nearest = ((points - points[seeds[0]]) ** 2).sum(axis=1)
    for _ in range(k - 1):
        seeds.append(int(np.argmax(nearest)))
        nearest = np.minimum(nearest, ((points - points[seeds[-1]]) ** 2).sum(axis=1))
    start = np.argmin(((points[:, None, :] - points[seeds][None, :, :]) ** 2).sum(axis=2), axis=1)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.5)
    _, labels, centres = cv2.kmeans(
        points, k, start.astype(np.int32).reshape(-1, 1), criteria, 1, cv2.KMEANS_USE_INITIAL_LABELS
    )
    sizes = np.bincount(labels.ravel(), minlength=k)
    return centres[np.argsort(-sizes, kind="stable")]


def _room_connections(
    mask: np.ndarray,
    window: tuple[slice, slice],
    local: list[tuple[str, tuple[int, int]]],
    res: float,
    params: PlaceParams,
) -> list[Connection]:
    """Connect places of one room whose geodesic Voronoi cells touch, with the length of the shortest path
    between them across their common cell border (m); a place on the same grid cell as another is linked to it."""
    if len(local) < 2:
        return []
    step = max(1, round(params.graph_cell / res))
    coarse = max(step, math.ceil(math.sqrt(mask.shape[0] * mask.shape[1] / params.graph_cells)))
    rel = [(r - window[0].start, c - window[1].start) for _, (r, c) in local]
    for factor in dict.fromkeys((coarse, step, 1)):
        # on the coarse grids first; at the map's resolution when they cut the room's places apart
        graph = GridGraph.build(pool_all(mask, factor), res * factor)
        nodes = [graph.node(r // factor, c // factor) for r, c in rel]
        dist, owner = graph.voronoi(nodes)
        lengths = graph.neighbour_lengths(dist, owner)
        for i, node in enumerate(nodes):
            j = int(owner[node])
            if j != i:  # a place on another's cell: no cell of its own
                lengths[(min(i, j), max(i, j))] = 0.0
        if _linked(len(nodes), lengths):
            break
    ids = [pid for pid, _ in local]
    return [Connection(ids[i], ids[j], length) for (i, j), length in sorted(lengths.items()) if math.isfinite(length)]


def _linked(count: int, pairs: dict[tuple[int, int], float]) -> bool:
    """True when the ``pairs`` link all ``count`` places into one connected graph."""
    return len(set(component_labels(count, pairs))) == 1
