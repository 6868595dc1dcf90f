"""Robot tasks: goal atoms in world ids, the JSON task file and goal checks (random tasks: ``taskgen``).

A goal atom is a tuple ``(predicate, args...)`` of world ids, e.g. ``("on", "b3", "b1")``; the predicates and
their argument kinds are ``GOAL_SIGNATURES`` of the boxnav domain. In text an atom is written ``(on b3 b1)``.
A task is identified by its goal (``goal_key``: the sorted, de-duplicated atoms); its name is for display.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from elvira_pddl.atoms import GOAL_SIGNATURES, Atom
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import check_format, read_json, write_json_atomic
from elvira_pddl.names import sanitise
from elvira_pddl.world import World

FORMAT = "elvira-tasks"
FORMAT_VERSION = 1
GoalKey = tuple[Atom, ...]
_PLAIN = re.compile(r"^[^\s()]+$")


@dataclass(frozen=True)
class Task:
    """A named goal and how often the robot is asked to achieve it (a relative weight, >= 0)."""

    name: str
    goal: tuple[Atom, ...]
    frequency: float = 1.0

    @property
    def key(self) -> GoalKey:
        """The task's identity: its goal as sorted, de-duplicated atoms."""
        return goal_key(self.goal)


def goal_key(goal: Iterable[Atom]) -> GoalKey:
    """The identity of a goal: sorted, de-duplicated atoms.

    >>> goal_key([("robot-at", "p2"), ("on", "b1", "b2"), ("robot-at", "p2")])
    (('on', 'b1', 'b2'), ('robot-at', 'p2'))
    """
    return tuple(sorted(set(goal)))


# --------------------------------------------------------------------- atoms as text
def split_atom(text: str) -> Atom:
    """Parse the form of an atom (no world needed): known predicate, right arity; ``BadInput`` otherwise.

    >>> split_atom(" ( ON  b3 b1 ) ")
    ('on', 'b3', 'b1')
    """
    shown = " ".join(text.split())
    if not (shown.startswith("(") and shown.endswith(")")):
        raise BadInput(f"goal atom {shown!r} is not of the form (predicate args...)")
    tokens = shown[1:-1].split()
    if not tokens or any("(" in t or ")" in t for t in tokens):
        raise BadInput(f"goal atom {shown!r} is not of the form (predicate args...)")
    predicate = tokens[0].lower()
    if predicate not in GOAL_SIGNATURES:
        known = ", ".join(GOAL_SIGNATURES)
        raise BadInput(f"unknown predicate {tokens[0]!r} in goal {shown} (known: {known})")
    kinds = GOAL_SIGNATURES[predicate]
    if len(tokens) - 1 != len(kinds):
        wanted = f"{len(kinds)} argument{'s' if len(kinds) != 1 else ''}"
        raise BadInput(f"goal {shown}: {predicate} takes {wanted} ({' '.join(kinds) or 'none'}), "
                       f"got {len(tokens) - 1}")
    return (predicate, *tokens[1:])


def parse_atom(text: str, world: World) -> Atom:
    """Parse ``(predicate args...)`` into an atom of world ids, checking every object exists with the right kind.

    An argument is a world id, or the PDDL name of one (``World.pddl_names``), which is how ``format_atom``
    writes ids that contain blanks or parentheses.
    """
    atom = split_atom(text)
    shown = " ".join(text.split())
    kinds = GOAL_SIGNATURES[atom[0]]
    args = tuple(_resolve(token, kind, shown, world) for token, kind in zip(atom[1:], kinds))
    if atom[0] == "on" and args[0] == args[1]:
        raise BadInput(f"box {args[0]!r} cannot be on itself in goal {shown}")
    return (atom[0], *args)


def _resolve(token: str, kind: str, shown: str, world: World) -> str:
    """The world id a token of kind ``box`` or ``location`` names."""
    ident = token
    if token not in world.places and token not in world.boxes:
        by_name = {name: i for i, name in world.pddl_names().items()}
        ident = by_name.get(token.lower(), token)
    wanted, other = (world.boxes, world.places) if kind == "box" else (world.places, world.boxes)
    noun = "box" if kind == "box" else "place"
    if ident in wanted:
        return ident
    if ident in other:
        other_noun = "place" if kind == "box" else "box"
        raise BadInput(f"{token!r} is a {other_noun}, not a {noun}, in goal {shown}")
    raise BadInput(f"unknown {noun} {token!r} in goal {shown}")


