"""The ``simulate`` command: a life-long ELVIRA run in simulated (or real) time (see ``docs/lifelong.md``)."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import click

from elvira_pddl.cli.options import CLUSTER_HELP, check_cluster
from elvira_pddl.errors import UsageError
from elvira_pddl.optimize.kinds import CostKind


def _clock(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}"


def _progress(info: dict[str, Any]) -> None:
    done = info["t_s"] / info["end_s"] if info["end_s"] else 1.0
    wall = info["wall_s"]
    eta = wall * (1 - done) / done if done > 0 else 0.0
    click.echo(
        f"[{100 * done:5.1f}%] sim {_clock(info['t_s'])} step {info['step']:4d}  places {info['places']:4d} "
        f"rooms {info['rooms']:3d} boxes {info['boxes']:3d} tasks {info['tasks']}  best {info['best_cost']:9.2f} s"
        f"  restart {info['restart_best_cost']:9.2f}  rooms {info['rooms_cost']:9.2f}  "
        f"new evals {info['new_evaluations']:2d}+{info['restart_new_evaluations']:2d}  "
        f"wall {wall:7.1f} s  eta {eta:7.1f} s", err=True)


@click.command()
@click.option("--scenario", "scenario_name", default=None, help="elvira (the paper's 8-hour experiment) or small "
              "(default: elvira, or the scenario of the checkpoint in --out).")
@click.option("--hours", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Simulated hours (default: the scenario's, 8 for elvira); may be raised when resuming.")
@click.option("--speedup", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Run in real time at X simulated seconds per wall second (default: as fast as possible).")
@click.option("--seed", type=int, default=None, help="Scenario seed (default 0).")
@click.option("--cost", type=click.Choice([k.value for k in CostKind]), default=None,
              help="Fitness cost kind (default time: measured planning + estimated execution).")
@click.option("--population", type=click.IntRange(2), default=None, help="GA population (default 15).")
@click.option("--workers", type=click.IntRange(1), default=None,
              help="Evaluation processes (default: cores + 1, which keeps the cores busy while planners start).")
@click.option("--cluster", default=None, metavar="ADDRESS", help=CLUSTER_HELP)
@click.option("--resume", is_flag=True, help="Require a checkpoint in --out (one there is always continued).")
@click.option("--quiet", is_flag=True, help="No progress lines on stderr.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False),
              help="Folder for steps.csv, the figures, history, events, summary and the checkpoint.")
def simulate(scenario_name: str | None, hours: float | None, speedup: float | None, seed: int | None,
             cost: str | None, population: int | None, workers: int | None, cluster: str | None,
             resume: bool, quiet: bool, out_dir: str) -> None:
    """Run the life-long scenario: exploration, tasks and hierarchy optimization (repaired GA, restarted GA,
    rooms hierarchy); write one CSV row per optimizer step and the Figs. 10-11 plots; resumable."""
    from elvira_pddl.lifelong.scenario import build_scenario, scenario_config
    from elvira_pddl.lifelong.simulation import RunOptions, Simulation, checkpoint_config, read_checkpoint

    check_cluster(cluster, workers)
    out = Path(out_dir)
    data = read_checkpoint(out)
    overrides = {"hours": hours, "seed": seed, "cost": cost, "population": population}
    if data is None:
        if resume:
            raise UsageError(f"--resume: no checkpoint in {out}")
        config = scenario_config(scenario_name or "elvira", **overrides)
    else:
        saved = checkpoint_config(data)
        given = {"name": scenario_name, **overrides}
        for key, value in given.items():
            if key != "hours" and value is not None and value != getattr(saved, key):
                raise UsageError(f"{out} holds a run with {key}={getattr(saved, key)!r}, not {value!r}: "
                                 f"use another --out")
        config = replace(saved, hours=hours or saved.hours)
        if not quiet:
            click.echo(f"resuming {out} at simulated {_clock(data['scheduler']['now'])}", err=True)
    options = RunOptions(workers=workers or (os.cpu_count() or 2) + 1, cluster=cluster, speedup=speedup,
                         progress=None if quiet else _progress)
    scenario = build_scenario(config)
    simulation = Simulation.open(scenario, out, options, data)
    summary = simulation.run()
    assert summary is not None
    click.echo(f"{summary['steps']} optimizer steps, {summary['world_changes']} world changes; "
               f"wrote {out}/steps.csv, fig10-cost.png, fig11-cost-per-place.png, summary.json")
    click.echo(summary["result"])

