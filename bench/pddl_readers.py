"""PDDL readers on Taskography problems: ours, the ``pddl`` package, tarski, unified-planning, pyperplan.

Per reader: the import's CPU time (once, in a fresh process) and the median CPU time of reading the domain and
one problem, over ``--problems`` problems of each folder (each reader in its own process, in turn).

    python bench/pddl_readers.py ../shared/taskography/taskographyv2tiny10 ../shared/taskography/taskographyv2medium10

The last line is ``RESULT ours_ms=... pddl_ms=... tarski_ms=... up_ms=... pyperplan_ms=...`` (median per
problem; ``nan`` where a reader fails on these files).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
from pathlib import Path

READERS = {
    "ours": ("from elvira_pddl.pddl.reader import read_domain, read_problem",
             "read_problem(P, read_domain(D))"),
    "pddl": ("from pddl import parse_domain, parse_problem", "parse_domain(D); parse_problem(P)"),
    "tarski": ("from tarski.io import PDDLReader",
               "r = PDDLReader(raise_on_error=True); r.parse_domain(D); r.parse_instance(P)"),
    "up": ("from unified_planning.io import PDDLReader", "PDDLReader().parse_problem(D, P)"),
    "pyperplan": ("from pyperplan.pddl.parser import Parser",
                  "pa = Parser(D, P); pa.parse_problem(pa.parse_domain())"),
}

_CHILD = """
import json, sys, time
t0 = time.process_time()
{imp}
t1 = time.process_time()
times = []
for D, P in json.loads(sys.argv[1]):
    a = time.process_time()
    try:
        {call}
    except Exception as exc:
        print(json.dumps({{"error": type(exc).__name__ + ": " + str(exc)[:120]}}))
        sys.exit(0)
    times.append(time.process_time() - a)
print(json.dumps({{"import_s": t1 - t0, "times": times}}))
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--problems", type=int, default=5, help="problems per folder")
    args = ap.parse_args()
    pairs = [(str(d / "domain.pddl"), str(d / f"problem{i}.pddl")) for d in args.dirs for i in range(args.problems)]
    medians: dict[str, float] = {}
    for name, (imp, call) in READERS.items():
        code = _CHILD.format(imp=imp, call=call)
        out = subprocess.run([sys.executable, "-c", code, json.dumps(pairs)], capture_output=True, text=True,
                             check=False, timeout=3600)
        try:
            data = json.loads(out.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            data = {"error": (out.stderr.strip().splitlines() or ["no output"])[-1][:120]}
        if "error" in data:
            medians[name] = math.nan
            print(f"{name:10} fails: {data['error']}")
            continue
        medians[name] = statistics.median(data["times"]) * 1000
        print(f"{name:10} import {data['import_s'] * 1000:8.1f} ms  read median {medians[name]:9.2f} ms  "
              f"max {max(data['times']) * 1000:9.2f} ms  ({len(data['times'])} problems)")
    print("RESULT " + " ".join(f"{n}_ms={v:.2f}" for n, v in medians.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
