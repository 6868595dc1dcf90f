"""Progress: a bar on a terminal, plain periodic lines elsewhere, nothing with --quiet, and 100% at the end of
every command that shows it."""

from __future__ import annotations

import io
import re
from pathlib import Path

from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.progress import Progress, ProgressStyle, progress_style

ROOT = Path(__file__).resolve().parents[1]
TINY, TASKS = str(ROOT / "problems" / "tiny.json"), str(ROOT / "problems" / "tiny-tasks.json")


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_style_follows_the_stream_and_quiet():
    assert progress_style(quiet=True, stream=Terminal()) is ProgressStyle.QUIET
    assert progress_style(stream=Terminal()) is ProgressStyle.BAR
    assert progress_style(stream=io.StringIO()) is ProgressStyle.LINES


def test_plain_lines_are_periodic_and_end_at_100_percent_once():
    out = io.StringIO()
    with Progress("job", 10, unit="runs", style=ProgressStyle.LINES, stream=out, interval_s=3600) as bar:
        for k in range(1, 10):
            bar.update(k, status=f"run {k}")
        bar.log("a note")
        bar.finish()
        bar.finish()
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("job:  10.0% (1/10 runs)") and lines[0].endswith("run 1")
    assert lines[1] == "a note"
    assert lines[2].startswith("job: 100.0% (10/10 runs)") and len(lines) == 3
    assert "eta" in lines[0] and "eta" not in lines[2]


def test_lines_reach_100_percent_when_the_last_update_does():
    out = io.StringIO()
    with Progress("job", 4, style=ProgressStyle.LINES, stream=out, interval_s=3600) as bar:
        for k in range(1, 5):
            bar.update(k)
        bar.finish()
    assert [line.split()[1] for line in out.getvalue().splitlines()] == ["25.0%", "100.0%"]


def test_without_a_total_the_end_is_100_percent_of_what_was_done():
    out = io.StringIO()
    with Progress("scan", None, style=ProgressStyle.LINES, stream=out, interval_s=0) as bar:
        bar.advance(3)
        bar.finish()
    first, last = out.getvalue().splitlines()
    assert "%" not in first and "(3 " not in first and "(3)" in first
    assert "100.0% (3/3)" in last


def test_quiet_writes_nothing_and_the_bar_ends_full():
    out = io.StringIO()
    with Progress("job", 5, style=ProgressStyle.QUIET, stream=out) as bar:
        bar.update(2)
        bar.log("x")
        bar.finish()
    assert out.getvalue() == ""
    term = Terminal()
    with Progress("job", 5, unit="runs", style=ProgressStyle.BAR, stream=term) as bar:
        bar.update(2, "two")
        bar.log("a note above the bar")
        bar.finish("done")
    text = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", term.getvalue())
    assert "a note above the bar" in text
    assert "100%" in text and "(5/5 runs)" in text and "done" in text


def test_history_generate_reports_every_run_and_ends_at_100_percent(tmp_path):
    runner = CliRunner()
    result = runner.invoke(main, ["history", "generate", TINY, "--tasks", TASKS, "--runs", "3", "--seed", "1",
                                  "--out", str(tmp_path / "h.jsonl")])
    assert result.exit_code == 0, result.stderr
    lines = result.stderr.splitlines()
    assert lines[0].startswith("history:  33.3% (1/3 runs)")
    assert [line for line in lines if "100.0%" in line] == [lines[-1]]
    quiet = runner.invoke(main, ["history", "generate", TINY, "--tasks", TASKS, "--runs", "2", "--seed", "1",
                                 "--out", str(tmp_path / "q.jsonl"), "--quiet"])
    assert quiet.exit_code == 0 and quiet.stderr == ""


def test_optimize_and_simulate_end_at_100_percent(tmp_path):
    runner = CliRunner()
    history = tmp_path / "h.jsonl"
    runner.invoke(main, ["history", "generate", TINY, "--tasks", TASKS, "--runs", "3", "--seed", "1", "--out",
                         str(history), "--quiet"])
    result = runner.invoke(main, ["optimize", TINY, "--history", str(history), "--generations", "2", "--population",
                                  "3", "--cost", "effort", "--workers", "1", "--out", str(tmp_path / "b.json")])
    assert result.exit_code == 0, result.stderr
    lines = result.stderr.splitlines()
    assert lines[0].startswith("baselines: flat ")
    assert lines[-1].startswith("optimize: 100.0% (2/2 generations)") and "gen 2: best" in lines[-1]
    quiet = runner.invoke(main, ["optimize", TINY, "--history", str(history), "--generations", "1", "--population",
                                 "3", "--cost", "effort", "--workers", "1", "--out", str(tmp_path / "c.json"),
                                 "--quiet"])
    assert quiet.exit_code == 0 and quiet.stderr == ""
    out = tmp_path / "sim"
    result = runner.invoke(main, ["simulate", "--scenario", "small", "--seed", "2", "--hours", "0.05",
                                  "--population", "3", "--cost", "effort", "--workers", "1", "--figures", "svg",
                                  "--out", str(out)])
    assert result.exit_code == 0, result.stderr
    last = result.stderr.splitlines()[-1]
    assert last.startswith("simulate: 100.0% (00:03:00/00:03:00 simulated)"), result.stderr
    assert (out / "fig10-cost.svg").read_text().lstrip().startswith("<?xml")
    assert (out / "fig11-cost-per-place.svg").exists() and not (out / "fig10-cost.png").exists()
