"""The life-long scenario over several seeds and both cost kinds: cost-per-place drop, places growth, repaired vs
restarted GA.

Each (cost kind, seed) is a full ``simulate`` run in its own folder under ``--out`` (``OUT/COST/seed-N``,
resumable: rerunning the same command continues unfinished runs). Per run the RESULT metrics are printed; then
one ``RESULT cost=KIND ...`` line per cost kind averages them over the seeds (``repaired_vs_restart_steps`` is
the mean of the per-seed ratios, ``pooled_ratio`` the ratio of the mean recovery counts over every world change
of every seed; ``wall_s`` the total). By default both kinds run: ``planning`` (the part of eq. 11 a hierarchy
controls, which the life-long targets are about) and ``time`` (eq. 11 itself, always reported beside it; its
cost-per-place drop measures how the scenario's execution costs grow, the same for every hierarchy). See
docs/lifelong.md.

    python bench/lifelong.py --seeds 0 1 2 3 4 --out /tmp/lifelong-bench
    python bench/lifelong.py --seeds 0 --cost planning --hours 2 --out /tmp/lifelong-short
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
from pathlib import Path

from elvira_pddl.lifelong.report import recovery_steps
from elvira_pddl.lifelong.scenario import build_scenario, scenario_config
from elvira_pddl.lifelong.simulation import RunOptions, Simulation, checkpoint_config, read_checkpoint
from elvira_pddl.optimize.kinds import CostKind
from elvira_pddl.progress import Progress, progress_style


def run_seed(seed: int, cost: str, args: argparse.Namespace) -> dict:
    out = Path(args.out) / cost / f"seed-{seed}"
    data = read_checkpoint(out)
    config = scenario_config(args.scenario, seed=seed, hours=args.hours, cost=cost)
    if data is not None and checkpoint_config(data) != config:
        raise SystemExit(f"{out} holds another run ({checkpoint_config(data)}); use another --out")
    bar = Progress(f"seed {seed}", config.hours * 3600.0, unit="simulated s", style=progress_style(args.quiet),
                   format_amount=lambda s: f"{s:.0f}")
    options = RunOptions(workers=args.workers, progress=lambda info: bar.update(info["t_s"], f"step {info['step']}"))
    with bar:
        simulation = Simulation.open(build_scenario(config), out, options, data)
        summary = simulation.run()
        assert summary is not None
        bar.finish()
    summary["recovery"] = (recovery_steps(simulation.rows, "cost_per_place"),
                           recovery_steps(simulation.rows, "restart_cost_per_place"))
    return summary


def result_line(cost: str, summaries: list[dict]) -> str:
    """The averaged ``RESULT cost=KIND seeds=N ...`` line of one cost kind."""
    repaired = [n for s in summaries for n in s["recovery"][0]]
    restarted = [n for s in summaries for n in s["recovery"][1]]
    pooled = statistics.fmean(repaired) / statistics.fmean(restarted) if restarted else math.nan
    ratios = [s["repaired_vs_restart_steps"] for s in summaries if math.isfinite(s["repaired_vs_restart_steps"])]
    return (f"RESULT cost={cost} seeds={len(summaries)} "
            f"cost_per_place_drop={statistics.fmean(s['cost_per_place_drop'] for s in summaries):.4f} "
            f"places_growth={statistics.fmean(s['places_growth'] for s in summaries):.4f} "
            f"repaired_vs_restart_steps={statistics.fmean(ratios) if ratios else math.nan:.4f} "
            f"pooled_ratio={pooled:.4f} wall_s={sum(s['wall_s'] for s in summaries):.1f}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="elvira")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--hours", type=float, default=None, help="simulated hours per seed (default: the scenario's)")
    ap.add_argument("--cost", choices=[k.value for k in CostKind], nargs="+", default=["planning", "time"],
                    help="cost kinds to run, each over every seed (default: planning and time)")
    ap.add_argument("--workers", type=int, default=(os.cpu_count() or 2) + 1)
    ap.add_argument("--out", required=True)
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = ap.parse_args()
    for cost in args.cost:
        summaries = []
        for seed in args.seeds:
            s = run_seed(seed, cost, args)
            summaries.append(s)
            print(f"{cost} seed {seed}: {s['result']}  (world changes {s['world_changes']}, recovery steps repaired "
                  f"{s['repaired_recovery_mean']:.2f} vs restarted {s['restart_recovery_mean']:.2f}; rooms "
                  f"hierarchy drop {s['rooms_cost_per_place_drop']:.3f}, restarted GA drop "
                  f"{s['restart_cost_per_place_drop']:.3f})", flush=True)
        print(result_line(cost, summaries), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
