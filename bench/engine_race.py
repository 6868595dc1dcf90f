"""The in-process engine's race (weighted A* against a blind uniform-cost search) against its exact mode (Fast
Downward's weighted A* alone), on whole tasks: HPWA over rooms (whole refinement) and pruned flat planning.

The two engines alternate task by task (the order swapped every task and round); per task the CPU time
(``time.process_time`` around ``plan_task``, no validation) is the median over the rounds; printed: the median
over the tasks, the sums, the median per-task ratio, and the plan costs (tasks where the race's plan is cheaper
or dearer).

    python bench/engine_race.py --world problems/elvira-end.json --random-tasks 40 --seed 1
    python bench/engine_race.py --world W.json --random-tasks 20 --seed 5 --max-boxes 3 --rounds 3
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from elvira_pddl.hierarchy.builders import rooms_hierarchy
from elvira_pddl.methods import plan_task
from elvira_pddl.planner.inprocess_engine import InProcessEngine
from elvira_pddl.plans.records import PlanMethod, Refinement
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.tasks import load_tasks
from elvira_pddl.world import load_world


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", required=True)
    ap.add_argument("--tasks", help="a tasks file (default: --random-tasks)")
    ap.add_argument("--random-tasks", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-boxes", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    world = load_world(args.world)
    tasks = (load_tasks(args.tasks, world) if args.tasks else
             random_tasks(world, args.random_tasks, np.random.default_rng(args.seed), max_boxes=args.max_boxes))
    engines = {"race": InProcessEngine(), "exact": InProcessEngine(exact=True)}
    figures = {}
    for name, method, hierarchy in (("hpwa", PlanMethod.HPWA, rooms_hierarchy(world)), ("flat", PlanMethod.FLAT, None)):
        cpu: dict[str, list[list[float]]] = {e: [[] for _ in tasks] for e in engines}
        cost: dict[str, list[float]] = {e: [0.0] * len(tasks) for e in engines}
        for r in range(args.rounds):
            for i, task in enumerate(tasks):
                for e in (list(engines) if (r + i) % 2 == 0 else list(engines)[::-1]):
                    start = time.process_time()
                    plan = plan_task(world, task.goal, engines[e], hierarchy, method, validate=False,
                                     refinement=Refinement.WHOLE)
                    cpu[e][i].append((time.process_time() - start) * 1000.0)
                    cost[e][i] = plan.cost if plan.cost is not None else float("nan")
        med = {e: [statistics.median(x) for x in cpu[e]] for e in engines}
        ratio = statistics.median(a / b for a, b in zip(med["race"], med["exact"]))
        cheaper = sum(a < b - 1e-9 for a, b in zip(cost["race"], cost["exact"]))
        dearer = sum(a > b + 1e-9 for a, b in zip(cost["race"], cost["exact"]))
        print(f"{name}: {len(tasks)} tasks x {args.rounds} rounds; CPU per task: median race "
              f"{statistics.median(med['race']):.3f} ms, exact {statistics.median(med['exact']):.3f} ms; sums "
              f"{sum(med['race']):.1f} / {sum(med['exact']):.1f} ms; per-task ratio median {ratio:.3f}; cost sums "
              f"{sum(cost['race']):.2f} / {sum(cost['exact']):.2f}; the race's plan cheaper on {cheaper}, dearer on "
              f"{dearer}")
        figures[name] = (statistics.median(med["race"]), statistics.median(med["exact"]), ratio,
                         sum(cost["race"]) / sum(cost["exact"]), dearer)
    h, f = figures["hpwa"], figures["flat"]
    print(f"RESULT hpwa_race_ms={h[0]:.3f} hpwa_exact_ms={h[1]:.3f} hpwa_ratio={h[2]:.3f} hpwa_cost_ratio={h[3]:.4f} "
          f"hpwa_dearer={h[4]} flat_race_ms={f[0]:.3f} flat_exact_ms={f[1]:.3f} flat_ratio={f[2]:.3f} "
          f"flat_cost_ratio={f[3]:.4f} flat_dearer={f[4]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
