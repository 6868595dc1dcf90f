"""``elvira-pddl pddl``: exit codes, one-line errors, the plan's text and JSON forms, lazy imports, export."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import taskography
from toy import problem, write

from elvira_pddl.cli import main
from elvira_pddl.pddl.validate import validate_pddl_plan
from elvira_pddl.planner.base import PlanResult, PlanStatus

LINE = re.compile(r"^\([a-z][\w-]*( [^\s()]+)*\)$")


def cli(*args: object):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture
def toy(tmp_path: Path) -> tuple[Path, Path, Path]:
    return write(tmp_path, problem(3, 2, [(0, 1, 2, 1), (2, 1, 1, 1)]))


def test_plan_text_and_out_file(toy: tuple[Path, Path, Path], tmp_path: Path) -> None:
    d, p, m = toy
    result = cli("pddl", "plan", d, p, "--mapping", m, "--out", tmp_path / "plan.txt")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert all(LINE.match(line) for line in lines[:-1])
    assert lines[-1] == f"; cost = {len(lines) - 1} (unit cost)"
    assert (tmp_path / "plan.txt").read_text().splitlines() == lines
    validate_pddl_plan(d, p, [line[1:-1].split() for line in lines[:-1]])


def test_plan_json(toy: tuple[Path, Path, Path]) -> None:
    d, p, m = toy
    result = cli("pddl", "plan", d, p, "--mapping", m, "--json", "--method", "flat")
    data = json.loads(result.stdout)
    assert result.exit_code == 0
    assert {"status", "plan", "cost", "planning_time_s", "cpu_time_s", "stats", "method", "levels",
            "message"} <= set(data)
    assert data["status"] == "solved" and data["method"] == "flat" and data["cost"] == len(data["plan"])
    validate_pddl_plan(d, p, data["plan"])


def test_unsolvable_exit_1(tmp_path: Path) -> None:
    d, p, m = write(tmp_path, problem(3, 2, [(0, 1, 2, 1)], sealed=((2, 0),)))
    result = cli("pddl", "plan", d, p, "--mapping", m)
    assert result.exit_code == 1 and "unsolvable" in result.stderr


def test_usage_exit_2(toy: tuple[Path, Path, Path]) -> None:
    d, p, _ = toy
    result = cli("pddl", "plan", d, p, "--method", "sideways")
    assert result.exit_code == 2 and len(result.stderr.strip().splitlines()) == 1


def test_bad_input_exit_3(toy: tuple[Path, Path, Path], tmp_path: Path) -> None:
    d, _, m = toy
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (problem p) (:domain toyrooms)\n  (:objects r0 - room)\n  (:init (at r9 r0))\n")
    result = cli("pddl", "plan", d, bad, "--mapping", m)
    assert result.exit_code == 3
    assert result.stderr.strip().count("\n") == 0
    assert f"{bad}:" in result.stderr and "missing ')'" in result.stderr
    (tmp_path / "map.json").write_text('{"levels": ["spot"]}')
    result = cli("pddl", "plan", d, toy[1], "--mapping", tmp_path / "map.json")
    assert result.exit_code == 3 and "at least two type names" in result.stderr


def test_timeout_exit_4(tmp_path: Path) -> None:
    boxes = [(k, 1, 19 - k, 1) for k in range(8)]
    d, p, m = write(tmp_path, problem(20, 4, boxes))
    result = cli("pddl", "plan", d, p, "--mapping", m, "--timeout", "0.01")
    assert result.exit_code == 4, result.output


def test_engine_failure_exit_5(toy: tuple[Path, Path, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    from elvira_pddl.pddl import hpwa

    monkeypatch.setattr(hpwa, "solve_task", lambda *a, **k: PlanResult(PlanStatus.ERROR, message="it broke"))
    d, p, m = toy
    result = cli("pddl", "plan", d, p, "--mapping", m)
    assert result.exit_code == 5 and "it broke" in result.stderr


def test_plan_imports_neither_unified_planning_nor_networkx(toy: tuple[Path, Path, Path]) -> None:
    d, p, m = toy
    code = ("import sys\nfrom elvira_pddl.cli import main\ntry:\n"
            f"    main(['pddl', 'plan', {str(d)!r}, {str(p)!r}, '--mapping', {str(m)!r}])\n"
            "except SystemExit as e:\n    code = e.code\n"
            "print(code, 'unified_planning' in sys.modules, 'networkx' in sys.modules, file=sys.stderr)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert run.stderr.strip().splitlines()[-1] == "0 False False"
    steps = [line[1:-1].split() for line in run.stdout.splitlines() if LINE.match(line)]
    assert steps and run.stdout.splitlines()[-1] == f"; cost = {len(steps)} (unit cost)"
    validate_pddl_plan(d, p, steps)


def test_export_prune(tmp_path: Path) -> None:
    domain, prob = taskography("tiny10", 9)
    result = cli("pddl", "export", domain, prob, "--prune", "--out", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "out" / "domain.pddl").read_text() == domain.read_text()
    planned = cli("pddl", "plan", tmp_path / "out" / "domain.pddl", tmp_path / "out" / "problem.pddl",
                  "--method", "flat", "--json")
    data = json.loads(planned.stdout)
    assert data["status"] == "solved"
    validate_pddl_plan(domain, prob, data["plan"])
    full = cli("pddl", "export", domain, prob, "--out", tmp_path / "full")
    assert full.exit_code == 0
    assert len((tmp_path / "out" / "problem.pddl").read_text()) < len((tmp_path / "full" / "problem.pddl").read_text())


@pytest.mark.parametrize(("search", "needle"), [("auto", "unknown search 'auto'"), ("bogus", "unknown search 'bogus'"),
                                                ("foo(bar)", "Fast Downward cannot run this search")])
def test_a_search_pddl_plan_cannot_run_is_a_one_line_usage_error(toy: tuple[Path, Path, Path], search: str,
                                                                  needle: str) -> None:
    d, p, m = toy
    for extra in ([], ["--json"]):
        result = cli("pddl", "plan", d, p, "--mapping", m, "--search", search, *extra)
        assert result.exit_code == 2, result.output
        lines = result.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("elvira-pddl: error: ") and needle in lines[0]
        assert result.stdout == ""


def test_pddl_plan_never_writes_its_plan_over_an_input(toy: tuple[Path, Path, Path]) -> None:
    d, p, m = toy
    before = d.read_text()
    result = cli("pddl", "plan", d, p, "--mapping", m, "--out", d)
    assert result.exit_code == 2 and "is also DOMAIN" in result.stderr
    assert d.read_text() == before


def test_export_never_writes_over_its_inputs(tmp_path: Path) -> None:
    folder = tmp_path
    d, p, m = write(folder, problem(3, 2, [(0, 1, 2, 1)]))
    inputs = d, p  # named as export names its outputs
    assert [f.name for f in inputs] == ["domain.pddl", "problem.pddl"]
    before = [f.read_text() for f in inputs]
    result = cli("pddl", "export", *inputs, "--mapping", m, "--prune", "--out", folder)
    assert result.exit_code == 2, result.output
    assert "is also PROBLEM" in result.stderr or "is also DOMAIN" in result.stderr
    assert [f.read_text() for f in inputs] == before


@pytest.mark.parametrize(("sealed", "timeout", "code"), [(((2, 0),), 300.0, 1), ((), 0.01, 4)],
                         ids=["unsolvable", "timeout"])
def test_export_prune_without_a_plan_exits_with_the_planners_code(tmp_path: Path, sealed: tuple, timeout: float,
                                                                  code: int) -> None:
    boxes = [(0, 1, 2, 1)] if sealed else [(k, 1, 19 - k, 1) for k in range(8)]
    d, p, m = write(tmp_path, problem(3 if sealed else 20, 2 if sealed else 4, boxes, sealed=sealed))
    result = cli("pddl", "export", d, p, "--mapping", m, "--prune", "--timeout", timeout, "--out", tmp_path / "out")
    assert result.exit_code == code, result.output
    assert len(result.stderr.strip().splitlines()) == 1 and "cannot prune" in result.stderr
    assert not (tmp_path / "out" / "problem.pddl").exists()
