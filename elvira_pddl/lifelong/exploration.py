"""The exploration schedule: a building revealed room by room, in BFS order from the robot's room.

A place is known once its room is; a door place only once the room behind it is too (the robot anchors a
doorway when it goes through), so the first rooms do not hang loose doors. Boxes come in whole stacks: a stack
appears with its room, or later (``late`` stacks); the first rooms show only a few boxes at the start. Every
change is a list of events (``events.py``) at a simulated time: a ``Batch``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import networkx as nx
import numpy as np

from elvira_pddl.lifelong.events import AddBox, AddConnection, AddPlace, Event, apply_events
from elvira_pddl.world import World


@dataclass(frozen=True)
class Batch:
    """Events that happen together at simulated time ``t`` (seconds); ``label`` says why."""

    t: float
    label: str
    events: tuple[Event, ...]


def _room_key(room: str) -> tuple[int, str]:
    digits = "".join(ch for ch in room if ch.isdigit())
    return (int(digits) if digits else 0, room)


def room_graph(building: World) -> nx.Graph:
    """Rooms as nodes, joined where a connection crosses from one room to another."""
    graph = nx.Graph()
    graph.add_nodes_from(building.rooms())
    for c in building.connections:
        ra, rb = building.places[c.a].room, building.places[c.b].room
        if ra != rb:
            graph.add_edge(ra, rb)
    return graph


def bfs_rooms(building: World) -> list[str]:
    """Every room reachable from the robot's room, in BFS order (neighbours by room number)."""
    start = building.places[building.robot].room
    order = nx.bfs_tree(room_graph(building), start, sort_neighbors=lambda ns: sorted(ns, key=_room_key))
    return list(order)


def door_partners(building: World) -> dict[str, str]:
    """Door place -> the room on the other side of its doorway."""
    partners = {}
    for c in building.connections:
        ra, rb = building.places[c.a].room, building.places[c.b].room
        if ra != rb:
            partners[c.a], partners[c.b] = rb, ra
    return partners


def known_places(building: World, rooms: set[str], partners: dict[str, str]) -> set[str]:
    """The places anchored once ``rooms`` are known."""
    return {p.id for p in building.places.values()
            if p.room in rooms and (p.id not in partners or partners[p.id] in rooms)}


def _stack_events(building: World, stack: list[str]) -> list[Event]:
    bottom = building.boxes[stack[0]]
    events: list[Event] = [AddBox(bottom.id, bottom.colour, at=bottom.at)]
    events += [AddBox(b, building.boxes[b].colour, on=building.boxes[b].on) for b in stack[1:]]
    return events


def _initial_stacks(stacks: list[list[str]], room_of: dict[str, str], budget: int) -> list[list[str]]:
    """Stacks whose boxes add up to at most ``budget``: the tallest heap (two boxes or more) if any, then
    stacks in rooms not used yet (so that a box can be taken to a pile elsewhere), then any."""
    chosen: list[list[str]] = []
    heaps = sorted((s for s in stacks if 2 <= len(s) <= budget), key=len, reverse=True)
    if heaps:
        chosen.append(heaps[0])
    for other_rooms_only in (True, False):
        for stack in stacks:
            left = budget - sum(len(s) for s in chosen)
            rooms = {room_of[s[0]] for s in chosen}
            if stack not in chosen and len(stack) <= left and not (other_rooms_only and room_of[stack[0]] in rooms):
                chosen.append(stack)
    return chosen


@dataclass(frozen=True)
class Exploration:
    """The initial world (robot at the dock), the room order and the timed batches revealing the rest."""

    initial: World
    rooms: list[str]
    batches: list[Batch]


def plan_exploration(
    building: World,
    initial_rooms: int,
    initial_boxes: int,
    reveal_s: float,
    power: float,
    late_fraction: float,
    rng: np.random.Generator,
) -> Exploration:
    """Reveal the rooms after the first ``initial_rooms`` at ``reveal_s * (k / N) ** power`` (room k of N);
    a ``late_fraction`` of the stacks appears 5-90 minutes after its room, the initial rooms' stacks beyond
    ``initial_boxes`` boxes at random times in the first half of the reveal period."""
    order = bfs_rooms(building)
    partners = door_partners(building)
    first = set(order[:initial_rooms])
    room_of_stack = {tuple(s): building.places[building.box_place(s[0])].room for s in building.stacks()}
    stacks = [list(s) for s in room_of_stack]
    room_of_box = {s[0]: room for s, room in room_of_stack.items()}
    start_stacks = _initial_stacks([s for s in stacks if room_of_stack[tuple(s)] in first], room_of_box,
                                   initial_boxes)
    places = known_places(building, first, partners)
    boxes = {b: building.boxes[b] for s in start_stacks for b in s}
    initial = World(
        name=f"{building.name}-explored", places={p: building.places[p] for p in building.places if p in places},
        connections=[c for c in building.connections if c.a in places and c.b in places],
        boxes=boxes, robot=building.robot,
    )
    batches: list[Batch] = []
    for stack in stacks:
        if room_of_stack[tuple(stack)] in first and stack not in start_stacks:
            t = float(rng.uniform(600.0, max(600.0, reveal_s / 2)))
            batches.append(Batch(t, f"boxes {stack[0]}..{stack[-1]}", tuple(_stack_events(building, stack))))
    later = order[initial_rooms:]
    known = set(first)
    for k, room in enumerate(later, 1):
        t = reveal_s * (k / len(later)) ** power
        known.add(room)
        new = sorted(known_places(building, known, partners) - places, key=_place_key)
        events: list[Event] = [AddPlace(p, building.places[p].x, building.places[p].y, building.places[p].room,
                                        building.places[p].kind) for p in new]
        places |= set(new)
        fresh = set(new)
        events += [AddConnection(c.a, c.b, c.length) for c in building.connections
                   if (c.a in fresh or c.b in fresh) and c.a in places and c.b in places]
        batches.append(Batch(t, f"room {room}", tuple(events)))
        for stack in (s for s in stacks if room_of_stack[tuple(s)] == room):
            delay = float(rng.uniform(300.0, 5400.0)) if rng.random() < late_fraction else 0.0
            label = f"boxes {stack[0]}..{stack[-1]}"
            batches.append(Batch(min(t + delay, max(t, reveal_s)), label, tuple(_stack_events(building, stack))))
    batches.sort(key=lambda b: b.t)
    return Exploration(initial, order, batches)


def _place_key(place: str) -> tuple[tuple[int, str], str]:
    room, _, rest = place.partition("-")
    return (_room_key(room), rest)


def scene_at(initial: World, batches: Iterable[Batch], t: float) -> World:
    """The world once every batch up to time ``t`` is applied (no robot activity)."""
    world = initial
    for batch in batches:
        if batch.t <= t:
            world = apply_events(world, batch.events)
    return world