def format_atom(atom: Sequence[str]) -> str:
    """Write an atom as text; an id with blanks or parentheses is written as its PDDL name.

    >>> format_atom(("box-at", "b3", "Room 2"))
    '(box-at b3 room_2)'
    """
    args = [a if _PLAIN.match(a) else sanitise(a) for a in atom[1:]]
    return "(" + " ".join([atom[0], *args]) + ")"


# --------------------------------------------------------------------- world state
def world_atoms(world: World) -> set[Atom]:
    """The goal atoms true in the world (a world never has a box in the hand: ``hand-empty`` always holds)."""
    atoms: set[Atom] = {("robot-at", world.robot), ("hand-empty",)}
    covered = {b.on for b in world.boxes.values() if b.on is not None}
    for box in world.boxes.values():
        atoms.add(("box-at", box.id, world.box_place(box.id)))
        atoms.add(("on", box.id, box.on) if box.on is not None else ("on-floor", box.id))
        if box.id not in covered:
            atoms.add(("clear", box.id))
    return atoms


def goal_holds(world: World, goal: Iterable[Atom]) -> bool:
    """True when every atom of ``goal`` is already true in the world."""
    atoms = world_atoms(world)
    return all(atom in atoms for atom in goal)


# --------------------------------------------------------------------- the task file
def load_tasks(path: str | Path, world: World) -> list[Task]:
    """Read and check a task file against ``world``; ``BadInput`` names the file and the task on any problem."""
    source = str(path)
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise BadInput(f"{source}: not a task file (expected an object with \"format\": \"{FORMAT}\")")
    check_format(data, source, FORMAT, (FORMAT_VERSION,), required=True)
    entries = data.get("tasks")
    if not isinstance(entries, list):
        raise BadInput(f"{source}: 'tasks' must be a list")
    tasks: list[Task] = []
    names: set[str] = set()
    owners: dict[GoalKey, str] = {}
    for i, entry in enumerate(entries):
        task = _parse_task(entry, world, source, i)
        where = f"{source}: task {task.name!r}"
        if task.name in names:
            raise BadInput(f"{where}: duplicate task name")
        if task.key in owners:
            raise BadInput(f"{where}: same goal as task {owners[task.key]!r}")
        names.add(task.name)
        owners[task.key] = task.name
        tasks.append(task)
    return tasks


def _parse_task(entry: Any, world: World, source: str, index: int) -> Task:
    if not isinstance(entry, dict):
        raise BadInput(f"{source}: tasks[{index}]: expected an object")
    name = entry.get("name")
    if not isinstance(name, str) or not name.strip():
        raise BadInput(f"{source}: tasks[{index}]: 'name' must be a non-empty string")
    where = f"{source}: task {name!r}"
    goal = entry.get("goal")
    if not isinstance(goal, list) or not all(isinstance(a, str) for a in goal):
        raise BadInput(f"{where}: 'goal' must be a list of atoms such as \"(on b3 b1)\"")
    if not goal:
        raise BadInput(f"{where}: empty goal")
    frequency = entry.get("frequency", 1.0)
    numeric = isinstance(frequency, (int, float)) and not isinstance(frequency, bool)
    if not numeric or not math.isfinite(frequency) or frequency < 0:
        raise BadInput(f"{where}: 'frequency' must be a finite number >= 0")
    try:
        atoms = tuple(parse_atom(text, world) for text in goal)
    except BadInput as exc:
        raise BadInput(f"{where}: {exc}") from None
    return Task(name, atoms, float(frequency))


def save_tasks(path: str | Path, tasks: Iterable[Task]) -> None:
    """Write a task file atomically."""
    write_json_atomic(path, {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "tasks": [
            {"name": t.name, "goal": [format_atom(a) for a in t.goal], "frequency": t.frequency} for t in tasks
        ],
    })
