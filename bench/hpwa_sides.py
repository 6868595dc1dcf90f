"""HPWA's CPU time per task and its plans, one checkout against another, side by side in one run.

``run`` plans a task set once with HPWA in this process (each task planned once, as ``hpwa_vs_flat.py`` plans
it: the caches warm only from the tasks before it) and writes every task's status, plan, cost and CPU time
(``TaskPlan.cpu_time_s``, the figure ``hpwa_vs_flat.py`` sums) as JSON (a case may plan flat instead, or keep one
``SubproblemCache`` across its tasks as the GA's fitness does). ``compare`` runs ``run`` for each case
in child processes on two checkouts (``--old``: the root of another checkout, put first on ``PYTHONPATH``;
the new side is this file's checkout), alternating which side goes first, for ``--rounds`` rounds; it prints
each case's median CPU time per task on both sides and their ratio, checks that both sides' plans are identical
on every task (same actions, same costs, same statuses), and ends with a ``RESULT`` line.

Cases of the ``auto`` portfolio are timed only with ``--time-all`` (their CPU time is mostly greedy search and
plan improvement, not what the one-box cases measure); ``--campus W`` adds three cases of that kind on a campus
world (``world generate --campus``), where the GA's fitness spends its time.

    python bench/hpwa_sides.py compare --old /path/to/old/checkout --rounds 5 --unseen W.json
    python bench/hpwa_sides.py compare --old /path/to/old --plans-only --unseen W.json
    python bench/hpwa_sides.py compare --old /path/to/old --rounds 3 --time-all --campus campus-s.json \
        --case campus-multibox5-s1-auto --case campus-multibox5-s2-groups-auto --case campus-random20-s3-auto
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from checkouts import NEW_ROOT, alternating, run_on


@dataclass(frozen=True)
class Case:
    """One task set on one world, hierarchy, refinement and search."""

    name: str
    world: str
    tasks: str | None = None  # a task file, else random tasks
    random: int = 0
    seed: int = 1
    max_boxes: int = 1
    hierarchy: str = "rooms"
    refinement: str = "whole"
    search: str = "wastar"
    timed: bool = True
    method: str = "hpwa"
    cache: bool = False  # one SubproblemCache across the tasks, as the GA's fitness keeps one

    def args(self) -> list[str]:
        args = ["--world", self.world, "--hierarchy", self.hierarchy, "--refinement", self.refinement,
                "--search", self.search, "--method", self.method] + (["--cache"] if self.cache else [])
        if self.tasks:
            return args + ["--tasks", self.tasks]
        return args + ["--random", str(self.random), "--seed", str(self.seed), "--max-boxes", str(self.max_boxes)]


def cases(unseen: str | None, campus: str | None = None) -> list[Case]:
    end, xl = str(NEW_ROOT / "problems/elvira-end.json"), str(NEW_ROOT / "problems/elvira-xl.json")
    end_t, xl_t = str(NEW_ROOT / "problems/elvira-end-tasks.json"), str(NEW_ROOT / "problems/elvira-xl-tasks.json")
    result = [
        Case("end-shipped", end, end_t),
        Case("end-shipped-window", end, end_t, refinement="window"),
        Case("xl-shipped", xl, xl_t),
        Case("xl-shipped-window", xl, xl_t, refinement="window"),
        Case("end-random40-s1", end, random=40, seed=1),
        Case("xl-random40-s1", xl, random=40, seed=1),
        Case("xl-random40-s2-groups", xl, random=40, seed=2, hierarchy="groups"),
        Case("end-random40-s3-window", end, random=40, seed=3, refinement="window", timed=False),
        Case("end-multibox5-s1-auto", end, random=20, seed=1, max_boxes=5, search="auto", timed=False),
        Case("xl-multibox5-s2-window-auto", xl, random=12, seed=2, max_boxes=5, refinement="window",
             search="auto", timed=False),
        Case("end-shipped-auto", end, end_t, search="auto", timed=False),
        Case("xl-multibox5-s4-auto", xl, random=12, seed=4, max_boxes=5, search="auto", timed=False),
        Case("xl-shipped-groups", xl, xl_t, hierarchy="groups", timed=False),
        Case("end-random40-s2-flat", end, random=40, seed=2, method="flat", timed=False),
        Case("xl-random30-s3-cache-auto", xl, random=30, seed=3, search="auto", cache=True, timed=False),
    ]
    if unseen:
        result += [
            Case("unseen-random40-s1", unseen, random=40, seed=1),
            Case("unseen-random40-s5-window", unseen, random=40, seed=5, refinement="window"),
            Case("unseen-multibox5-s6-groups-auto", unseen, random=12, seed=6, max_boxes=5, hierarchy="groups",
                 search="auto",
                 timed=False),
        ]
    if campus:
        result += [
            Case("campus-multibox5-s1-auto", campus, random=10, seed=1, max_boxes=5, search="auto", timed=False),
            Case("campus-multibox5-s2-groups-auto", campus, random=10, seed=2, max_boxes=5, hierarchy="groups",
                 search="auto", timed=False),
            Case("campus-random20-s3-auto", campus, random=20, seed=3, search="auto", timed=False),
        ]
    return result


def run(args: argparse.Namespace) -> int:
    import gc

    import numpy as np

    from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy
    from elvira_pddl.hpwa.cache import SubproblemCache
    from elvira_pddl.methods import plan_task
    from elvira_pddl.searches import make_engine
    from elvira_pddl.taskgen import random_tasks
    from elvira_pddl.tasks import load_tasks
    from elvira_pddl.world import load_world

    world = load_world(args.world)
    tasks = (load_tasks(args.tasks, world) if args.tasks
             else random_tasks(world, args.random, np.random.default_rng(args.seed), max_boxes=args.max_boxes))
    hierarchy = (rooms_hierarchy if args.hierarchy == "rooms" else groups_hierarchy)(world)
    engine = make_engine("inprocess", args.search)
    cache = SubproblemCache() if args.cache else None
    out = []
    for task in tasks:
        gc.collect()
        r = plan_task(world, task.goal, engine, hierarchy, args.method, validate=False, refinement=args.refinement,
                      cache=cache)
        out.append({"task": task.name, "status": r.status.value, "plan": [list(s) for s in r.plan], "cost": r.cost,
                    "cpu_s": r.cpu_time_s, "calls": r.calls})
    Path(args.out).write_text(json.dumps(out))
    return 0


def _differences(old: list[dict], new: list[dict]) -> list[str]:
    if len(old) != len(new):
        return [f"{len(old)} tasks against {len(new)}"]
    return [f"{a['task']}: {a['status']} {a['cost']} {len(a['plan'])} steps against {b['status']} {b['cost']} "
            f"{len(b['plan'])} steps" for a, b in zip(old, new)
            if (a["status"], a["plan"], a["cost"]) != (b["status"], b["plan"], b["cost"])]


def compare(args: argparse.Namespace) -> int:
    old_root = Path(args.old).resolve()
    chosen = [c for c in cases(args.unseen, args.campus) if not args.case or c.name in args.case]
    differing, checked, tasks = 0, 0, 0
    ratios: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in chosen:
            timed = (case.timed or args.time_all) and not args.plans_only
            rounds = args.rounds if timed else 1
            cpu: dict[str, list[float]] = {"old": [], "new": []}
            plans: dict[str, list[dict]] = {}
            for side, root in alternating(old_root, rounds):
                result = run_on(root, __file__, ["run", *case.args()], Path(tmp) / f"{side}.json")
                plans.setdefault(side, result)
                cpu[side].append(sum(t["cpu_s"] for t in result) / len(result) * 1000)
            diffs = _differences(plans["old"], plans["new"])
            checked += 1
            tasks += len(plans["new"])
            differing += bool(diffs)
            old_ms, new_ms = statistics.median(cpu["old"]), statistics.median(cpu["new"])
            line = f"{case.name:28} {len(plans['new']):3d} tasks  plans {'identical' if not diffs else 'DIFFER'}"
            if timed:
                ratios[case.name] = new_ms / old_ms
                # the fastest round of each side as well: load on this shared machine only ever adds time
                fastest = min(cpu["new"]) / min(cpu["old"])
                line += (f"  cpu/task old {old_ms:6.3f} ms  new {new_ms:6.3f} ms  new/old {new_ms / old_ms:5.3f}"
                         f" (fastest rounds {fastest:5.3f})"
                         f"  (rounds old {', '.join(f'{x:.3f}' for x in cpu['old'])}; "
                         f"new {', '.join(f'{x:.3f}' for x in cpu['new'])})")
            print(line, flush=True)
            for d in diffs[:5]:
                print(f"    {d}")
    timed = " ".join(f"{name}={ratio:.3f}" for name, ratio in ratios.items())
    print(f"RESULT cases={checked} tasks={tasks} differing_cases={differing} {timed}")
    return 1 if differing else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="plan one task set in this process, write JSON")
    r.add_argument("--world", required=True)
    r.add_argument("--tasks")
    r.add_argument("--random", type=int, default=0)
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--max-boxes", type=int, default=1)
    r.add_argument("--hierarchy", choices=["rooms", "groups"], default="rooms")
    r.add_argument("--refinement", choices=["whole", "window"], default="whole")
    r.add_argument("--search", default="wastar")
    r.add_argument("--method", choices=["hpwa", "flat"], default="hpwa")
    r.add_argument("--cache", action="store_true")
    r.add_argument("--out", required=True)
    c = sub.add_parser("compare", help="both checkouts side by side")
    c.add_argument("--old", required=True, help="root of the other checkout (its C extension built in place)")
    c.add_argument("--rounds", type=int, default=5)
    c.add_argument("--unseen", help="a generated world file (elvira-pddl world generate ...)")
    c.add_argument("--case", action="append", help="only these cases (by name)")
    c.add_argument("--plans-only", action="store_true", help="check the plans, one round, no timing")
    c.add_argument("--time-all", action="store_true", help="time the auto portfolio's cases too")
    c.add_argument("--campus", help="a campus world file: three auto cases on it (world generate --campus ...)")
    args = ap.parse_args()
    return run(args) if args.command == "run" else compare(args)


if __name__ == "__main__":
    sys.exit(main())
