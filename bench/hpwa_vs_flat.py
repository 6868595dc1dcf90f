"""HPWA against flat planning on the same world and tasks, side by side in one run.

Per task: naive flat (no relevance pruning), flat with pruning, HPWA on the rooms hierarchy and on the deepest
builder hierarchy (``groups``): planning time (wall; the totals also in CPU time), expanded states, plan cost
(metres) and the ratios; every plan is validated on the full flat problem with unified-planning's validator; the
median HPWA (rooms) time per task; the ratio of the engine calls' CPU time alone (``engine_speedup``: flat's
over HPWA's rooms, about the bound on ``hpwa_speedup_cpu`` while both run the same engine). The speed-ups of the RESULT line are ratios of wall times, with the same ratios
of CPU times beside them (``*_cpu``: steadier on a loaded machine). Then
the per-call time of each engine on a 10-place problem. The last line is the ``RESULT`` line (see bench/RESULTS.md
for recorded runs).

    python bench/hpwa_vs_flat.py --world problems/elvira-end.json --tasks problems/elvira-end-tasks.json
    python bench/hpwa_vs_flat.py --world W.json --random-tasks 6 --seed 7 --skip-naive
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import sys
import time
from typing import Any

import numpy as np
from fixtures import side_by_side, ten_place_problem

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy
from elvira_pddl.methods import plan_task
from elvira_pddl.planner.base import Engine, PlanResult
from elvira_pddl.planner.registry import DEFAULT_ENGINE, ENGINE_NAMES, get_engine
from elvira_pddl.plans.records import TaskPlan
from elvira_pddl.progress import Progress, progress_style
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.tasks import load_tasks
from elvira_pddl.world import load_world


class EngineClock:
    """An engine that sums the CPU time of its calls (this thread's, around each ``solve``: writing the task and
    searching, without the Python of the method around the calls), to bound the speed-up: while both run the
    same engine, HPWA cannot be faster than flat planning by much more than the ratio of their engine calls alone
    (flat planning's time outside its one call is about 2% of it)."""

    def __init__(self, engine: Engine) -> None:
        self.engine, self.cpu_s = engine, 0.0

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        start = time.thread_time()
        try:
            return self.engine.solve(problem, timeout)
        finally:
            self.cpu_s += time.thread_time() - start

    def __getattr__(self, name: str) -> Any:
        return getattr(self.engine, name)


def run(world, goal, engine, method, hierarchy=None, prune=True, timeout=600.0, refinement="whole") -> TaskPlan:
    gc.collect()  # the garbage of the previous plan (validation included) is not this one's planning time
    return plan_task(world, goal, engine, hierarchy, method, timeout=timeout, prune=prune, validate=True,
                     refinement=refinement)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", required=True)
    ap.add_argument("--tasks")
    ap.add_argument("--random-tasks", type=int)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip-naive", action="store_true")
    ap.add_argument("--naive-timeout", type=float, default=900.0)
    ap.add_argument("--refinement", choices=["window", "whole"], default="whole")
    ap.add_argument("--engine", choices=ENGINE_NAMES, default=DEFAULT_ENGINE)
    ap.add_argument("--calls", type=int, default=20, help="calls per engine for the per-call time")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = ap.parse_args()
    if (args.tasks is None) == (args.random_tasks is None):
        ap.error("give exactly one of --tasks or --random-tasks")
    world = load_world(args.world)
    tasks = (load_tasks(args.tasks, world) if args.tasks
             else random_tasks(world, args.random_tasks, np.random.default_rng(args.seed)))
    engine = EngineClock(get_engine(args.engine))
    hierarchies = {"rooms": rooms_hierarchy(world), "groups": groups_hierarchy(world)}
    print(f"world {world.name}: {len(world.places)} places, {len(world.rooms())} rooms, {len(world.boxes)} boxes; "
          f"{len(tasks)} tasks; engine {engine.name}; refinement {args.refinement}")
    for name, h in hierarchies.items():
        print(f"  hierarchy {name}: levels {[lv.graph.number_of_nodes() for lv in h.levels]}")
    methods = (["naive"] if not args.skip_naive else []) + ["flat", "hpwa-rooms", "hpwa-groups"]
    totals = {m: {"time": 0.0, "cpu": 0.0, "cost": 0.0, "expanded": 0, "failed": 0, "engine": 0.0}
              for m in methods}
    hpwa_task_s: list[float] = []
    hpwa_task_cpu_s: list[float] = []
    print(f"{'task':28} {'method':12} {'status':10} {'time_s':>9} {'expanded':>9} {'cost_m':>9} {'calls':>6} "
          f"{'t/flat':>7} {'c/flat':>7}")
    with Progress("tasks", len(tasks) * len(methods), unit="plans", style=progress_style(args.quiet)) as bar:
        for task in tasks:
            results: dict[str, TaskPlan] = {}
            for m in methods:
                bar.advance(0, f"{task.name}: {m}")
                engine_cpu = engine.cpu_s
                if m == "naive":
                    r = run(world, task.goal, engine, "flat", prune=False, timeout=args.naive_timeout)
                elif m == "flat":
                    r = run(world, task.goal, engine, "flat")
                else:
                    r = run(world, task.goal, engine, "hpwa", hierarchies[m.split("-")[1]],
                            refinement=args.refinement)
                results[m] = r
                if m == "hpwa-rooms":
                    hpwa_task_s.append(r.planning_time_s)
                    hpwa_task_cpu_s.append(r.cpu_time_s if r.cpu_time_s is not None else math.nan)
                t = totals[m]
                t["engine"] += engine.cpu_s - engine_cpu
                t["time"] += r.planning_time_s
                t["cpu"] += r.cpu_time_s if r.cpu_time_s is not None else math.nan
                t["expanded"] += int(r.stats.get("expanded", 0))
                t["cost"] += r.cost if r.cost is not None else math.nan
                t["failed"] += int(not r.solved)
                bar.advance(1)
            flat = results["flat"]
            for m, r in results.items():
                tr = r.planning_time_s / flat.planning_time_s if flat.planning_time_s else math.nan
                cr = (r.cost / flat.cost) if (r.cost is not None and flat.cost) else math.nan
                cost = f"{r.cost:9.2f}" if r.cost is not None else f"{'-':>9}"
                print(f"{task.name[:28]:28} {m:12} {r.status.value:10} {r.planning_time_s:9.3f} "
                      f"{int(r.stats.get('expanded', 0)):9d} {cost} {int(r.stats.get('calls', 1)):6d} {tr:7.3f} "
                      f"{cr:7.3f}")
            sys.stdout.flush()
        bar.finish()
    print("totals:")
    for m, t in totals.items():
        print(f"  {m:12} time {t['time']:9.3f} s  cpu {t['cpu']:9.3f} s  expanded {t['expanded']:9d}  cost {t['cost']:10.2f} m  "
              f"failed {t['failed']}")
    flat_t, hpwa_t = totals["flat"]["time"], totals["hpwa-rooms"]["time"]
    hpwa_speedup = flat_t / hpwa_t
    cpu_speedup = totals["flat"]["cpu"] / totals["hpwa-rooms"]["cpu"]
    deep_cpu_speedup = totals["flat"]["cpu"] / totals["hpwa-groups"]["cpu"]
    deep_speedup = flat_t / totals["hpwa-groups"]["time"]
    naive_speedup = totals["naive"]["time"] / hpwa_t if "naive" in totals else math.nan
    cost_ratio = totals["hpwa-rooms"]["cost"] / totals["flat"]["cost"]
    deep_cost_ratio = totals["hpwa-groups"]["cost"] / totals["flat"]["cost"]
    engine_speedup = totals["flat"]["engine"] / totals["hpwa-rooms"]["engine"]
    print(f"engine calls alone (CPU): flat {totals['flat']['engine']:.3f} s, HPWA rooms "
          f"{totals['hpwa-rooms']['engine']:.3f} s, ratio {engine_speedup:.2f}: the most HPWA can gain on this "
          f"engine, were the rest of the method free")
    print(f"HPWA rooms: {hpwa_speedup:.2f}x faster than pruned flat ({cpu_speedup:.2f}x in CPU time), cost ratio "
          f"{cost_ratio:.3f}; HPWA groups: {deep_speedup:.2f}x ({deep_cpu_speedup:.2f}x CPU), cost ratio "
          f"{deep_cost_ratio:.3f}")
    task_ms, task_cpu_ms = statistics.median(hpwa_task_s) * 1000, statistics.median(hpwa_task_cpu_s) * 1000
    print(f"HPWA rooms per task: median {task_ms:.2f} ms wall, {task_cpu_ms:.2f} ms CPU")
    problem = ten_place_problem()
    calls = side_by_side({"inprocess": get_engine("inprocess"), "fast": get_engine("fast")}, problem, args.calls)
    calls |= side_by_side({"up": get_engine("up")}, problem, max(2, args.calls // 2))
    in_ms, fast_ms, up_ms = calls["inprocess"].wall, calls["fast"].wall, calls["up"].wall
    print(f"per call on a 10-place problem (medians, up {max(2, args.calls // 2)} calls, others {args.calls}): "
          f"up {up_ms:.1f} ms, fast {fast_ms:.1f} ms, inprocess {in_ms:.2f} ms")
    print(f"RESULT hpwa_speedup={hpwa_speedup:.3f} naive_speedup={naive_speedup:.3f} cost_ratio={cost_ratio:.4f} "
          f"engine_overhead_ratio={up_ms / fast_ms:.2f} fast_call_ms={fast_ms:.2f} inprocess_call_ms={in_ms:.2f} "
          f"hpwa_task_ms={task_ms:.2f} hpwa_task_cpu_ms={task_cpu_ms:.2f} deep_speedup={deep_speedup:.3f} "
          f"deep_cost_ratio={deep_cost_ratio:.4f} hpwa_speedup_cpu={cpu_speedup:.3f} "
          f"deep_speedup_cpu={deep_cpu_speedup:.3f} engine_speedup={engine_speedup:.3f} engine={engine.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
