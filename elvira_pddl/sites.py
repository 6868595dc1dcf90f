"""The campus structure of a world: which building and floor each place is on, and its checks.

Places may carry ``building`` and ``floor`` (world file fields, together or not at all); places without them
are outdoors (paths between buildings). When any place has them, the world is a campus and ``check_sites``
rejects, naming the parts:

* a room whose places lie on different floors or buildings (a room is on one floor);
* a floor, in a building of several floors, without a ``stairs`` or ``lift`` place;
* a building whose places do not form one connected part (e.g. a floor cut off from the others);
* a building that the robot cannot reach from its place.

Everything is a few passes over the places and the connections (connected components by union-find).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import component_labels

#: Place kinds that join the floors of a building.
VERTICAL_KINDS = frozenset({"stairs", "lift"})
#: place id -> (room, kind, building, floor)
SiteInfo = Mapping[str, tuple[str, str, str | None, int | None]]


def _floors_text(floors: Iterable[int]) -> str:
    values = sorted(set(floors))
    return "floor " + str(values[0]) if len(values) == 1 else "floors " + ",".join(map(str, values))


def check_sites(places: SiteInfo, connections: Iterable[tuple[str, str]], robot: str) -> None:
    """Check the campus structure (see the module docstring); ``BadInput`` naming the first problem found."""
    buildings: dict[str, set[int]] = {}
    vertical: set[tuple[str, int]] = set()
    room_site: dict[str, tuple[str | None, int | None, str]] = {}
    for pid, (room, kind, building, floor) in places.items():
        seen = room_site.setdefault(room, (building, floor, pid))
        if seen[:2] != (building, floor):
            raise BadInput(f"room {room!r} spans two sites: place {seen[2]!r} is {_where(seen[0], seen[1])}, "
                           f"place {pid!r} is {_where(building, floor)}")
        if building is None or floor is None:
            continue
        buildings.setdefault(building, set()).add(floor)
        if kind in VERTICAL_KINDS:
            vertical.add((building, floor))
    if not buildings:
        return
    for building in sorted(buildings):
        floors = buildings[building]
        if len(floors) > 1:
            missing = sorted(f for f in floors if (building, f) not in vertical)
            if missing:
                raise BadInput(f"building {building!r}: {_floors_text(missing)} of {_floors_text(floors)} "
                               f"{'has' if len(missing) == 1 else 'have'} no stairs or lift place")
    ids = list(places)
    index = {pid: i for i, pid in enumerate(ids)}
    pairs = [(index[a], index[b]) for a, b in connections]
    building_names = sorted(buildings)
    number = {name: k for k, name in enumerate(building_names)}
    site = [number.get(info[2], -1) if info[2] is not None else -1 for info in places.values()]
    inside = component_labels(len(ids), ((a, b) for a, b in pairs if site[a] == site[b] and site[a] >= 0))
    everywhere = component_labels(len(ids), pairs)
    parts: dict[str, dict[int, list[int]]] = {}
    for i, info in enumerate(places.values()):
        if info[2] is not None and info[3] is not None:
            parts.setdefault(info[2], {}).setdefault(inside[i], []).append(info[3])
    for building in building_names:
        if len(parts[building]) > 1:
            pieces = sorted(parts[building].values(), key=lambda fl: (-len(fl), min(fl)))
            shown = " | ".join(_floors_text(fl) for fl in pieces[:4]) + (" | ..." if len(pieces) > 4 else "")
            raise BadInput(f"building {building!r} is not connected inside: its places form {len(pieces)} "
                           f"separate parts ({shown})")
    home = everywhere[index[robot]]
    reach: dict[str, bool] = {}
    for i, info in enumerate(places.values()):
        if info[2] is not None and info[2] not in reach:
            reach[info[2]] = everywhere[i] == home
    cut_off = sorted(b for b, ok in reach.items() if not ok)
    if cut_off:
        names = ", ".join(repr(b) for b in cut_off[:5]) + (", ..." if len(cut_off) > 5 else "")
        raise BadInput(f"{'building' if len(cut_off) == 1 else 'buildings'} {names} cannot be reached from the "
                       f"robot's place {robot!r}")


def _where(building: str | None, floor: int | None) -> str:
    return "outdoors" if building is None else f"in building {building!r} on floor {floor}"
