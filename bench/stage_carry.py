"""HPWA's ``whole`` refinement with and without the portfolio stage carried down the levels, side by side.

For every task of a history (weighted by its frequency, as eq. 11's planning part weighs it) and every baseline
hierarchy of the world, plans the task with ``plan_hpwa(..., carry_stage=True)`` and ``carry_stage=False`` in
alternating order, ``--rounds`` times, on the default search (``auto``) of ``--engine``. Prints, per hierarchy,
the weighted planning CPU time of both (medians over the rounds, after one unmeasured plan of the task) and their ratio, and counts the tasks whose plan
cost differs. Every plan is checked on the full problem (the simulator; unified-planning's validator with
``--validate``). The last line is the ``RESULT`` line (bench/RESULTS.md):

    python bench/stage_carry.py --world campus-s5.json --history h5.jsonl

``cpu_ratio_H`` is carried / not carried for hierarchy H; ``best_before`` and ``best_after`` name the cheapest
hierarchy without and with the carry.
"""

from __future__ import annotations

import argparse
import statistics

from elvira_pddl.hierarchy.baselines import baseline_hierarchy, baseline_names
from elvira_pddl.history import read_history, task_frequencies
from elvira_pddl.hpwa.refine import plan_hpwa
from elvira_pddl.planner.registry import DEFAULT_ENGINE
from elvira_pddl.plans.records import Refinement
from elvira_pddl.searches import make_engine
from elvira_pddl.world import load_world

MODES = (False, True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--world", required=True)
    ap.add_argument("--history", required=True)
    ap.add_argument("--engine", default=DEFAULT_ENGINE)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--hierarchies", default="rooms,site,groups",
                    help="comma-separated baseline names (those the world has are kept)")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--validate", action="store_true", help="also unified-planning's validator, first round")
    ap.add_argument("--seed", type=int, default=1, help="seed of the baselines that take one")
    args = ap.parse_args()

    world = load_world(args.world)
    frequencies = task_frequencies(read_history(args.history).records)
    engine = make_engine(args.engine)
    names = [n for n in args.hierarchies.split(",") if n in baseline_names(world)]
    print(f"{len(frequencies)} tasks, hierarchies {', '.join(names)}, engine {args.engine}, {args.rounds} rounds")
    ratios: dict[str, float] = {}
    totals: dict[tuple[str, bool], float] = {}
    changed = compared = 0
    for name in names:
        hierarchy = baseline_hierarchy(world, name, args.seed)
        for goal, frequency in frequencies.items():
            cpu: dict[bool, list[float]] = {mode: [] for mode in MODES}
            costs: dict[bool, float | None] = {}
            plan_hpwa(world, goal, hierarchy, engine, args.timeout, refinement=Refinement.WHOLE, validate=False)
            for r in range(args.rounds):  # after a warm-up plan (memos filled), so neither mode pays for them
                for mode in MODES if r % 2 == 0 else MODES[::-1]:
                    plan = plan_hpwa(world, goal, hierarchy, engine, args.timeout, refinement=Refinement.WHOLE,
                                     validate=args.validate and r == 0, carry_stage=mode)
                    if not plan.solved:
                        raise SystemExit(f"{name}: a task was not solved ({plan.message})")
                    cpu[mode].append(plan.cpu_s)
                    costs[mode] = plan.cost
            for mode in MODES:
                totals[(name, mode)] = totals.get((name, mode), 0.0) + frequency * statistics.median(cpu[mode])
            compared += 1
            changed += int(abs((costs[True] or 0.0) - (costs[False] or 0.0)) > 1e-6)
        before, after = totals[(name, False)], totals[(name, True)]
        ratios[name] = after / before
        print(f"  {name:8s} not carried {before * 1000:8.2f} ms   carried {after * 1000:8.2f} ms   "
              f"ratio {ratios[name]:.3f}")
    best_before = min(names, key=lambda n: totals[(n, False)])
    best_after = min(names, key=lambda n: totals[(n, True)])
    print(f"plan cost changed on {changed} of {compared} (hierarchy, task) pairs")
    print("RESULT " + " ".join(f"cpu_ratio_{n}={ratios[n]:.3f}" for n in names)
          + f" cost_changes={changed} pairs={compared} best_before={best_before} best_after={best_after}")


if __name__ == "__main__":
    main()
