"""``plan --json``: the same keys (and the same ``stats`` keys) whatever the method, engine and status, the
README documenting each of them, and a message on every outcome that is not solved."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import independent as ind
import pytest
from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.hierarchy.builders import rooms_hierarchy
from elvira_pddl.methods import plan_task
from elvira_pddl.planner.base import PlanResult, PlanStatus
from elvira_pddl.plans.records import STATS_KEYS, PlanMethod
from elvira_pddl.world import World, load_world

ROOT = Path(__file__).resolve().parents[1]
KEYS = ["status", "plan", "cost", "planning_time_s", "cpu_time_s", "stats", "method", "levels", "message"]


@dataclass
class Silent:
    """An engine that gives up with ``status`` and no message."""

    status: PlanStatus
    name: str = "silent"

    def solve(self, problem, timeout=None) -> PlanResult:
        return PlanResult(self.status, planning_time_s=0.001)


def _island(tmp_path: Path) -> Path:
    """tiny with one place cut off from the rest."""
    data = json.loads((ROOT / "problems" / "tiny.json").read_text())
    data["connections"] = [c for c in data["connections"] if "r2-p2" not in (c["a"], c["b"])]
    path = tmp_path / "island.json"
    path.write_text(json.dumps(data))
    return path


def _check(out: dict) -> None:
    assert list(out) == KEYS
    assert list(out["stats"]) == list(STATS_KEYS)
    assert all(v is None or isinstance(v, float) for v in out["stats"].values())
    if out["status"] == "solved":
        assert out["plan"] and out["cost"] is not None and out["stats"]["validated"] in (0.0, 1.0)
    else:
        assert out["plan"] == [] and out["cost"] is None and out["message"].strip()


@pytest.mark.parametrize("method", ["flat", "hpwa"])
@pytest.mark.parametrize("engine", ["inprocess", "fast", "up"])
def test_the_keys_are_the_same_solved_or_not(method, engine, tmp_path):
    runner = CliRunner()
    solved = runner.invoke(main, ["plan", str(ROOT / "problems" / "tiny.json"), "--goal", "(on b1 b3)",
                                  "--method", method, "--engine", engine, "--json"])
    assert solved.exit_code == 0
    _check(json.loads(solved.stdout))
    out = json.loads(solved.stdout)
    ind.check_world_plan(load_world(ROOT / "problems" / "tiny.json"), [("on", "b1", "b3")], out["plan"],
                         cost=out["cost"])
    unsolvable = runner.invoke(main, ["plan", str(_island(tmp_path)), "--goal", "(robot-at r2-p2)",
                                      "--method", method, "--engine", engine, "--json"])
    assert unsolvable.exit_code == 1
    out = json.loads(unsolvable.stdout)
    _check(out)
    assert "r2-p2 is not connected to the robot's place" in out["message"]
    text = runner.invoke(main, ["plan", str(_island(tmp_path)), "--goal", "(robot-at r2-p2)", "--method", method,
                                "--engine", engine])
    assert text.stderr.startswith("elvira-pddl: unsolvable: the planner proved") and len(text.stderr.splitlines()) == 1


@pytest.mark.parametrize("status", [PlanStatus.UNSOLVABLE, PlanStatus.TIMEOUT, PlanStatus.ERROR])
@pytest.mark.parametrize("method", list(PlanMethod))
def test_an_engine_that_gives_no_reason_still_leaves_a_message(status, method):
    world: World = load_world(ROOT / "problems" / "tiny.json")
    result = plan_task(world, (("robot-at", "r2-c"),), Silent(status), rooms_hierarchy(world), method)
    assert result.status is status
    out = result.to_json()
    _check(out)
    expected = {PlanStatus.UNSOLVABLE: "proved that no plan", PlanStatus.TIMEOUT: "time limit",
                PlanStatus.ERROR: "failed"}[status]
    assert expected in out["message"]


def test_the_readme_documents_every_key():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("### The `plan --json` object"):]
    section = section[: section.index("\n## ")]
    documented = set(re.findall(r"^\| `([a-z_]+)` \|", section, re.MULTILINE))
    assert set(KEYS) | set(STATS_KEYS) <= documented
