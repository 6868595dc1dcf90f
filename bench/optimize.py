"""The GA optimizer against the baseline hierarchies, in one run, in the units of eq. 11.

Prints the cost (the eq. 11 denominator, with its planning p and execution h parts) of every baseline (flat,
rooms, groups, site on a campus, community), then the GA's best and mean after each generation with the seconds
it took. The GA measures the head of every generation ``--ga-remeasure`` more times (default 2) and reports as its
best the best median of such repeated measurements: its *in-run best*. Then the GA's best and the baselines are
measured again **side by side**: ``--remeasure`` rounds (default 5) after an uncounted warm-up round, each planning
every task on every one of them, task by task, in a rotating order with an empty subproblem cache, in this one
process (see ``side_by_side``); the median of the rounds is what the ``RESULT`` line compares, with the in-run best beside its re-measured cost (``inrun_ratio``), and the in-run best
relative to the baseline the GA measured beside it when it was crowned, against that ratio side by side
(``inrun_relative_ratio``: free of the load's drift over the run). Finally the rank
correlation (Spearman) between the measured planning time and the deterministic effort (``--cost effort``'s
stand-in) over every hierarchy the run scored. The last line is the ``RESULT`` line (bench/RESULTS.md).
``--save-best FILE`` writes the GA's best individual (JSON; the GA's own, also when ``optimize`` returns a
baseline that cost less, ``kept_baseline``), so that it can be measured again later:
``--judge FILE`` runs no GA and measures that individual side by side with the baselines.

With an effort cost (``effort``, ``planning-effort``) the GA ranks by the exact effort and measures nothing
twice; the side by side is then measured in the kind it stands in for (``time``, ``planning``), ``inrun_ratio``
is the in-run effort over the best's effort scored again (1 unless the effort were not deterministic), and
``inrun_relative_ratio`` the best's effort relative to the baseline cheapest by effort, against the same ratio
measured side by side: how far the effort's ranking holds in CPU time.

    python bench/optimize.py --world problems/elvira-end.json --history problems/elvira-end-history.jsonl \\
        --generations 30 --seed 1 --cost planning
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from dataclasses import replace

from scipy.stats import spearmanr

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.fileio import read_json, write_json_atomic
from elvira_pddl.hierarchy.baselines import baseline_hierarchy, baseline_names
from elvira_pddl.hierarchy.ga.decode import decode_world
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.loop import GAConfig
from elvira_pddl.history import read_history
from elvira_pddl.optimize.fitness import FitnessConfig, HierarchyEvaluator
from elvira_pddl.optimize.kinds import CostKind
from elvira_pddl.optimize.run import (
    OptimizeSettings,
    reference_baseline,
    run_optimize,
    tasks_from_history,
    tasks_in_world,
)
from elvira_pddl.planner.registry import DEFAULT_ENGINE
from elvira_pddl.progress import Progress, progress_style
from elvira_pddl.tasks import Task
from elvira_pddl.world import World, load_world


def side_by_side(world: World, records: list, tasks: list[Task], individual: Individual, fitness: FitnessConfig,
                 seed: int, rounds: int, quiet: bool = False) -> dict[str, float]:
    """Median cost of ``individual`` ("best": the GA's best) and of each baseline on ``tasks`` over ``rounds``
    rounds, measured task by task (``HierarchyEvaluator.evaluate_together``).

    A round plans every task on every hierarchy, one hierarchy after the other, each from an empty subproblem
    cache: the hierarchies' measurements of one task lie milliseconds apart, so the machine's drifting speed
    falls on all of them alike; the hierarchies' order rotates from round to round. A first round, not counted,
    warms the process. With ``fitness.cap_factor`` a hierarchy's measurement stops at that many times the
    cheapest cost measured so far (the GA's best, scored once alone first, sets the first cap): such a cost is a
    lower bound, marked in the output."""
    evaluator = HierarchyEvaluator(world, tasks, ExecutionCostModel.learn(records, world), fitness)
    hierarchies = {"best": evaluator.hierarchy(decode_world(individual, world.graph()), "best")}
    hierarchies.update((name, baseline_hierarchy(evaluator.plan_world, name, seed)) for name in baseline_names(world))
    names = list(hierarchies)
    costs: dict[str, list[float]] = {name: [] for name in names}
    capped: set[str] = set()
    cheapest = evaluator.evaluate_together([hierarchies["best"]])[0].cost if fitness.cap_factor else math.inf
    with Progress("side by side", rounds + 1, unit="rounds", style=progress_style(quiet)) as bar:
        for r in range(rounds + 1):
            order = names[r % len(names):] + names[:r % len(names)]
            cap = fitness.cap_factor * cheapest if fitness.cap_factor and math.isfinite(cheapest) else None
            for name, evaluation in zip(order, evaluator.evaluate_together([hierarchies[n] for n in order], cap)):
                if evaluation.extra.get("capped"):
                    capped.add(name)
                else:
                    cheapest = min(cheapest, evaluation.cost)
                if r:
                    costs[name].append(evaluation.cost)
            bar.advance(1, f"round {r}" if r else "warm-up round")
        bar.finish()
    if capped:
        print(f"capped at {fitness.cap_factor:g}x the cheapest (lower bounds): {', '.join(sorted(capped))}")
    return {name: statistics.median(values) for name, values in costs.items()}


def judge(world: World, records: list, args: argparse.Namespace) -> int:
    """``--judge FILE``: the saved individual side by side with the baselines; a RESULT line of the ratios."""
    individual = Individual.from_obj(read_json(args.judge))
    fitness = FitnessConfig(cost=CostKind(args.cost).measured_kind, refinement=args.refinement,
                            plan_costs=args.plan_costs, search=args.search, engine=args.engine,
                            cap_factor=args.cap or None)
    tasks = tasks_in_world(tasks_from_history(records), world)
    medians = side_by_side(world, records, tasks, individual, fitness, args.seed, max(1, args.remeasure), args.quiet)
    print(f"side by side ({fitness.cost.value}, median of {max(1, args.remeasure)} rounds): "
          + "  ".join(f"{name} {cost:.6g}" for name, cost in medians.items()))
    best = medians.pop("best")
    base = min(medians, key=lambda n: (medians[n], n))
    print(f"RESULT best_cost={best:.6g} best_baseline={base} best_baseline_cost={medians[base]:.6g} "
          f"ratio={best / medians[base]:.4f} rooms_ratio={best / medians['rooms']:.4f}")
    return 0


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
    ap.add_argument("--ga-remeasure", type=int, default=2, help="extra measurements of each generation's head")
    ap.add_argument("--search", default="auto")
    ap.add_argument("--engine", default=DEFAULT_ENGINE.value)
    ap.add_argument("--cap", type=float, default=4.0, help="cost cap factor of the GA's evaluations (0: none)")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    ap.add_argument("--save-best", default=None, metavar="FILE",
                    help="write the GA's best individual (its seed vectors, JSON) to FILE, to measure it again later")
    ap.add_argument("--judge", default=None, metavar="FILE",
                    help="run no GA: measure the individual saved in FILE (--save-best) side by side with the "
                         "baselines, in the measured kind of --cost")
    args = ap.parse_args()
    world = load_world(args.world)
    history = read_history(args.history)
    for line, reason in history.problems:
        print(f"warning: {args.history}:{line}: skipped: {reason}", file=sys.stderr)
    if args.judge:
        return judge(world, history.records, args)
    settings = OptimizeSettings(
        generations=args.generations, seed=args.seed,
        ga=GAConfig(population_size=args.population, remeasure=args.ga_remeasure),
        fitness=FitnessConfig(cost=args.cost, refinement=args.refinement, plan_costs=args.plan_costs,
                              search=args.search, engine=args.engine, cap_factor=args.cap or None),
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
    if args.save_best:
        write_json_atomic(args.save_best, result.ga_individual.to_obj())
    seconds = statistics.mean(r.seconds for r in result.records)
    print(f"the GA's best hierarchy: levels {result.ga_evaluation.extra.get('sizes')}; in-run best "
          f"{result.ga_evaluation.cost:.6g}")
    kind = CostKind(args.cost)
    # an effort cost stands in for a measured one: the result is judged by the measured kind
    judged = replace(settings.fitness, cost=kind.measured_kind)
    # the GA's own best, also when optimize returns a baseline that cost less (result.kept_baseline)
    ga_individual, ga_evaluation = result.ga_individual, result.ga_evaluation
    if result.kept_baseline is not None:
        print(f"optimize returns the {result.kept_baseline} baseline: it cost less than the GA's best "
              f"({ga_evaluation.cost:.6g}); the figures below are the GA's best's")
    medians = side_by_side(world, history.records, result.tasks, ga_individual, judged, args.seed,
                           max(1, args.remeasure), args.quiet)
    print(f"side by side ({judged.cost.value}, median of {max(1, args.remeasure)} rounds): "
          + "  ".join(f"{name} {cost:.6g}" for name, cost in medians.items()))
    best, rooms = medians.pop("best"), medians["rooms"]
    base = min(medians.values())
    scored = [ev for ev in result.evaluations if math.isfinite(ev.cost) and "effort_s" in ev.extra
              and "measured_s" in ev.extra]
    rho = spearmanr([ev.extra["measured_s"] for ev in scored], [ev.extra["effort_s"] for ev in scored]).statistic \
        if len(scored) > 2 else math.nan
    relative = math.nan
    if kind.measured:
        inrun = ga_evaluation.cost
        print(f"in-run best {inrun:.6g} ({len(ga_evaluation.extra.get('measurements', [inrun]))} "
              f"measurements), re-measured {best:.6g}: ratio {inrun / best:.4f}")
        # the in-run best relative to the baseline measured beside it when it was crowned, against the same ratio
        # side by side: the machine's load may drift over a run, and a ratio measured side by side does not
        beside = ga_evaluation.extra.get("reference_cost")
        if result.reference is not None and beside:
            relative = (inrun / beside) / (best / medians[result.reference])
            print(f"in-run best / {result.reference} measured beside it: {inrun / beside:.4f}; side by side: "
                  f"{best / medians[result.reference]:.4f}; ratio {relative:.4f}")
    else:
        # the in-run cost is an exact effort (scored again, it is the same); what it claims is the best's
        # standing against the baselines, which the measured kind checks
        inrun = ga_evaluation.cost
        scorer = HierarchyEvaluator(world, result.tasks, ExecutionCostModel.learn(history.records, world),
                                    settings.fitness)
        again = scorer.evaluate(scorer.hierarchy(decode_world(ga_individual, world.graph()))).cost
        print(f"in-run best: effort {inrun:.6g}, scored again {again:.6g}: ratio {inrun / again:.4f}")
        reference = reference_baseline(result.baselines)
        if reference is not None:
            by_effort = ga_evaluation.cost / result.baselines[reference].cost
            relative = by_effort / (best / medians[reference])
            print(f"in-run best / {reference} by effort: {by_effort:.4f}; measured side by side: "
                  f"{best / medians[reference]:.4f}; ratio {relative:.4f}")
    print(f"planning time vs effort over {len(scored)} hierarchies: Spearman {rho:.3f}")
    inrun_ratio = inrun / (best if kind.measured else again)
    print(f"RESULT seconds_per_generation={seconds:.3f} best_cost={best:.6g} best_baseline_cost={base:.6g} "
          f"ratio={best / base:.4f} rooms_ratio={best / rooms:.4f} inrun_best={inrun:.6g} "
          f"inrun_ratio={inrun_ratio:.4f} inrun_relative_ratio={relative:.4f} effort_spearman={rho:.3f} "
          f"ga_ratio={best / base:.4f} kept_baseline={result.kept_baseline or '-'} "
          f"ga_s_per_gen={seconds:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
