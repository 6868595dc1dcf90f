"""A short simulated run end to end: CSV, plots, RESULT line, and a resume after a kill giving the same result.

Every plan the robot is given in the run is checked independently on the world and goal it was made for
(``independent.checked_planner``).
"""

from __future__ import annotations

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from independent import checked_planner

from elvira_pddl.cli.simulate import simulate
from elvira_pddl.errors import UsageError
from elvira_pddl.hierarchy.builders import load_hierarchy
from elvira_pddl.lifelong.report import COLUMNS, recovery_steps, result_line, summarize
from elvira_pddl.world import load_world

#: 12 simulated minutes of the small building (seed 2 has a manipulation task from the start and two world
#: changes), a population of 4 and the deterministic effort cost, so a resumed run must match exactly.
ARGS = ["--scenario", "small", "--seed", "2", "--hours", "0.2", "--population", "4", "--cost", "effort",
        "--workers", "2", "--quiet"]
RESULT = re.compile(r"^RESULT cost_per_place_drop=-?\d+\.\d{4} places_growth=\d+\.\d{4} "
                    r"repaired_vs_restart_steps=(\d+\.\d{4}|nan) wall_s=\d+\.\d$")
SAME = ("steps.csv", "history.jsonl", "events.jsonl")


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    from elvira_pddl.lifelong.simulation import Simulation

    out = tmp_path_factory.mktemp("run") / "out"
    checked: list = []
    original = Simulation._plan
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Simulation, "_plan",
                      lambda self, world, goal: checked_planner(lambda w, g: original(self, w, g), checked)(world,
                                                                                                          goal))
        result = CliRunner().invoke(simulate, [*ARGS, "--out", str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert checked, "the robot planned"
    return out, result.output


def test_the_run_writes_the_csv_plots_and_the_result_line(uninterrupted: tuple[Path, str]) -> None:
    out, output = uninterrupted
    assert RESULT.match(output.strip().splitlines()[-1]), output
    with open(out / "steps.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == COLUMNS
    assert [float(r["t_s"]) for r in rows] == [60.0 * k for k in range(12)], "one row per optimizer minute"
    assert int(rows[-1]["places"]) > int(rows[0]["places"])
    assert sum(int(r["world_changed"]) for r in rows) >= 2
    assert all(r["restarted"] == r["world_changed"] for r in rows)
    versions = [int(r["world_version"]) for r in rows]
    assert versions == sorted(versions) and versions[-1] > versions[0]
    for name in ("fig10-cost.png", "fig11-cost-per-place.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    world = load_world(out / "world.json")
    assert len(world.places) == int(rows[-1]["places"])
    assert load_hierarchy(world, out / "hierarchy.json").levels[0].graph.number_of_nodes() == len(world.places)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["result"] == output.strip().splitlines()[-1]
    history = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
    assert history and all(r["outcome"] == "success" for r in history)
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    assert {e["source"] for e in events} >= {"anchoring"}
    assert [e["version"] for e in events] == sorted(e["version"] for e in events)


def _kill_after(out: Path, steps: int) -> None:
    """Run the command in a subprocess and SIGKILL it (and its workers) once ``steps`` steps are checkpointed."""
    cmd = [sys.executable, "-m", "elvira_pddl.cli", "simulate", *ARGS, "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                if len(json.loads((out / "checkpoint.json").read_text())["rows"]) >= steps:
                    break
            except (OSError, ValueError):
                pass
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be killed"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def test_a_killed_run_resumes_to_the_same_result(uninterrupted: tuple[Path, str], tmp_path: Path) -> None:
    reference, output = uninterrupted
    out = tmp_path / "out"
    _kill_after(out, 5)
    checkpoint = json.loads((out / "checkpoint.json").read_text())
    assert 5 <= len(checkpoint["rows"]) < 12 and not checkpoint["finished"]
    result = CliRunner().invoke(simulate, [*ARGS, "--out", str(out), "--resume"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    for name in SAME:
        assert (out / name).read_text() == (reference / name).read_text(), name
    strip = re.compile(r" wall_s=.*$")
    assert strip.sub("", result.output.splitlines()[-1]) == strip.sub("", output.splitlines()[-1])


def test_resume_needs_a_matching_checkpoint(uninterrupted: tuple[Path, str], tmp_path: Path) -> None:
    result = CliRunner().invoke(simulate, [*ARGS, "--out", str(tmp_path / "none"), "--resume"])
    assert isinstance(result.exception, UsageError) and "no checkpoint" in str(result.exception)
    reference, output = uninterrupted
    again = CliRunner().invoke(simulate, ["--out", str(reference), "--quiet"], catch_exceptions=False)
    assert again.exit_code == 0, "a finished run reports its result again"
    assert again.output.splitlines()[-1].split(" wall_s=")[0] == output.splitlines()[-1].split(" wall_s=")[0]
    result = CliRunner().invoke(simulate, ["--out", str(reference), "--seed", "3"])
    assert isinstance(result.exception, UsageError) and "seed=2" in str(result.exception)


def test_recovery_steps_and_result_line() -> None:
    def row(cpp: float, changed: int) -> dict:
        return {"world_changed": changed, "cost_per_place": cpp, "restart_cost_per_place": cpp * 2, "places": 10,
                "best_cost": cpp * 10, "restart_best_cost": cpp * 20, "rooms_cost_per_place": 1.0,
                "rooms_cost": 10.0}

    rows = [row(5.0, 0), row(4.0, 0), row(3.8, 1), row(3.9, 0), row(4.2, 1), row(4.0, 0), row(4.1, 0)]
    assert recovery_steps(rows, "cost_per_place") == [1, 3], "regained at once; then never: 3 steps to the end"
    rows[2]["restart_cost_per_place"], rows[3]["restart_cost_per_place"] = 9.0, 7.0
    rows[6]["restart_cost_per_place"] = 6.9
    assert recovery_steps(rows, "restart_cost_per_place") == [2, 3]
    summary = summarize(rows, 12.34)
    assert summary["cost_per_place_drop"] == pytest.approx(1 - 4.1 / 5.0)
    assert summary["places_growth"] == 1.0
    assert summary["repaired_vs_restart_steps"] == pytest.approx(2.0 / 2.5)
    assert RESULT.match(result_line(summary))
