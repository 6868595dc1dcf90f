"""Where the in-process engine's size threshold lies: its CPU time per call against Fast Downward's on box-domain
problems of growing size (random connected maps of 10 to 20,000 places, 2 to 6 boxes, a stacking goal).

The in-process engine runs twice: as the default (its weighted A* raced against a blind uniform-cost search,
``planner.native``) and with ``exact=True`` (Fast Downward's search alone, the same plans and expanded states as
Fast Downward), so that ``fd/in`` is the cost of a call's work in each (building the task, Fast Downward's process
start and reading of the task, the search per state) and ``race`` the default's CPU time over the exact one's
(what the race costs, or saves when the blind search ends first with an optimal plan). Every call starts from
empty SAS+ caches (the work of a first call); rounds rotate the order. The in-process engine runs without its
size threshold here.

    python bench/engine_sizes.py [--rounds 3] [--seed 5] [--sizes 10x2,100x4,...]
"""

from __future__ import annotations

import argparse
import statistics
import sys

import numpy as np
from fixtures import timed_call

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.planner.base import Engine
from elvira_pddl.planner.fast_engine import FastEngine
from elvira_pddl.planner.inprocess_engine import InProcessEngine

SIZES = "10x2,30x2,100x2,300x2,1000x2,3000x2,10000x2,20000x2,10x4,30x4,100x4,300x4,1000x4,30x6,100x6,300x6"


def random_problem(places: int, boxes: int, rng: np.random.Generator) -> PlanningProblem:
    """A random connected map (a random tree and a shortcut per five places), boxes on the floor in distinct
    places; goal: b0 on b1, b2 (if any) at a random place, the robot at a random place."""
    locs = tuple(f"p{i}" for i in range(places))
    edges = [(locs[int(rng.integers(0, i))], locs[i], int(rng.integers(50, 400))) for i in range(1, places)]
    pairs = {frozenset(e[:2]) for e in edges}
    for _ in range(places // 5):
        a, b = (locs[int(x)] for x in rng.choice(places, 2, replace=False))
        if frozenset((a, b)) not in pairs:
            pairs.add(frozenset((a, b)))
            edges.append((a, b, int(rng.integers(200, 800))))
    names = tuple(f"b{i}" for i in range(boxes))
    spots = rng.choice(places, boxes, replace=False)
    goal: list[tuple[str, ...]] = [("on", names[0], names[1])] if boxes >= 2 else []
    if boxes >= 3:
        goal.append(("box-at", names[2], locs[int(rng.integers(places))]))
    goal.append(("robot-at", locs[int(rng.integers(places))]))
    return PlanningProblem(f"sizes-{places}x{boxes}", locs, tuple(edges), names, locs[0],
                           tuple((b, locs[int(s)]) for b, s in zip(names, spots)), (), tuple(goal))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--sizes", default=SIZES, help="comma-separated PLACESxBOXES")
    ap.add_argument("--timeout", type=float, default=120.0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    engines: dict[str, Engine] = {"in": InProcessEngine(max_actions=10**9),
                                  "exact": InProcessEngine(max_actions=10**9, exact=True), "fd": FastEngine()}
    print(f"{'places':>6} {'boxes':>5} {'actions':>7} {'expanded':>8} {'in_cpu_ms':>10} {'exact_ms':>10} "
          f"{'fd_cpu_ms':>10} {'fd/in':>6} {'race':>5} plan")
    rows = []
    for size in args.sizes.split(","):
        places, boxes = (int(x) for x in size.split("x"))
        problem = random_problem(places, boxes, rng)
        cpu: dict[str, list[float]] = {key: [] for key in engines}
        results = {}
        keys = list(engines)
        for r in range(args.rounds):
            for key in keys[r % len(keys):] + keys[:r % len(keys)]:
                results[key], _, ms = timed_call(engines[key], problem, args.timeout, cold=True)
                cpu[key].append(ms)
        mine, exact, ref = results["in"], results["exact"], results["fd"]
        in_ms, exact_ms, fd_ms = (statistics.median(cpu[k]) for k in ("in", "exact", "fd"))
        same = exact.status is ref.status and exact.plan == ref.plan
        optimal = bool(mine.stats.get("optimal"))
        cost_ratio = (mine.planner_cost / ref.planner_cost if mine.planner_cost is not None and ref.planner_cost
                      else 1.0)
        plan = "optimal" if optimal else ("same" if mine.plan == ref.plan else "other")
        rows.append((problem.ground_action_count(), fd_ms / in_ms, same, in_ms / exact_ms, optimal, cost_ratio))
        print(f"{places:6d} {boxes:5d} {rows[-1][0]:7d} {int(mine.stats.get('expanded', 0)):8d} {in_ms:10.2f} "
              f"{exact_ms:10.2f} {fd_ms:10.2f} {fd_ms / in_ms:6.2f} {in_ms / exact_ms:5.2f} {plan} "
              f"({mine.status.value}, cost ratio {cost_ratio:.4f})", flush=True)
    ratios = [r[1] for r in rows]
    race = [r[3] for r in rows]
    print(f"RESULT largest_actions={max(r[0] for r in rows)} min_ratio={min(ratios):.2f} "
          f"median_ratio={statistics.median(ratios):.2f} same_plans={sum(r[2] for r in rows)}/{len(rows)} "
          f"race_median={statistics.median(race):.2f} race_max={max(race):.2f} "
          f"optimal_plans={sum(r[4] for r in rows)} cost_ratio_max={max(r[5] for r in rows):.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
