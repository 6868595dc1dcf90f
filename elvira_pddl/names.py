"""PDDL-safe names for world ids, with the mapping back.

A valid PDDL name starts with a letter and continues with letters, digits, ``-`` or ``_``; PDDL is
case-insensitive, so names are lower-cased. Ids that are already valid (and lower-case) are kept as they are.
"""

from __future__ import annotations

import re

from elvira_pddl.errors import BadInput

_VALID = re.compile(r"^[a-z][a-z0-9_-]*$")
_INVALID_CHAR = re.compile(r"[^a-z0-9_-]")
#: Words that PDDL or our domain reserve: an object may not be called like this.
RESERVED = frozenset(
    {
        "define", "domain", "problem", "object", "either", "and", "or", "not", "imply", "exists", "forall",
        "when", "increase", "total-cost", "location", "box", "number", "at", "over", "start", "end",
    }
)


def is_valid_pddl_name(name: str) -> bool:
    """True when ``name`` can be used as a PDDL object name unchanged."""
    return bool(_VALID.match(name)) and name not in RESERVED


#: sanitised names already computed (the function is pure; every subproblem of an abstract level asks again)
_SANITISED: dict[str, str] = {}
_SANITISED_SIZE = 1 << 16


def sanitise(identifier: str) -> str:
    """Map a world id to a PDDL name: lower-case, invalid characters become ``_``, a leading non-letter gets ``n``.

    >>> sanitise("Room 3/Door")
    'room_3_door'
    >>> sanitise("12")
    'n12'
    """
    name = _SANITISED.get(identifier)
    if name is None:
        name = _sanitise(identifier)
        if len(_SANITISED) >= _SANITISED_SIZE:
            _SANITISED.clear()
        _SANITISED[identifier] = name
    return name


def _sanitise(identifier: str) -> str:
    name = _INVALID_CHAR.sub("_", identifier.strip().lower())
    if not name:
        raise BadInput(f"id {identifier!r} gives no usable PDDL name")
    if not name[0].isalpha():
        name = "n" + name
    if name in RESERVED:
        name = name + "_"
    return name


def build_name_map(ids: list[str], what: str) -> dict[str, str]:
    """Map every id to a unique PDDL name; raise ``BadInput`` when two ids sanitise to the same name."""
    mapping: dict[str, str] = {}
    owner: dict[str, str] = {}
    for identifier in ids:
        name = identifier if identifier not in RESERVED and _VALID.match(identifier) else sanitise(identifier)
        if name in owner and owner[name] != identifier:
            raise BadInput(f"{what} ids {owner[name]!r} and {identifier!r} both become PDDL name {name!r}")
        owner[name] = identifier
        mapping[identifier] = name
    return mapping
