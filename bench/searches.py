"""Which search configuration HPWA should use by default: cost on one-box tasks, coverage on multi-box ones.

Every candidate plans the same tasks with HPWA over the rooms hierarchy (window refinement, the in-process
engine unless ``--engine``), each task within ``--timeout`` seconds:

* one-box tasks (random fetch and stack tasks): the cost of each candidate's plan against weighted A*'s, which
  is what the project planned with before (``cost_single``: the mean ratio), and the planning time;
* multi-box tasks (random 5- and 10-box tasks: boxes to far rooms, towers): the share solved (``coverage``),
  the median planning time of the solved ones and the cost against the cheapest plan any candidate found.

Candidates: single searches (``wastar``, ``greedy``, ``lama-first``) and portfolios (``searches.PORTFOLIOS``
and variants of ``auto`` built here: lama-first beside greedy search in the second stage, as before, plan
improvement without the reordering, no plan improvement, no weighted A* stage, weighted A* first for multi-box
tasks too). Planning times
are CPU time. The last line is the ``RESULT`` line of the default (``auto``).

    python bench/searches.py --world problems/elvira-end.json --seed 1
    python bench/searches.py --world W.json --seed 4        # held-out world and task seed
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import sys
from collections.abc import Callable

import numpy as np

from elvira_pddl.hierarchy.builders import rooms_hierarchy
from elvira_pddl.methods import plan_task
from elvira_pddl.planner.base import Engine
from elvira_pddl.planner.registry import DEFAULT_ENGINE
from elvira_pddl.plans.records import PlanMethod
from elvira_pddl.searches import (
    GREEDY_BUDGET_MB,
    GREEDY_BUDGET_S,
    PORTFOLIOS,
    Stage,
    make_engine,
    portfolio_engine,
)
from elvira_pddl.taskgen import TaskKind, random_tasks
from elvira_pddl.world import load_world

VARIANTS: dict[str, tuple[Stage, ...]] = {
    # what auto was before its second stage dropped lama-first: both greedy searches, the cheaper plan kept
    "auto-lama-beside": (PORTFOLIOS["auto"][0],
                         Stage(("greedy", "lama-first"), GREEDY_BUDGET_S, improve=True, memory_mb=GREEDY_BUDGET_MB),
                         *PORTFOLIOS["auto"][3:]),
    "auto-no-reorder": tuple(dataclasses.replace(s, reorder=False) for s in PORTFOLIOS["auto"]),
    "auto-no-improve": tuple(dataclasses.replace(s, improve=False) for s in PORTFOLIOS["auto"]),
    # auto without its first stage: greedy search first, improved, for one-box tasks too
    "auto-no-wastar": PORTFOLIOS["auto"][1:],
    # auto as it was before weighted A* was kept for one-box tasks: weighted A* first for every task
    "auto-wastar-always": (dataclasses.replace(PORTFOLIOS["auto"][0], max_placed=None), *PORTFOLIOS["auto"][1:]),
    "greedy-lama": (Stage(("greedy", "lama-first"), GREEDY_BUDGET_S, improve=True),
                    Stage(("lama-first", "greedy"), None, improve=True)),
}


def candidates(engine: str) -> dict[str, Callable[[], Engine]]:
    """Name -> a maker of the candidate's engine."""
    made: dict[str, Callable[[], Engine]] = {name: (lambda n=name: make_engine(engine, n))
                                             for name in ("wastar", "greedy", "lama-first", "auto")}
    for name, stages in VARIANTS.items():
        made[name] = lambda stages=stages, name=name: portfolio_engine(engine, stages, name)
    return made


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", default="problems/elvira-end.json")
    ap.add_argument("--seed", type=int, default=1, help="task seed")
    ap.add_argument("--single", type=int, default=8, help="one-box tasks")
    ap.add_argument("--multi", type=int, default=4, help="tasks of each k (5 and 10)")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--engine", default=DEFAULT_ENGINE.value)
    ap.add_argument("--only", nargs="*", help="candidates to run (default: all)")
    args = ap.parse_args()
    world = load_world(args.world)
    rng = np.random.default_rng(args.seed)
    single = random_tasks(world, args.single, rng, kinds=[TaskKind.FETCH, TaskKind.STACK])
    multi = [t for k in (5, 10) for t in random_tasks(world, args.multi, rng, max_boxes=k, min_boxes=k,
                                                      kinds=[TaskKind.MOVE, TaskKind.TOWER])]
    hierarchy = rooms_hierarchy(world)
    makers = {k: v for k, v in candidates(args.engine).items() if not args.only or k in args.only}
    print(f"world {world.name}: {len(single)} one-box and {len(multi)} multi-box tasks (seed {args.seed}); HPWA rooms, "
          f"window refinement, engine {args.engine}, {args.timeout:g} s a task")
    costs: dict[str, dict[str, float]] = {name: {} for name in makers}
    times: dict[str, dict[str, float]] = {name: {} for name in makers}
    for task in single + multi:
        row = []
        for name, make in makers.items():
            r = plan_task(world, task.goal, make(), hierarchy, PlanMethod.HPWA, timeout=args.timeout, validate=False)
            cpu = r.cpu_s
            if r.solved and r.cost is not None:
                costs[name][task.name], times[name][task.name] = r.cost, cpu
                row.append(f"{name} {cpu:.2f}s {r.cost:.0f}m")
            else:
                row.append(f"{name} {r.status.value}")
        print(f"  {task.name[:34]:34} " + " | ".join(row), flush=True)
    print(f"\n{'candidate':18} {'cost_single':>11} {'s_single':>9} {'coverage':>9} {'s_multi':>8} "
          f"{'cost_multi':>10} {'worst_multi':>11}")
    summary: dict[str, tuple[float, ...]] = {}
    for name in makers:
        ratios = [costs[name][t.name] / costs["wastar"][t.name] for t in single
                  if t.name in costs[name] and t.name in costs.get("wastar", {})]
        s_single = statistics.median(times[name][t.name] for t in single if t.name in times[name])
        solved = [t for t in multi if t.name in costs[name]]
        best = {t.name: min(c[t.name] for c in costs.values() if t.name in c) for t in multi
                if any(t.name in c for c in costs.values())}
        multi_ratios = [costs[name][t.name] / best[t.name] for t in solved]
        row = (statistics.fmean(ratios) if ratios else math.nan, s_single, len(solved) / len(multi),
               statistics.median(times[name][t.name] for t in solved) if solved else math.nan,
               statistics.fmean(multi_ratios) if multi_ratios else math.nan,
               max(multi_ratios) if multi_ratios else math.nan)
        summary[name] = row
        print(f"{name:18} {row[0]:11.4f} {row[1]:9.3f} {row[2]:9.2f} {row[3]:8.3f} {row[4]:10.4f} {row[5]:11.4f}")
    if "auto" in summary:
        a = summary["auto"]
        print(f"RESULT cost_single={a[0]:.4f} s_single={a[1]:.3f} coverage={a[2]:.3f} s_multi={a[3]:.3f} "
              f"cost_multi={a[4]:.4f} worst_multi={a[5]:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
