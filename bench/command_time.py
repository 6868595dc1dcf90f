"""Whole-process time of the README's first example (`elvira-pddl plan problems/elvira-end.json --tasks
problems/elvira-end-tasks.json --task t4-stack-b12-on-b7`), measured with `/usr/bin/time -f "%e %U %S"`.

Every run is a fresh process; the figures are medians of wall time and of CPU time (user + system) over the
runs, with the load average before and after (wall time means something only on a quiet machine; CPU time
less so under load, but it is the steadier figure). With ``--against DIR`` the same command runs alternately
from another source tree (e.g. an older checkout: its ``elvira_pddl`` is put first on ``PYTHONPATH``), side
by side. The bytecode cache is used as the environment says: with ``PYTHONDONTWRITEBYTECODE=1`` and no
``__pycache__`` in the tree, every run compiles the package's modules again (``--warm`` first runs the
command once per tree with bytecode writing allowed, so that the timed runs read compiled modules).

Prints a RESULT line: ``command_s`` and ``command_cpu_s`` (medians; target: ``command_s`` at most 0.3 on a quiet
machine), ``against_s`` and ``against_cpu_s`` (``nan`` without ``--against``), ``networkx``/``numpy``: whether
the command's process imports them (``-X importtime``), ``load_before``/``load_after``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["plan", "problems/elvira-end.json", "--tasks", "problems/elvira-end-tasks.json", "--task",
           "t4-stack-b12-on-b7"]
TIME = "/usr/bin/time"


def _env(tree: Path | None, warm: bool) -> dict[str, str]:
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(tree), *filter(None, [env.get("PYTHONPATH")])])
    if warm:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def one_run(exe: str, tree: Path | None, warm: bool) -> tuple[float, float]:
    """Wall and CPU (user + system) seconds of one run of the command, as ``/usr/bin/time`` reports them."""
    run = subprocess.run([TIME, "-f", "%e %U %S", exe, *COMMAND], cwd=tree or ROOT, env=_env(tree, warm),
                         capture_output=True, text=True, check=False)
    if run.returncode != 0:
        raise SystemExit(f"the command failed (exit {run.returncode}): {run.stderr.strip().splitlines()[-3:]}")
    wall, user, system = (float(x) for x in run.stderr.strip().splitlines()[-1].split())
    return wall, user + system


def imported(exe: str, tree: Path | None, warm: bool) -> set[str]:
    """The top-level packages the command's process imports (from ``python -X importtime``)."""
    python = str(Path(exe).with_name("python"))
    run = subprocess.run([python, "-X", "importtime", "-m", "elvira_pddl.cli", *COMMAND], cwd=tree or ROOT,
                         env=_env(tree, warm), capture_output=True, text=True, check=False)
    return {line.rsplit("|", 1)[1].strip().split(".")[0] for line in run.stderr.splitlines()
            if line.startswith("import time:") and "|" in line}


def load() -> float:
    return os.getloadavg()[0]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--against", type=Path, help="another source tree to time alternately (its elvira_pddl)")
    ap.add_argument("--warm", action="store_true", help="allow bytecode caching and warm it up first")
    args = ap.parse_args()
    exe = str(Path(sys.executable).with_name("elvira-pddl"))
    trees: list[Path | None] = [None] + ([args.against.resolve()] if args.against else [])
    if args.warm:
        for tree in trees:
            one_run(exe, tree, True)
    before = load()
    times: dict[Path | None, list[tuple[float, float]]] = {tree: [] for tree in trees}
    for i in range(args.runs):
        for tree in trees if i % 2 == 0 else trees[::-1]:
            times[tree].append(one_run(exe, tree, args.warm))
    after = load()
    medians = {tree: (statistics.median(w for w, _ in ts), statistics.median(c for _, c in ts))
               for tree, ts in times.items()}
    mods = imported(exe, None, args.warm)
    for tree, (wall, cpu) in medians.items():
        print(f"{tree or ROOT}: wall median {wall:.3f} s (runs {', '.join(f'{w:.2f}' for w, _ in times[tree])}), "
              f"CPU median {cpu:.3f} s")
    against = medians.get(trees[-1]) if args.against else (math.nan, math.nan)
    assert against is not None
    wall, cpu = medians[None]
    print(f"RESULT command_s={wall:.3f} command_cpu_s={cpu:.3f} against_s={against[0]:.3f} "
          f"against_cpu_s={against[1]:.3f} networkx={'networkx' in mods} numpy={'numpy' in mods} "
          f"bytecode={'warm' if args.warm else 'as-env'} load_before={before:.2f} load_after={after:.2f} "
          f"runs={args.runs}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
