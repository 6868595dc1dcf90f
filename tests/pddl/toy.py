"""A small scene-graph domain of our own (rooms, spots, boxes, a robot) and a generator of its problems."""

from __future__ import annotations

import json
from pathlib import Path

DOMAIN = """; rooms of spots; a robot carries one box at a time
(define (domain toyrooms)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types room spot - object bot box)
  (:constants hub - room)
  (:predicates (spotin ?s - spot ?r - room) (adjacent ?a - room ?b - room) (door ?s - spot)
               (at ?b - bot ?s - spot) (boxat ?x - box ?s - spot) (holding ?b - bot ?x - box)
               (busy ?b - bot) (sealed ?s - spot))
  (:action step
    :parameters (?b - bot ?from - spot ?to - spot ?r - room)
    :precondition (and (at ?b ?from) (spotin ?from ?r) (spotin ?to ?r) (not (= ?from ?to)))
    :effect (and (at ?b ?to) (not (at ?b ?from))))
  (:action cross
    :parameters (?b - bot ?from - spot ?to - spot ?r1 - room ?r2 - room)
    :precondition (and (at ?b ?from) (door ?from) (door ?to) (spotin ?from ?r1) (spotin ?to ?r2)
                       (adjacent ?r1 ?r2) (not (sealed ?to)))
    :effect (and (at ?b ?to) (not (at ?b ?from))))
  (:action pick
    :parameters (?b - bot ?x - box ?s - spot)
    :precondition (and (at ?b ?s) (boxat ?x ?s) (not (busy ?b)))
    :effect (and (holding ?b ?x) (busy ?b) (not (boxat ?x ?s))))
  (:action drop
    :parameters (?b - bot ?x - box ?s - spot)
    :precondition (and (at ?b ?s) (holding ?b ?x))
    :effect (and (boxat ?x ?s) (not (busy ?b)) (not (holding ?b ?x))))
)
"""

MAPPING = {
    "levels": ["spot", "room"],
    "parent": {"spot": "spotin"},
    "adjacent": ["adjacent"],
    "anchors": ["at", "boxat"],
    "prune": ["box"],
}


def problem(rooms: int, spots: int, boxes: list[tuple[int, int, int, int]], robot: tuple[int, int] = (0, 0),
            sealed: tuple[tuple[int, int], ...] = (), name: str = "toy") -> str:
    """Rooms r0..r{n-1} on a line (and the constant room ``hub`` next to r0), ``spots`` spots each (spot 0 the
    door); each box ``(room, spot, goal room, goal spot)``."""
    objs = [f"r{i}" for i in range(rooms)]
    spot_names = [f"s{i}_{j}" for i in range(rooms) for j in range(spots)] + ["sh_0"]
    facts = ["(spotin sh_0 hub)", "(door sh_0)", "(adjacent hub r0)", "(adjacent r0 hub)"]
    for i in range(rooms):
        for j in range(spots):
            facts.append(f"(spotin s{i}_{j} r{i})")
        facts.append(f"(door s{i}_0)")
        if i + 1 < rooms:
            facts += [f"(adjacent r{i} r{i + 1})", f"(adjacent r{i + 1} r{i})"]
    for room, spot in sealed:
        facts.append(f"(sealed s{room}_{spot})")
    facts.append(f"(at robot s{robot[0]}_{robot[1]})")
    goals = []
    for k, (room, spot, groom, gspot) in enumerate(boxes):
        facts.append(f"(boxat b{k} s{room}_{spot})")
        goals.append(f"(boxat b{k} s{groom}_{gspot})")
    box_names = " ".join(f"b{k}" for k in range(len(boxes)))
    return (f"(define (problem {name}) (:domain toyrooms)\n  (:objects {' '.join(objs)} - room\n"
            f"    {' '.join(spot_names)} - spot robot - bot {box_names} - box)\n"
            f"  (:init {' '.join(facts)})\n  (:goal (and {' '.join(goals)})))\n")


def write(folder: Path, text: str, name: str = "problem.pddl") -> tuple[Path, Path, Path]:
    """Domain, problem and mapping files in ``folder``."""
    (folder / "domain.pddl").write_text(DOMAIN)
    (folder / name).write_text(text)
    (folder / "mapping.json").write_text(json.dumps(MAPPING))
    return folder / "domain.pddl", folder / name, folder / "mapping.json"
