"""The task history: one executed task per line of a JSON Lines file (format in ``docs/history.md``).

``read_history`` never stops at a bad line: it skips it and reports ``(line_number, reason)`` in ``problems``
for the caller to print. ``task_frequencies`` estimates how often each task (identified by its goal) is asked.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from elvira_pddl.atoms import ACTION_SIGNATURES, Action, Atom
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import NumberTooLarge, append_line, loads_json, write_text_atomic
from elvira_pddl.tasks import GoalKey, format_atom, goal_key, split_atom

OUTCOMES = ("success", "failure", "aborted")
REQUIRED_KEYS = ("t", "task", "goal", "actions", "outcome")


@dataclass(frozen=True)
class ActionRecord:
    """One executed action (world ids) and its measured duration in seconds."""

    action: Action
    duration_s: float


@dataclass(frozen=True)
class HistoryRecord:
    """One executed task: start time ``t`` (seconds), name, goal, executed actions, outcome, world version."""

    t: float
    task: str
    goal: tuple[Atom, ...]
    actions: tuple[ActionRecord, ...]
    outcome: str
    world_version: int | None = None

    @property
    def key(self) -> GoalKey:
        """The task's identity: its goal as sorted, de-duplicated atoms."""
        return goal_key(self.goal)

    @property
    def duration_s(self) -> float:
        """The total measured duration of the executed actions."""
        return sum(a.duration_s for a in self.actions)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of one history line."""
        data: dict[str, Any] = {
            "t": self.t,
            "task": self.task,
            "goal": [format_atom(a) for a in self.goal],
            "actions": [{"action": list(a.action), "duration_s": round(a.duration_s, 3)} for a in self.actions],
            "outcome": self.outcome,
        }
        if self.world_version is not None:
            data["world_version"] = self.world_version
        return data

    @classmethod
    def from_dict(cls, data: Any) -> HistoryRecord:
        """Check and convert one parsed line; ``BadInput`` with a one-line reason when it is malformed."""
        if not isinstance(data, dict):
            raise BadInput(f"expected a JSON object, got {type(data).__name__}")
        missing = [k for k in REQUIRED_KEYS if k not in data]
        if missing:
            raise BadInput(f"missing key{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))}")
        task = data["task"]
        if not isinstance(task, str) or not task:
            raise BadInput("'task' must be a non-empty string")
        goal = data["goal"]
        if not isinstance(goal, list) or not goal or not all(isinstance(a, str) for a in goal):
            raise BadInput("'goal' must be a non-empty list of atom strings")
        outcome = data["outcome"]
        if outcome not in OUTCOMES:
            raise BadInput(f"unknown outcome {outcome!r} (known: {', '.join(OUTCOMES)})")
        if not isinstance(data["actions"], list):
            raise BadInput("'actions' must be a list")
        version = data.get("world_version")
        if version is not None and (not _is_number(version) or version != int(version) or version < 0):
            raise BadInput("'world_version' must be an integer >= 0")
        return cls(
            t=_timestamp(data["t"]),
            task=task,
            goal=tuple(split_atom(a) for a in goal),
            actions=tuple(_action(entry, i) for i, entry in enumerate(data["actions"])),
            outcome=outcome,
            world_version=None if version is None else int(version),
        )


@dataclass
class HistoryReadResult:
    """The good records of a history file, in file order, and the skipped lines as ``(line_number, reason)``."""

    records: list[HistoryRecord] = field(default_factory=list)
    problems: list[tuple[int, str]] = field(default_factory=list)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _timestamp(value: Any) -> float:
    """Seconds from a number of seconds or an ISO-8601 string (without a zone: UTC)."""
    if _is_number(value):
        return float(value)
    if isinstance(value, str):
        try:
            stamp = datetime.fromisoformat(value)
        except ValueError:
            raise BadInput(f"'t' {value!r} is not an ISO-8601 timestamp") from None
        if stamp.tzinfo is None:
            stamp = stamp.replace(tzinfo=UTC)
        return stamp.timestamp()
    raise BadInput("'t' must be a number of seconds or an ISO-8601 string")


def _action(entry: Any, index: int) -> ActionRecord:
    where = f"actions[{index}]"
    if not isinstance(entry, dict) or "action" not in entry or "duration_s" not in entry:
        raise BadInput(f"{where} must be an object with 'action' and 'duration_s'")
    action, duration = entry["action"], entry["duration_s"]
    if not isinstance(action, list) or not action or not all(isinstance(x, str) for x in action):
        raise BadInput(f"{where}: 'action' must be a list of strings such as [\"move\", \"p1\", \"p2\"]")
    if action[0] not in ACTION_SIGNATURES:
        raise BadInput(f"{where}: unknown action {action[0]!r}")
    if len(action) - 1 != len(ACTION_SIGNATURES[action[0]]):
        raise BadInput(f"{where}: {action[0]} takes {len(ACTION_SIGNATURES[action[0]])} arguments")
    if not _is_number(duration) or duration < 0:
        raise BadInput(f"{where}: 'duration_s' must be a finite number >= 0")
    return ActionRecord(tuple(action), float(duration))


# --------------------------------------------------------------------- reading and writing
def read_history(path: str | Path) -> HistoryReadResult:
    """Read a history file; bad lines are skipped and reported, blank lines ignored.

    ``BadInput`` only when the file itself cannot be read.
    """
    result = HistoryReadResult()
    try:
        with open(path, "rb") as handle:
            for number, raw in enumerate(handle, start=1):
                record = _parse_line(raw, number, result.problems)
                if record is not None:
                    result.records.append(record)
    except OSError as exc:
        raise BadInput(f"{path}: cannot read ({exc.strerror or exc})") from None
    return result


def _parse_line(raw: bytes, number: int, problems: list[tuple[int, str]]) -> HistoryRecord | None:
    if not raw.strip():
        return None
    truncated = not raw.endswith(b"\n")
    try:
        data = loads_json(raw)
    except NumberTooLarge as exc:
        problems.append((number, str(exc)))
        return None
    except UnicodeDecodeError:
        problems.append((number, "not UTF-8 text"))
        return None
    except json.JSONDecodeError as exc:
        reason = "truncated line (no newline at the end of the file)" if truncated else "bad JSON"
        problems.append((number, f"{reason}: {exc.msg} at column {exc.colno}"))
        return None
    except RecursionError:
        problems.append((number, "JSON nested too deeply"))
        return None
    try:
        return HistoryRecord.from_dict(data)
    except BadInput as exc:
        problems.append((number, str(exc)))
        return None


def _line(record: HistoryRecord) -> str:
    return json.dumps(record.to_dict(), separators=(",", ":"), allow_nan=False) + "\n"


def append_record(path: str | Path, record: HistoryRecord) -> None:
    """Append one record as one line, flushed and fsynced (a previous truncated line is closed off first)."""
    append_line(path, _line(record).encode("utf-8"))


def write_history(path: str | Path, records: Iterable[HistoryRecord]) -> None:
    """Write a whole history file atomically (replacing any existing one)."""
    write_text_atomic(path, "".join(_line(r) for r in records))


# --------------------------------------------------------------------- frequencies
def task_frequencies(
    records: Iterable[HistoryRecord], decay_half_life_s: float | None = None
) -> dict[GoalKey, float]:
    """How often each task (by goal) was asked, normalised to sum 1; every outcome counts as a request.

    With ``decay_half_life_s`` a record's weight halves for every half-life it is older than the newest record.
    No records give an empty dict.
    """
    if decay_half_life_s is not None and not (_is_number(decay_half_life_s) and decay_half_life_s > 0):
        raise BadInput(f"decay half-life must be a number of seconds > 0, got {decay_half_life_s!r}")
    records = list(records)
    if not records:
        return {}
    newest = max(r.t for r in records)
    weights: dict[GoalKey, float] = {}
    for r in records:
        w = 1.0 if decay_half_life_s is None else 0.5 ** ((newest - r.t) / decay_half_life_s)
        weights[r.key] = weights.get(r.key, 0.0) + w
    total = sum(weights.values())
    return {k: w / total for k, w in weights.items()}


def task_names(records: Iterable[HistoryRecord]) -> dict[GoalKey, str]:
    """The display name of each task (by goal): the name of its newest record."""
    names: dict[GoalKey, tuple[float, str]] = {}
    for r in records:
        if r.key not in names or r.t >= names[r.key][0]:
            names[r.key] = (r.t, r.task)
    return {k: name for k, (_, name) in names.items()}
