"""The task history: JSON Lines round trips, corrupt lines reported with their number, frequencies."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from elvira_pddl.errors import BadInput
from elvira_pddl.history import (
    ActionRecord,
    HistoryRecord,
    append_record,
    read_history,
    task_frequencies,
    task_names,
    write_history,
)

A = (("robot-at", "p2"),)
B = (("on", "b3", "b1"), ("robot-at", "p9"))


def rec(t: float, goal=A, name: str = "go", outcome: str = "success") -> HistoryRecord:
    steps = (ActionRecord(("move", "p1", "p2"), 4.2), ActionRecord(("pick-up", "b3", "p2"), 9.5))
    return HistoryRecord(t, name, goal, steps, outcome, world_version=3)


def good_line(**changes: object) -> str:
    data = rec(1.0).to_dict()
    data.update(changes)
    return json.dumps(data)


def test_record_json_form() -> None:
    data = rec(12.5).to_dict()
    assert data == {
        "t": 12.5,
        "task": "go",
        "goal": ["(robot-at p2)"],
        "actions": [{"action": ["move", "p1", "p2"], "duration_s": 4.2},
                    {"action": ["pick-up", "b3", "p2"], "duration_s": 9.5}],
        "outcome": "success",
        "world_version": 3,
    }
    assert HistoryRecord.from_dict(data) == rec(12.5)
    assert "world_version" not in HistoryRecord(0.0, "x", A, (), "aborted").to_dict()


def test_append_and_read_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "history.jsonl"
    records = [rec(1.0), rec(2.0, B, "stack", "failure"), HistoryRecord(3.0, "nav", A, (), "aborted")]
    for r in records:
        append_record(path, r)
    text = path.read_text(encoding="utf-8")
    assert text.count("\n") == 3 and text.endswith("\n")
    result = read_history(path)
    assert result.records == records and result.problems == []
    write_history(tmp_path / "copy.jsonl", records)
    assert (tmp_path / "copy.jsonl").read_text(encoding="utf-8") == text


def test_corrupt_lines_are_reported_with_their_numbers(tmp_path: Path) -> None:
    lines = [
        good_line(),                                                     # 1 good
        '{"t": 1, "task": "go", "goal": [',                              # 2 bad JSON
        json.dumps({"t": 1, "task": "go", "goal": ["(robot-at p2)"]}),   # 3 missing keys
        good_line(actions=[{"action": ["move", "p1", "p2"], "duration_s": "4"}]),  # 4 wrong type
        good_line(outcome="exploded"),                                   # 5 unknown outcome
        "",                                                              # 6 blank: ignored
        good_line(goal=["(levitate b1)"]),                               # 7 unknown predicate
        good_line(t="yesterday"),                                        # 8 bad timestamp
        good_line(actions=[{"action": ["move", "p1"], "duration_s": 1}]),  # 9 wrong arity
        "[1, 2]",                                                        # 10 not an object
        good_line(t=7.0),                                                # 11 good
        good_line(world_version=1.5),                                    # 12 bad version
        good_line(goal=[]),                                              # 13 empty goal
        good_line(task=""),                                              # 14 empty name
    ]
    path = tmp_path / "h.jsonl"
    path.write_text("\n".join(lines) + "\n" + good_line()[:40], encoding="utf-8")  # 15 truncated
    result = read_history(path)
    assert [r.t for r in result.records] == [1.0, 7.0]
    numbers = [n for n, _ in result.problems]
    assert numbers == [2, 3, 4, 5, 7, 8, 9, 10, 12, 13, 14, 15]
    reasons = dict(result.problems)
    assert reasons[2].startswith("bad JSON")
    assert reasons[3] == "missing keys 'actions', 'outcome'"
    assert "duration_s" in reasons[4]
    assert "unknown outcome 'exploded'" in reasons[5]
    assert "unknown predicate 'levitate'" in reasons[7]
    assert "ISO-8601" in reasons[8]
    assert "move takes 2 arguments" in reasons[9]
    assert "expected a JSON object" in reasons[10]
    assert "world_version" in reasons[12]
    assert "goal" in reasons[13] and "task" in reasons[14]
    assert reasons[15].startswith("truncated line")
    assert all("\n" not in reason for reason in reasons.values())


def test_undecodable_and_nan_lines(tmp_path: Path) -> None:
    path = tmp_path / "h.jsonl"
    path.write_bytes(b"\xff\xfe garbage\n" + good_line(t=float("nan")).encode() + b"\n" + good_line().encode())
    result = read_history(path)
    assert [n for n, _ in result.problems] == [1, 2]
    assert result.problems[0][1] == "not UTF-8 text"
    assert len(result.records) == 1  # a last line without newline that parses is fine


def test_append_after_a_truncated_line_starts_a_new_line(tmp_path: Path) -> None:
    path = tmp_path / "h.jsonl"
    path.write_text(good_line() + "\n" + good_line()[:30], encoding="utf-8")
    append_record(path, rec(5.0))
    result = read_history(path)
    assert [r.t for r in result.records] == [1.0, 5.0]
    assert [n for n, _ in result.problems] == [2]


def test_timestamps_in_iso_8601() -> None:
    data = rec(0).to_dict()
    data["t"] = "2024-05-01T10:00:00Z"
    zoned = HistoryRecord.from_dict(data).t
    data["t"] = "2024-05-01T10:00:00"
    assert HistoryRecord.from_dict(data).t == zoned == 1714557600.0
    data["t"] = "2024-05-01T12:00:30+02:00"
    assert HistoryRecord.from_dict(data).t == zoned + 30


def test_missing_file_is_bad_input(tmp_path: Path) -> None:
    with pytest.raises(BadInput, match="cannot read"):
        read_history(tmp_path / "nope.jsonl")


def test_frequencies_without_decay() -> None:
    permuted = (B[1], B[0])
    records = [rec(1, A), rec(2, B), rec(3, A, outcome="aborted"), rec(4, permuted), rec(5, A), rec(6, A)]
    freq = task_frequencies(records)
    key_a, key_b = tuple(sorted(A)), tuple(sorted(B))
    assert freq == pytest.approx({key_a: 4 / 6, key_b: 2 / 6})
    assert sum(freq.values()) == pytest.approx(1.0)
    assert task_frequencies([]) == {}


def test_frequencies_with_decay() -> None:
    records = [rec(0.0, A), rec(100.0, B), rec(200.0, B)]
    freq = task_frequencies(records, decay_half_life_s=100.0)
    weights = {"a": 0.25, "b": 0.5 + 1.0}
    total = sum(weights.values())
    assert freq[tuple(sorted(A))] == pytest.approx(weights["a"] / total)
    assert freq[tuple(sorted(B))] == pytest.approx(weights["b"] / total)
    assert freq[tuple(sorted(A))] < task_frequencies(records)[tuple(sorted(A))]
    for bad in (0, -5.0, float("inf")):
        with pytest.raises(BadInput, match="half-life"):
            task_frequencies(records, decay_half_life_s=bad)


def test_decay_is_relative_to_the_newest_record_in_any_order() -> None:
    shuffled = [rec(1_000_200.0, B), rec(1_000_000.0, A), rec(1_000_100.0, B)]
    freq = task_frequencies(shuffled, decay_half_life_s=100.0)
    assert freq[tuple(sorted(A))] == pytest.approx(0.25 / 1.75)


def test_task_names_keep_the_newest_name() -> None:
    records = [rec(5.0, A, "old"), rec(9.0, A, "new"), rec(7.0, B, "stack"), rec(1.0, A, "older")]
    assert task_names(records) == {tuple(sorted(A)): "new", tuple(sorted(B)): "stack"}
