"""The default search (``auto``) against a variant of it, side by side: HPWA's CPU time and plan costs.

Both plan the same tasks with HPWA over the given baseline hierarchies and refinements, an empty subproblem cache
for every task, in alternating rounds (CPU time; the median of the rounds). The tasks are random ones
(``--single`` one-box and ``--multi`` 2..``--max-boxes``-box tasks, seed ``--seed``) or a history's
(``--history``, weighted by their frequencies, as the GA weighs them). Per hierarchy and refinement: auto's CPU over the variant's
(``cpu_ratio``), and auto's plan costs over the variant's (geometric mean, worst, best; how many of auto's plans
are dearer and cheaper). The variants are ``bench/searches.py``'s; the default, ``auto-wastar-always``, is auto as
it was before its weighted A* stage was kept for one-box tasks: weighted A* first for every task, multi-box ones
included.

The last line is the ``RESULT`` line (the figures of the first hierarchy and refinement).

    python bench/auto_variants.py --world problems/elvira-end.json --single 30 --multi 10 --seed 2
    python bench/auto_variants.py --world campus-s17.json --history h17.jsonl --refinement whole
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys

import numpy as np
from searches import VARIANTS  # bench/searches.py: the variants of auto it compares

from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.hierarchy.baselines import baseline_hierarchy
from elvira_pddl.history import read_history
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.methods import plan_task
from elvira_pddl.optimize.run import tasks_from_history
from elvira_pddl.planner.base import Engine
from elvira_pddl.planner.registry import DEFAULT_ENGINE
from elvira_pddl.plans.records import PlanMethod, Refinement
from elvira_pddl.searches import make_engine, portfolio_engine
from elvira_pddl.taskgen import TaskKind, random_tasks
from elvira_pddl.tasks import Task
from elvira_pddl.world import World, load_world


def measure(world: World, tasks: list[Task], engine: Engine, hierarchy: Hierarchy,
            refinement: Refinement) -> tuple[float, list[float]]:
    """Weighted CPU seconds of planning every task, and each task's plan cost (inf when not solved)."""
    cpu, costs = 0.0, []
    for task in tasks:
        plan = plan_task(world, task.goal, engine, hierarchy, PlanMethod.HPWA, timeout=60, validate=False,
                         refinement=refinement, cache=SubproblemCache())
        cpu += task.frequency * plan.cpu_s
        costs.append(plan.cost if plan.solved and plan.cost is not None else math.inf)
    return cpu, costs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", default="problems/elvira-end.json")
    ap.add_argument("--history", help="plan the tasks of this history (weighted) instead of random ones")
    ap.add_argument("--single", type=int, default=20, help="random one-box tasks")
    ap.add_argument("--multi", type=int, default=10, help="random multi-box tasks")
    ap.add_argument("--max-boxes", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1, help="task seed")
    ap.add_argument("--variant", choices=sorted(VARIANTS), default="auto-wastar-always")
    ap.add_argument("--hierarchies", default="rooms,groups")
    ap.add_argument("--refinement", default="whole,window", help="comma-separated: whole, window")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--engine", default=DEFAULT_ENGINE.value)
    args = ap.parse_args()
    world = load_world(args.world)
    if args.history:
        tasks = tasks_from_history(read_history(args.history).records)
    else:
        rng = np.random.default_rng(args.seed)
        tasks = random_tasks(world, args.single, rng, kinds=[TaskKind.FETCH, TaskKind.STACK]) if args.single else []
        if args.multi:
            tasks += random_tasks(world, args.multi, rng, max_boxes=args.max_boxes, min_boxes=2,
                                  kinds=[TaskKind.MOVE, TaskKind.TOWER, TaskKind.CLEAR])
    engines = {"auto": make_engine(args.engine), args.variant: portfolio_engine(args.engine, VARIANTS[args.variant],
                                                                                args.variant)}
    print(f"world {world.name}: {len(tasks)} tasks; auto against {args.variant}, {args.rounds} rounds")
    first = None
    for name in args.hierarchies.split(","):
        hierarchy = baseline_hierarchy(world, name, args.seed)
        for refinement in (Refinement(r) for r in args.refinement.split(",")):
            cpu: dict[str, list[float]] = {k: [] for k in engines}
            costs: dict[str, list[float]] = {}
            for r in range(args.rounds):
                order = list(engines) if r % 2 == 0 else list(reversed(engines))
                for key in order:
                    seconds, costs[key] = measure(world, tasks, engines[key], hierarchy, refinement)
                    cpu[key].append(seconds)
            ratios = [a / v for a, v in zip(costs["auto"], costs[args.variant])
                      if math.isfinite(a) and math.isfinite(v)]
            unsolved = {k: sum(not math.isfinite(c) for c in v) for k, v in costs.items()}
            auto_s, variant_s = statistics.median(cpu["auto"]), statistics.median(cpu[args.variant])
            row = {"cpu_ratio": auto_s / variant_s, "auto_cpu_s": auto_s, "variant_cpu_s": variant_s,
                   "cost_geomean": float(np.exp(np.mean(np.log(ratios)))), "cost_worst": max(ratios),
                   "cost_best": min(ratios), "dearer": sum(x > 1.0005 for x in ratios),
                   "cheaper": sum(x < 0.9995 for x in ratios), "unsolved_auto": unsolved["auto"],
                   "unsolved_variant": unsolved[args.variant]}
            print(f"  {name:10} {refinement.value:6} " + " ".join(
                f"{k}={v:.4f}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()), flush=True)
            first = first or row
    assert first is not None
    print("RESULT " + " ".join(f"{k}={v:.4f}" if isinstance(v, float) else f"{k}={v}" for k, v in first.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
