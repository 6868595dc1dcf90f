"""HPWA's plans above level 1 improved without reordering (the default of ``whole`` refinement) against reordered.

Plans every task of a history on every hierarchy given (the baselines, and saved GA individuals with
``--individual``) both ways, ``whole`` refinement, the default search: **kept** (the plans of the levels above
``hpwa.refine.KEEP_ORDER_ABOVE`` improved by shortest routes and action elimination only, level 1's and level
0's in full: the default) and **reordered** (every level's plan reordered). A hierarchy with no planned level
above level 1 (rooms) plans the same both ways: its ratio is the measurement's spread. Task by task, every (hierarchy, variant) one after
the other in an order reversed from one task to the next, an empty subproblem cache each time, ``--rounds``
rounds after an uncounted warm-up round. Per hierarchy it prints the frequency-weighted planning CPU time of both
(median over the rounds), their ratio, and the execution-cost ratio of the final plans (the history's learned
cost model, the GA's ``h``), with the worst task's plan-cost ratio. The plans of one variant are the same every
round (the searches are bounded by memory, not time). Every final plan is checked by the in-process simulator.

    python bench/abstract_order.py --world campus-s17.json --history h17.jsonl

``RESULT hierarchies=<n> planning_ratio=<geometric mean of kept/reordered> planning_ratio_max=<...>
execution_ratio=<geometric mean> worst_task_cost_ratio=<max over tasks and hierarchies> <name>=<ratio> ...``
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.fileio import read_json
from elvira_pddl.hierarchy.ahgraph import Hierarchy, build_hierarchy
from elvira_pddl.hierarchy.baselines import baseline_hierarchy, baseline_names
from elvira_pddl.hierarchy.ga.decode import decode_world
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.history import read_history
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.hpwa.refine import plan_hpwa
from elvira_pddl.optimize.fitness import planning_seconds
from elvira_pddl.optimize.run import tasks_from_history
from elvira_pddl.plans.records import Refinement
from elvira_pddl.searches import DEFAULT_SEARCH, make_engine
from elvira_pddl.world import load_world

VARIANTS = (("kept", True), ("reordered", False))


def geometric_mean(values: list[float]) -> float:
    return math.exp(statistics.fmean(math.log(v) for v in values)) if values else math.nan


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--world", required=True)
    parser.add_argument("--history", required=True)
    parser.add_argument("--hierarchies", default=None, help="comma-separated baselines (default: all but flat)")
    parser.add_argument("--individual", action="append", default=[], help="a saved GA individual (JSON)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=17, help="community detection's seed")
    args = parser.parse_args(argv)

    world = load_world(args.world)
    history = read_history(args.history)
    tasks = tasks_from_history(history.records)
    model = ExecutionCostModel.learn(history.records, world)
    plan_world = model.learned_world()
    names = args.hierarchies.split(",") if args.hierarchies else [n for n in baseline_names(world) if n != "flat"]
    hierarchies: list[tuple[str, Hierarchy]] = [(n, baseline_hierarchy(plan_world, n, args.seed)) for n in names]
    graph = world.graph()
    for path in args.individual:
        individual = Individual.from_obj(read_json(path))
        hierarchies.append((path.rsplit("/", 1)[-1], build_hierarchy(plan_world, decode_world(individual, graph),
                                                                     name="individual")))
    engine = make_engine("inprocess", DEFAULT_SEARCH)
    combos = [(n, h, v, keep) for n, h in hierarchies for v, keep in VARIANTS]
    # per (hierarchy, variant): per round the weighted CPU; per task the final plan's execution cost
    cpu: dict[tuple[str, str], list[float]] = {(n, v): [] for n, _, v, _ in combos}
    cost: dict[tuple[str, str], list[float]] = {(n, v): [0.0] * len(tasks) for n, _, v, _ in combos}
    for rnd in range(args.rounds + 1):
        totals = dict.fromkeys(cpu, 0.0)
        for t, task in enumerate(tasks):
            for n, h, v, keep in (combos if (rnd + t) % 2 == 0 else combos[::-1]):
                plan = plan_hpwa(plan_world, task.goal, h, engine, timeout=args.timeout, validate=True,
                                 refinement=Refinement.WHOLE, cache=SubproblemCache(), keep_abstract_order=keep)
                if not plan.solved:
                    print(f"{n} {v}: task {task.name} not solved ({plan.status.value}: {plan.message})",
                          file=sys.stderr)
                    return 1
                totals[(n, v)] += task.frequency * planning_seconds(plan)
                cost[(n, v)][t] = model.estimate(plan.plan)
        if rnd:  # round 0 warms up
            for key, value in totals.items():
                cpu[key].append(value)
        print(f"round {rnd}/{args.rounds}", file=sys.stderr, flush=True)

    ratios, executions, worst = {}, [], 0.0
    for n, _ in hierarchies:
        kept, reordered = statistics.median(cpu[(n, "kept")]), statistics.median(cpu[(n, "reordered")])
        h_kept = sum(task.frequency * c for task, c in zip(tasks, cost[(n, "kept")]))
        h_reordered = sum(task.frequency * c for task, c in zip(tasks, cost[(n, "reordered")]))
        task_worst = max(a / b for a, b in zip(cost[(n, "kept")], cost[(n, "reordered")]))
        ratios[n], worst = kept / reordered, max(worst, task_worst)
        executions.append(h_kept / h_reordered)
        print(f"{n:24s} planning kept={kept * 1e3:8.2f} ms reordered={reordered * 1e3:8.2f} ms "
              f"ratio={kept / reordered:.3f}  execution kept={h_kept:9.2f} reordered={h_reordered:9.2f} "
              f"ratio={h_kept / h_reordered:.4f} worst_task={task_worst:.4f}")
    print(f"RESULT hierarchies={len(ratios)} planning_ratio={geometric_mean(list(ratios.values())):.3f} "
          f"planning_ratio_max={max(ratios.values()):.3f} execution_ratio={geometric_mean(executions):.4f} "
          f"worst_task_cost_ratio={worst:.4f} " + " ".join(f"{n}={r:.3f}" for n, r in ratios.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
