"""Plan improvement (``domains.improve.improve_plan``) on the same inputs, one checkout against another, side by side.

``capture`` plans task sets with HPWA and the ``auto`` portfolio in this checkout (the GA's setting: ``whole``
refinement, rooms and groups) and pickles the input of every ``improve_plan`` call (the problem, the plan and
whether to reorder): the greedy stages' plans and HPWA's level-0 plans, one-box and multi-box. ``time`` loads
them, improves each ``--repeat`` times, and writes each call's result and its median CPU time as JSON. ``compare``
runs ``time`` on both checkouts (``--old``: the root of the other one, put first on ``PYTHONPATH``; the new side
is this file's checkout) in alternating order for ``--rounds`` rounds, checks that both give the same plan on
every call, and prints the CPU time per call on both sides and their ratio, ending with a ``RESULT`` line.

    python bench/improve_sides.py capture --out calls.pkl --campus campus-s.json --unseen W.json
    python bench/improve_sides.py compare --old /path/to/old/checkout --calls calls.pkl --rounds 5
"""

from __future__ import annotations

import argparse
import json
import pickle
import statistics
import sys
import tempfile
import time
from pathlib import Path

from checkouts import NEW_ROOT, alternating, run_on


def capture(args: argparse.Namespace) -> int:
    import numpy as np

    from elvira_pddl import searches
    from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy
    from elvira_pddl.methods import plan_task
    from elvira_pddl.plans.records import PlanMethod, Refinement
    from elvira_pddl.taskgen import random_tasks
    from elvira_pddl.tasks import load_tasks
    from elvira_pddl.world import load_world

    calls: list[tuple[object, list, bool]] = []
    improve = searches.improve_plan

    def recording(problem, plan, reorder=True):  # type: ignore[no-untyped-def]
        calls.append((problem, list(plan), reorder))
        return improve(problem, plan, reorder)

    searches.improve_plan = recording  # type: ignore[assignment]
    end = NEW_ROOT / "problems/elvira-end.json"
    sets = [(end, NEW_ROOT / "problems/elvira-end-tasks.json", 0, 1), (end, None, 12, 5)]
    sets += [(Path(w), None, 10, 5) for w in (args.campus, args.unseen) if w]
    engine = searches.make_engine("inprocess", "auto")
    for world_path, tasks_path, count, boxes in sets:
        world = load_world(world_path)
        tasks = (load_tasks(tasks_path, world) if tasks_path
                 else random_tasks(world, count, np.random.default_rng(args.seed), max_boxes=boxes))
        for build in (rooms_hierarchy, groups_hierarchy):
            hierarchy = build(world)
            for task in tasks:
                plan_task(world, task.goal, engine, hierarchy, PlanMethod.HPWA, validate=False,
                          refinement=Refinement.WHOLE)
        print(f"{world_path.name}: {len(calls)} calls so far", file=sys.stderr)
    Path(args.out).write_bytes(pickle.dumps(calls))
    print(f"{len(calls)} improve_plan calls written to {args.out}")
    return 0


def time_calls(args: argparse.Namespace) -> int:
    import gc

    from elvira_pddl.domains.improve import improve_plan

    calls = pickle.loads(Path(args.calls).read_bytes())
    out = []
    for problem, plan, reorder in calls:
        gc.collect()
        cpu = []
        for _ in range(args.repeat):
            start = time.thread_time()
            result = improve_plan(problem, plan, reorder)
            cpu.append(time.thread_time() - start)
        out.append({"plan": [list(s) for s in result], "cpu_s": statistics.median(cpu)})
    Path(args.out).write_text(json.dumps(out))
    return 0


def compare(args: argparse.Namespace) -> int:
    old_root = Path(args.old).resolve()
    totals: dict[str, list[float]] = {"old": [], "new": []}
    results: dict[str, list[dict]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for side, root in alternating(old_root, args.rounds):
            result = run_on(root, __file__, ["time", "--calls", args.calls, "--repeat", str(args.repeat)],
                            Path(tmp) / f"{side}.json")
            results.setdefault(side, result)
            totals[side].append(sum(c["cpu_s"] for c in result) / len(result) * 1000)
    old, new = results["old"], results["new"]
    differing = sum(a["plan"] != b["plan"] for a, b in zip(old, new, strict=True))
    old_ms, new_ms = statistics.median(totals["old"]), statistics.median(totals["new"])
    print(f"{len(new)} calls, {differing} with different plans; CPU per call old {old_ms:.3f} ms, new {new_ms:.3f} ms"
          f" (rounds old {', '.join(f'{x:.3f}' for x in totals['old'])}; "
          f"new {', '.join(f'{x:.3f}' for x in totals['new'])})")
    print(f"RESULT calls={len(new)} differing={differing} old_call_ms={old_ms:.3f} new_call_ms={new_ms:.3f} "
          f"new_over_old={new_ms / old_ms:.3f}")
    return 1 if differing else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("capture", help="plan task sets, pickle every improve_plan input")
    c.add_argument("--out", required=True)
    c.add_argument("--campus", help="a campus world (world generate --campus ...): 10 random tasks of up to 5 boxes")
    c.add_argument("--unseen", help="another generated world: the same")
    c.add_argument("--seed", type=int, default=1)
    t = sub.add_parser("time", help="improve every captured input in this process, write JSON")
    t.add_argument("--calls", required=True)
    t.add_argument("--repeat", type=int, default=3)
    t.add_argument("--out", required=True)
    m = sub.add_parser("compare", help="both checkouts side by side on the same inputs")
    m.add_argument("--old", required=True, help="root of the other checkout (its C extensions built in place)")
    m.add_argument("--calls", required=True)
    m.add_argument("--rounds", type=int, default=5)
    m.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    return {"capture": capture, "time": time_calls, "compare": compare}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
