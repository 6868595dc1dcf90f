"""``optimize``: the GA over the hierarchy of a world, for the tasks of a history."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import click

from elvira_pddl.cli.help import CLUSTER_EPILOG, FIGURE_HELP, QUIET_HELP
from elvira_pddl.cli.options import CLUSTER_HELP, check_cluster, check_distinct_outputs, warn_skipped
from elvira_pddl.cli.types import OUTPUT_FILE, SECONDS, SEED
from elvira_pddl.errors import UsageError
from elvira_pddl.optimize.kinds import CostKind, PlanCosts
from elvira_pddl.plans.records import Refinement

if TYPE_CHECKING:
    from elvira_pddl.hierarchy.ga.records import Evaluation, GenerationRecord
    from elvira_pddl.history import HistoryRecord


def _read_history(path: str) -> list[HistoryRecord]:
    from elvira_pddl.history import read_history

    result = read_history(path)
    warn_skipped([f"{path}:{line}: skipped: {reason}" for line, reason in result.problems])
    return result.records


@click.command(epilog=CLUSTER_EPILOG)
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--history", "history_file", required=True, type=click.Path(), help="Task history (JSON Lines).")
@click.option("--generations", type=click.IntRange(0), default=None, help="Stop after N generations (default 30"
              " when no --time-budget).")
@click.option("--time-budget", type=SECONDS, default=None, help="Stop after S seconds.")
@click.option("--population", default=15, show_default=True, type=click.IntRange(2),
              help="Individuals (hierarchies) per generation.")
@click.option("--selection", type=click.Choice(["roulette", "tournament"]), default="roulette", show_default=True,
              help="How parents are drawn: roulette (the paper's, proportional to fitness) or tournament.")
@click.option("--cost", type=click.Choice([k.value for k in CostKind]), default="time", show_default=True,
              help="time: measured planning + estimated execution; planning: planning only; effort: "
                   "deterministic planning effort + execution; planning-effort: that effort only.")
@click.option("--refinement", type=click.Choice([r.value for r in Refinement]), default="whole", show_default=True,
              help="How HPWA refines each task when a hierarchy is scored (see 'plan --refinement').")
@click.option("--plan-costs", type=click.Choice([k.value for k in PlanCosts]), default="learned", show_default=True,
              help="What the planner minimises: the learned driving time, or the distance.")
@click.option("--remeasure", type=click.IntRange(0), default=2, show_default=True,
              help="Measure the best individuals of each generation this many more times; the run's best is the "
                   "best median of such repeated measurements (not used with the effort costs, which are exact).")
@click.option("--search", default="auto", show_default=True, help="Planner search (as for plan --search).")
@click.option("--cap", "cap_factor", type=click.FloatRange(min=0), default=4.0, show_default=True,
              help="Stop scoring a hierarchy once it costs this many times the best one so far (0: never).")
@click.option("--workers", type=click.IntRange(1), default=None, help="Evaluation processes (default: cores).")
@click.option("--cluster", default=None, metavar="ADDRESS", help=CLUSTER_HELP)
@click.option("--decay", "decay_half_life", type=SECONDS, default=None,
              help="Half-life in seconds of the recency decay of task frequencies.")
@click.option("--no-seed-baselines", is_flag=True, help="Start from random individuals only.")
@click.option("--seed", default=0, show_default=True, type=SEED,
              help="Random seed of the GA (and of the community baseline).")
@click.option("--out", default="hierarchy.json", show_default=True, type=OUTPUT_FILE,
              help="Best hierarchy (loadable by plan --hierarchy).")
@click.option("--checkpoint", type=OUTPUT_FILE, default=None, help="Checkpoint file (default: OUT.ckpt.json).")
@click.option("--resume", is_flag=True, help="Continue from the checkpoint.")
@click.option("--plot", type=OUTPUT_FILE, default=None,
              help=f"Figure of the GA's best and mean cost per generation against the baselines. {FIGURE_HELP}")
@click.option("--quiet", is_flag=True, help=QUIET_HELP)
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object: best cost and its parts, best levels and individual, baselines, "
                   "per-generation records (numbered from 0: progress's gen N is generation N-1), tasks, seconds, "
                   "out, checkpoint.")
def optimize(world_file: str, history_file: str, generations: int | None, time_budget: float | None,
             population: int, selection: str, cost: str, refinement: str, plan_costs: str, remeasure: int,
             search: str, cap_factor: float, workers: int | None, cluster: str | None,
             decay_half_life: float | None, no_seed_baselines: bool, seed: int, out: str,
             checkpoint: str | None, resume: bool, plot: str | None, quiet: bool, as_json: bool) -> None:
    """Optimize the hierarchy of WORLD for the tasks of a history (the GA of the ELVIRA paper)."""
    from elvira_pddl.figures import figure_format
    from elvira_pddl.hierarchy.ga.loop import GAConfig
    from elvira_pddl.optimize.fitness import FitnessConfig
    from elvira_pddl.optimize.plots import plot_costs
    from elvira_pddl.optimize.run import OptimizeSettings, run_optimize
    from elvira_pddl.progress import Progress, progress_style
    from elvira_pddl.searches import make_engine
    from elvira_pddl.world import load_world

    if plot:
        figure_format(plot)
    check_cluster(cluster, workers)
    make_engine(FitnessConfig().engine.value, search)  # an unknown search: one line here, not in every worker
    world = load_world(world_file)
    records = _read_history(history_file)
    if generations is None and time_budget is None:
        generations = 30
    out_path = Path(out)
    ckpt = Path(checkpoint) if checkpoint else out_path.with_name(out_path.name + ".ckpt.json")
    check_distinct_outputs({"--out": out_path, "--checkpoint": ckpt, "--plot": plot},
                           {"WORLD": world_file, "--history": history_file})
    if resume and not ckpt.exists():
        raise UsageError(f"--resume: no checkpoint at {ckpt}")
    if generations == 0 and not resume:
        raise UsageError("--generations 0 runs no generation: give 1 or more (0 only with --resume, to report "
                         "a checkpoint's run)")
    settings = OptimizeSettings(
        generations=generations, time_budget_s=time_budget, seed=seed,
        ga=GAConfig(population_size=population, selection=selection,
                    remeasure=remeasure),
        fitness=FitnessConfig(cost=CostKind(cost), refinement=Refinement(refinement),
                              plan_costs=PlanCosts(plan_costs), search=search,
                              cap_factor=cap_factor if cap_factor > 0 else None),
        workers=workers, cluster=cluster,
        decay_half_life_s=decay_half_life, seed_baselines=not no_seed_baselines, out=out_path,
        checkpoint=ckpt, resume=resume,
    )
    by_generations = generations is not None
    bar = Progress("optimize", generations if by_generations else time_budget,
                   unit="generations" if by_generations else "s", style=progress_style(quiet),
                   format_amount=None if by_generations else (lambda s: f"{s:.0f}"))

    said_baselines = False

    def progress(record: GenerationRecord, baselines: dict[str, Evaluation]) -> None:
        nonlocal said_baselines
        if not said_baselines:
            said_baselines = True
            bar.log("baselines: " + ", ".join(f"{k} {v.cost:.5g} s (p {v.planning_s:.4g})"
                                             for k, v in baselines.items()))
        status = (f"gen {record.generation + 1}: best {record.best_cost:.5g} s (p {record.best_planning_s:.4g}), "
                  f"mean {record.mean_cost:.5g}")
        bar.update(record.generation + 1 if by_generations else bar.elapsed(), status)

    with bar:
        result = run_optimize(world, records, settings, progress)
        done = result.records[-1].generation + 1 if result.records else 0
        stopped = generations is not None and done < generations  # a first Ctrl-C ends the run after a generation
        if stopped:
            bar.stop(f"stopped after generation {done} ({'Ctrl-C' if time_budget is None else '--time-budget'})")
        else:
            bar.finish()
    if stopped and time_budget is None:
        click.echo(f"elvira-pddl: warning: interrupted after generation {done} of {generations}: the best so far "
                   f"is written to {out_path}; --resume continues", err=True)
    if plot:
        plot_costs(result, Path(plot), world.name, cost)
    if as_json:
        click.echo(json.dumps({**result.to_json(), "out": str(out_path), "checkpoint": str(ckpt)}))
    else:
        best = result.best_evaluation
        click.echo(f"best cost {best.cost:.5g} s (planning {best.planning_s:.4g} s, execution {best.execution_s:.5g} s),"
                   f" levels {[lv.graph.number_of_nodes() for lv in result.best.levels]}; wrote {out_path}")
        if result.kept_baseline is not None:
            click.echo(f"  the {result.kept_baseline} baseline, which cost less than the GA's best (cost "
                       f"{result.ga_evaluation.cost:.5g} s, levels {result.ga_evaluation.extra.get('sizes')})")
        for name, ev in result.baselines.items():
            click.echo(f"  baseline {name:9} cost {ev.cost:.5g} s (planning {ev.planning_s:.4g}, "
                       f"execution {ev.execution_s:.5g})")
