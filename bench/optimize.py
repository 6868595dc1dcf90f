"""The GA optimizer against the baseline hierarchies, in one run, in the units of eq. 11.

Prints the cost (the eq. 11 denominator, with its planning p and execution h parts) of every baseline (flat,
rooms, community), then the GA's best and mean after each generation with the seconds it took. Then the GA's best
and the baselines are measured again **side by side**: ``--remeasure`` rounds (default 5), each planning every
task on every one of them in a rotating order with an empty subproblem cache, in this one process; the median of
the rounds is what the ``RESULT`` line compares. (The GA's own figure is the minimum over every noisy measurement
it made, the baselines' one measurement each: comparing those flatters the GA.) The last line is the ``RESULT``
line (see bench/RESULTS.md for recorded runs).

    python bench/optimize.py --world problems/elvira-end.json --history problems/elvira-end-history.jsonl \\
        --generations 30 --seed 1 --cost planning
"""

from __future__ import annotations

import argparse
import statistics
import sys

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.baselines import baseline_hierarchies
from elvira_pddl.hierarchy.ga.decode import decode
from elvira_pddl.hierarchy.ga.loop import GAConfig
from elvira_pddl.history import read_history
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.optimize.fitness import FitnessConfig, HierarchyEvaluator
from elvira_pddl.optimize.kinds import CostKind
from elvira_pddl.optimize.run import OptimizeResult, OptimizeSettings, run_optimize
from elvira_pddl.progress import Progress, progress_style
from elvira_pddl.world import World, load_world


def side_by_side(world: World, records: list, result: OptimizeResult, fitness: FitnessConfig, seed: int,
                 rounds: int, quiet: bool = False) -> dict[str, float]:
    """Median cost of the GA's best and of each baseline over ``rounds`` interleaved, uncached measurements."""
    evaluator = HierarchyEvaluator(world, result.tasks, ExecutionCostModel.learn(records, world), fitness)
    maps = {"best": decode(result.best_individual, world.graph())}
    maps.update((name, h.parent_maps()) for name, h in baseline_hierarchies(world, seed).items())
    hierarchies = {name: evaluator.hierarchy(m, name) for name, m in maps.items()}
    names = list(hierarchies)
    costs: dict[str, list[float]] = {name: [] for name in names}
    with Progress("side by side", rounds * len(names), unit="measurements", style=progress_style(quiet)) as bar:
        for r in range(rounds):
            for name in names[r % len(names):] + names[:r % len(names)]:
                evaluator.cache = SubproblemCache()
                costs[name].append(evaluator.evaluate(hierarchies[name]).cost)
                bar.advance(1, f"round {r + 1}: {name}")
        bar.finish()
    return {name: statistics.median(values) for name, values in costs.items()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", required=True)
    ap.add_argument("--history", required=True)
    ap.add_argument("--generations", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cost", choices=[k.value for k in CostKind], default="time")
    ap.add_argument("--population", type=int, default=15)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--refinement", choices=["whole", "window"], default="whole")
    ap.add_argument("--plan-costs", choices=["learned", "distance"], default="learned")
    ap.add_argument("--no-seed-baselines", action="store_true")
    ap.add_argument("--remeasure", type=int, default=5, help="side-by-side rounds for the RESULT line (default 5)")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = ap.parse_args()
    world = load_world(args.world)
    history = read_history(args.history)
    for line, reason in history.problems:
        print(f"warning: {args.history}:{line}: skipped: {reason}", file=sys.stderr)
    settings = OptimizeSettings(
        generations=args.generations, seed=args.seed, ga=GAConfig(population_size=args.population),
        fitness=FitnessConfig(cost=args.cost, refinement=args.refinement, plan_costs=args.plan_costs),
        workers=args.workers,
        seed_baselines=not args.no_seed_baselines,
    )
    print(f"world {world.name}: {len(world.places)} places; {len(history.records)} history records; "
          f"cost {args.cost}; population {args.population}; seed {args.seed}")
    shown = False
    bar = Progress("optimize", args.generations, unit="generations", style=progress_style(args.quiet))

    def report(record, baselines) -> None:
        nonlocal shown
        if not shown:
            for name, ev in baselines.items():
                print(f"baseline {name:10} cost {ev.cost:12.6g}  p {ev.planning_s:10.5g}  h {ev.execution_s:10.5g}  "
                      f"levels {ev.extra.get('sizes')}")
            shown = True
        print(f"generation {record.generation + 1:3d}  best {record.best_cost:12.6g}  p {record.best_planning_s:10.5g}"
              f"  h {record.best_execution_s:10.5g}  mean {record.mean_cost:12.6g}  {record.seconds:7.2f} s  "
              f"new evaluations {record.new_evaluations}", flush=True)
        bar.update(record.generation + 1, f"best {record.best_cost:.6g}")

    with bar:
        result = run_optimize(world, history.records, settings, report)
        bar.finish()
    seconds = statistics.mean(r.seconds for r in result.records)
    print(f"best hierarchy: levels {[lv.graph.number_of_nodes() for lv in result.best.levels]}; in-run best "
          f"{result.best_evaluation.cost:.6g}")
    medians = side_by_side(world, history.records, result, settings.fitness, args.seed, max(1, args.remeasure),
                           args.quiet)
    print(f"side by side (median of {max(1, args.remeasure)} rounds): "
          + "  ".join(f"{name} {cost:.6g}" for name, cost in medians.items()))
    best, rooms = medians.pop("best"), medians["rooms"]
    base = min(medians.values())
    print(f"RESULT seconds_per_generation={seconds:.3f} best_cost={best:.6g} best_baseline_cost={base:.6g} "
          f"ratio={best / base:.4f} rooms_ratio={best / rooms:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
