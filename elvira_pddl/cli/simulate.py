"""The ``simulate`` command: a life-long ELVIRA run in simulated (or real) time (see ``docs/lifelong.md``)."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import click

from elvira_pddl.cli.help import CLUSTER_EPILOG, QUIET_HELP
from elvira_pddl.cli.options import CLUSTER_HELP, check_cluster
from elvira_pddl.cli.types import OUTPUT_FOLDER, SEED, FiniteFloat
from elvira_pddl.errors import UsageError
from elvira_pddl.optimize.kinds import CostKind


def _clock(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}"


def _status(info: dict[str, Any]) -> str:
    return (f"step {info['step']}: places {info['places']} rooms {info['rooms']} boxes {info['boxes']} "
            f"tasks {info['tasks']}; best {info['best_cost']:.6g} s, restarted {info['restart_best_cost']:.6g}, "
            f"rooms {info['rooms_cost']:.6g}")


@click.command(epilog=CLUSTER_EPILOG)
@click.option("--scenario", "scenario_name", default=None, help="elvira (the paper's 8-hour experiment) or small "
              "(default: elvira, or the scenario of the checkpoint in --out).")
@click.option("--hours", type=FiniteFloat(0.0, 1.0e5, low_open=True), default=None,
              help="Simulated hours (default: the scenario's, 8 for elvira); may be raised when resuming.")
@click.option("--speedup", type=FiniteFloat(0.0, 1.0e9, low_open=True), default=None,
              help="Run in real time at X simulated seconds per wall second (default: as fast as possible).")
@click.option("--seed", type=SEED, default=None, help="Scenario seed (default 0).")
@click.option("--cost", type=click.Choice([k.value for k in CostKind]), default=None,
              help="Fitness cost kind (default time: measured planning + estimated execution).")
@click.option("--population", type=click.IntRange(2), default=None, help="GA population (default 15).")
@click.option("--workers", type=click.IntRange(1), default=None,
              help="Evaluation processes (default: cores + 1, which keeps the cores busy while planners start).")
@click.option("--cluster", default=None, metavar="ADDRESS", help=CLUSTER_HELP)
@click.option("--resume", is_flag=True, help="Require a checkpoint in --out (one there is always continued).")
@click.option("--quiet", is_flag=True, help=QUIET_HELP)
@click.option("--figures", "figure_format", type=click.Choice(["png", "svg", "pdf"]), default="png",
              show_default=True, help="File format of fig10-cost and fig11-cost-per-place.")
@click.option("--out", "out_dir", required=True, type=OUTPUT_FOLDER,
              help="Folder for steps.csv, the figures, history, events, summary and the checkpoint.")
def simulate(scenario_name: str | None, hours: float | None, speedup: float | None, seed: int | None,
             cost: str | None, population: int | None, workers: int | None, cluster: str | None,
             resume: bool, quiet: bool, figure_format: str, out_dir: str) -> None:
    """Run the life-long scenario: exploration, tasks and hierarchy optimization (repaired GA, restarted GA,
    rooms hierarchy); write one CSV row per optimizer step and the Figs. 10-11 plots; resumable."""
    from elvira_pddl.lifelong.scenario import build_scenario, scenario_config
    from elvira_pddl.lifelong.simulation import (
        RunOptions,
        Simulation,
        checkpoint_clock,
        checkpoint_config,
        read_checkpoint,
    )
    from elvira_pddl.progress import Progress, progress_style

    check_cluster(cluster, workers)
    out = Path(out_dir)
    data = read_checkpoint(out)
    overrides = {"hours": hours, "seed": seed, "cost": cost, "population": population}
    if data is None:
        if resume:
            raise UsageError(f"--resume: no checkpoint in {out}")
        config = scenario_config(scenario_name or "elvira", **overrides)
    else:
        saved = checkpoint_config(data, out)
        given = {"name": scenario_name, **overrides}
        for key, value in given.items():
            if key != "hours" and value is not None and value != getattr(saved, key):
                raise UsageError(f"{out} holds a run with {key}={getattr(saved, key)!r}, not {value!r}: "
                                 f"use another --out")
        config = replace(saved, hours=hours or saved.hours)
    bar = Progress("simulate", config.hours * 3600.0, unit="simulated", style=progress_style(quiet),
                   format_amount=_clock)
    if data is not None:
        now = checkpoint_clock(data, out)
        bar.log(f"resuming {out} at simulated {_clock(now)}")
        bar.completed = now

    def progress(info: dict[str, Any]) -> None:
        bar.update(info["t_s"], _status(info))

    options = RunOptions(workers=workers or (os.cpu_count() or 2) + 1, cluster=cluster, speedup=speedup,
                         progress=progress, figure_suffix=f".{figure_format}")
    scenario = build_scenario(config)
    with bar:
        simulation = Simulation.open(scenario, out, options, data)
        summary = simulation.run()
        assert summary is not None
        bar.finish()
    click.echo(f"{summary['steps']} optimizer steps, {summary['world_changes']} world changes; "
               f"wrote {out}/steps.csv, fig10-cost.{figure_format}, fig11-cost-per-place.{figure_format}, "
               f"summary.json")
    click.echo(summary["result"])

