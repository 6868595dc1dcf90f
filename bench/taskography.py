"""Taskography: elvira-pddl HPWA against Fast Downward lama-first on the raw and on the SCRUB problems.

Per problem, side by side in one run and in rotating order, three whole processes (Python start-up, reading,
translating or grounding, search): ``elvira-pddl pddl plan --json`` (HPWA), Fast Downward's driver
``fast-downward.py --alias lama-first`` on the raw problem, and the same on the SCRUB version of the problem
(folder ``<DIR>scrub``) where one exists. Time is the CPU time of the process and of everything it waited for
(user + system, from ``wait4``; wall time is printed beside it), memory the peak resident set of the process
tree. Fast Downward gets ``--overall-time-limit`` (CPU seconds); every process is killed at 10x the limit of
wall time (``--kill-factor``). Our plans are then validated on the ORIGINAL problem with unified-planning's validator.

    python bench/taskography.py ../shared/taskography/taskographyv2tiny10 ../shared/taskography/taskographyv2medium10 --timeout 30

The last line is ``RESULT problems=N solved_pct=... mean_s=... median_s=... scrub_mean_s=... raw_mean_s=...
speedup_vs_scrub=... length_ratio_vs_scrub=...``: our solved share, mean and median CPU seconds, Fast
Downward's mean on SCRUB and raw problems (an unsolved problem counts as the time limit), SCRUB mean / our mean on
the problems with a SCRUB version, and the mean per-problem ratio of our plan length to lama-first's on SCRUB.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

from elvira_pddl.planner.downward import downward_binary


@dataclass
class Run:
    """One whole process: solved, plan length, CPU and wall seconds, peak memory (MB)."""

    solved: bool
    length: int | None
    cpu_s: float
    wall_s: float
    rss_mb: float
    plan: list[list[str]] = field(default_factory=list)


#: process groups of the runs in progress: killed when the bench is interrupted (they are not in its group)
_LIVE: set[int] = set()


def _stop(signum: int, _frame: object) -> None:
    """Ctrl-C or SIGTERM: kill the runs in progress (their own process groups) and exit at once."""
    for pgid in list(_LIVE):
        try:
            os.killpg(pgid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    print(f"stopped by signal {signum}; rows written so far are kept", file=sys.stderr, flush=True)
    os._exit(128 + signum)


def _run(cmd: list[str], cwd: Path, kill_after: float) -> tuple[int | None, str, float, float, float]:
    """(exit code or None if killed, stdout, CPU s, wall s, peak RSS MB) of one process tree."""
    out_path = cwd / "stdout.txt"
    with open(out_path, "w") as out:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.DEVNULL, process_group=0)
        fd = os.pidfd_open(proc.pid)
        import select

        poller = select.poll()
        poller.register(fd, select.POLLIN)
        _LIVE.add(proc.pid)
        try:
            killed = not poller.poll(int(kill_after * 1000))
        finally:
            os.close(fd)
        if killed:
            os.killpg(proc.pid, signal.SIGKILL)
        _, status, usage = os.wait4(proc.pid, 0)
        _LIVE.discard(proc.pid)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
    return (None if killed else proc.returncode, out_path.read_text(), usage.ru_utime + usage.ru_stime, wall,
            usage.ru_maxrss / 1024.0)


#: wall seconds per second of time limit after which a process is killed (Fast Downward's own limit is CPU time)
KILL_FACTOR = 10.0


def ours(cli: str, domain: Path, problem: Path, timeout: float, kill_factor: float = KILL_FACTOR) -> Run:
    with tempfile.TemporaryDirectory(prefix="tg-ours-") as tmp:
        code, out, cpu, wall, rss = _run([cli, "pddl", "plan", str(domain), str(problem), "--json", "--timeout",
                                          str(timeout)], Path(tmp), kill_factor * timeout)
    if code not in (0, 1, 4, 5) or not out.strip():
        return Run(False, None, cpu, wall, rss)
    data = json.loads(out)
    solved = data["status"] == "solved"
    return Run(solved, len(data["plan"]) if solved else None, cpu, wall, rss, data["plan"])


def fast_downward(driver: str, domain: Path, problem: Path, timeout: float, kill_factor: float = KILL_FACTOR) -> Run:
    with tempfile.TemporaryDirectory(prefix="tg-fd-") as tmp:
        plan_file = Path(tmp) / "plan"
        cmd = [sys.executable, driver, "--overall-time-limit", f"{int(timeout)}s", "--plan-file", str(plan_file),
               "--alias", "lama-first", str(domain), str(problem)]
        code, _, cpu, wall, rss = _run(cmd, Path(tmp), kill_factor * timeout)
        plan = [line.strip()[1:-1].split() for line in plan_file.read_text().splitlines()
                if line.startswith("(")] if plan_file.exists() else []
    solved = code == 0 and bool(plan)
    return Run(solved, len(plan) if solved else None, cpu, wall, rss, plan)


def _problems(folder: Path, selection: set[int] | None) -> list[Path]:
    found = [p for p in folder.glob("problem*.pddl") if re.fullmatch(r"problem\d+\.pddl", p.name)]
    found.sort(key=lambda p: int(p.stem[7:]))
    return [p for p in found if selection is None or int(p.stem[7:]) in selection]


def _median(runs: list[Run]) -> Run:
    """The run of median CPU time (solved only if every round solved it)."""
    ordered = sorted(runs, key=lambda r: r.cpu_s)
    mid = ordered[(len(ordered) - 1) // 2]
    if not all(r.solved for r in runs):
        return next(r for r in runs if not r.solved)
    return mid


def _mean(values: list[float]) -> float:
    return statistics.fmean(values) if values else math.nan


def _cli() -> str:
    found = Path(sys.executable).parent / "elvira-pddl"
    return str(found) if found.exists() else (shutil.which("elvira-pddl") or "elvira-pddl")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+", type=Path, metavar="DIR")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--rounds", type=int, default=3, help="rounds of our planner (median per problem)")
    ap.add_argument("--fd-rounds", type=int, default=1, help="rounds of Fast Downward (it takes seconds)")
    ap.add_argument("--problems", help="problem numbers, e.g. 0-9,12")
    ap.add_argument("--skip-raw", action="store_true", help="no Fast Downward on the raw problems")
    ap.add_argument("--skip-scrub", action="store_true", help="no Fast Downward on the SCRUB problems")
    ap.add_argument("--no-validate", action="store_true")
    ap.add_argument("--kill-factor", type=float, default=KILL_FACTOR, help="wall-time kill, times --timeout")
    ap.add_argument("--rows-out", type=Path, help="append each problem's measurements here (JSON lines)")
    ap.add_argument("--from-rows", type=Path, nargs="+", help="summarize saved rows instead of measuring")
    ap.add_argument("--jobs", type=int, default=1,
                    help="problems measured at once (CPU times stay comparable; wall times grow with the load)")
    args = ap.parse_args()
    selection: set[int] | None = None
    if args.problems:
        selection = set()
        for part in args.problems.split(","):
            lo, _, hi = part.partition("-")
            selection.update(range(int(lo), int(hi or lo) + 1))
    driver = str(Path(downward_binary()).parents[3] / "fast-downward.py")
    cli = _cli()
    tasks = []
    for folder in (d.resolve() for d in args.dirs):
        for k, problem in enumerate(_problems(folder, selection)):
            tasks.append((folder, k, problem))

    def measure(task: tuple[Path, int, Path]) -> dict:
        folder, k, problem = task
        domain = folder / "domain.pddl"
        scrub = folder.parent / f"{folder.name}scrub"
        scrub_problem = scrub / problem.name if (scrub / problem.name).exists() else None
        jobs: dict[str, tuple[int, Callable[[], Run]]] = {
            "ours": (args.rounds, partial(ours, cli, domain, problem, args.timeout, args.kill_factor))}
        if not args.skip_raw:
            jobs["raw"] = (args.fd_rounds, partial(fast_downward, driver, domain, problem, args.timeout, args.kill_factor))
        if scrub_problem is not None and not args.skip_scrub:
            jobs["scrub"] = (args.fd_rounds, partial(fast_downward, driver, scrub / "domain.pddl", scrub_problem,
                                                     args.timeout, args.kill_factor))
        names = list(jobs)
        runs: dict[str, list[Run]] = {n: [] for n in names}
        for r in range(max(n for n, _ in jobs.values())):
            order = names[(r + k) % len(names):] + names[:(r + k) % len(names)]  # rotating order
            for name in order:
                rounds, job = jobs[name]
                if r < rounds:
                    runs[name].append(job())
        row: dict = {"dir": folder.name, "problem": problem.name, "domain": domain, "path": problem}
        row.update({n: _median(rs) for n, rs in runs.items()})
        cells = [f"{n} {'ok' if row[n].solved else '--'} {row[n].cpu_s:6.2f}s cpu {row[n].wall_s:6.2f}s wall "
                 f"len {row[n].length or '-':>4} {row[n].rss_mb:5.0f}MB" for n in names]
        print(f"{folder.name:24} {problem.name:14} " + " | ".join(cells), flush=True)
        if args.rows_out:
            with lock, open(args.rows_out, "a") as out:
                out.write(json.dumps(_to_json(row)) + "\n")
        return row

    lock = threading.Lock()
    if args.from_rows:
        rows = [_from_json(json.loads(line)) for path in args.from_rows for line in path.read_text().splitlines()
                if line.strip()]
    else:
        for signum in (signal.SIGINT, signal.SIGTERM):  # the runs' process trees go with the bench
            signal.signal(signum, _stop)
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            rows = list(pool.map(measure, tasks))
    invalid = 0
    if not args.no_validate:
        from elvira_pddl.domains.semantics import InvalidPlan
        from elvira_pddl.pddl.validate import validate_pddl_plan

        for row in rows:
            if row["ours"].solved:
                try:
                    validate_pddl_plan(row["domain"], row["path"], row["ours"].plan)
                except InvalidPlan as exc:
                    invalid += 1
                    row["ours"].solved = False
                    print(f"INVALID {row['dir']}/{row['problem']}: {exc}")
        print(f"validated {sum(r['ours'].solved for r in rows)} plans on the original problems with "
              f"unified-planning: {invalid} invalid")
    for folder in sorted({r["dir"] for r in rows}) + ["all"]:
        subset = [r for r in rows if folder in ("all", r["dir"])]
        _summary(folder, subset, args.timeout)
    mine = [r["ours"] for r in rows]
    scrubbed = [r for r in rows if "scrub" in r]
    both = [r for r in scrubbed if r["ours"].solved and r["scrub"].solved]
    our_cpu = [r.cpu_s for r in mine]
    scrub_mean = _mean([min(r["scrub"].cpu_s, args.timeout) if r["scrub"].solved else args.timeout for r in scrubbed])
    raw = [r["raw"] for r in rows if "raw" in r]
    raw_mean = _mean([min(r.cpu_s, args.timeout) if r.solved else args.timeout for r in raw])
    ours_on_scrubbed = _mean([r["ours"].cpu_s for r in scrubbed])
    print(f"RESULT problems={len(rows)} solved_pct={100 * sum(r.solved for r in mine) / max(1, len(rows)):.1f} "
          f"mean_s={_mean(our_cpu):.3f} median_s={statistics.median(our_cpu) if our_cpu else math.nan:.3f} "
          f"scrub_mean_s={scrub_mean:.3f} raw_mean_s={raw_mean:.3f} "
          f"speedup_vs_scrub={scrub_mean / ours_on_scrubbed if scrubbed else math.nan:.2f} "
          f"length_ratio_vs_scrub={_mean([r['ours'].length / r['scrub'].length for r in both]):.3f}")
    return 0 if invalid == 0 else 1


def _to_json(row: dict) -> dict:
    return {k: (str(v) if isinstance(v, Path) else v.__dict__ if isinstance(v, Run) else v) for k, v in row.items()}


def _from_json(data: dict) -> dict:
    row = dict(data)
    row["domain"], row["path"] = Path(data["domain"]), Path(data["path"])
    for name in ("ours", "raw", "scrub"):
        if name in data:
            row[name] = Run(**data[name])
    return row


def _summary(name: str, rows: list[dict], timeout: float) -> None:
    for planner in ("ours", "scrub", "raw"):
        runs = [r[planner] for r in rows if planner in r]
        if not runs:
            continue
        solved = [r for r in runs if r.solved]
        cpu = [r.cpu_s if r.solved else timeout for r in runs]
        wall = [r.wall_s if r.solved else timeout for r in runs]
        print(f"SUMMARY {name:24} {planner:6} problems {len(runs):3} solved {100 * len(solved) / len(runs):5.1f}% "
              f"cpu mean {_mean(cpu):6.3f}s median {statistics.median(cpu):6.3f}s | wall mean {_mean(wall):6.3f}s "
              f"median {statistics.median(wall):6.3f}s | length mean {_mean([r.length or 0 for r in solved]):6.1f} "
              f"| peak {max(r.rss_mb for r in runs):5.0f} MB")
    both = [r for r in rows if "scrub" in r and r["ours"].solved and r["scrub"].solved]
    if both:
        print(f"SUMMARY {name:24} length ours/scrub mean {_mean([r['ours'].length / r['scrub'].length for r in both]):.3f}"
              f" max {max(r['ours'].length / r['scrub'].length for r in both):.3f} over {len(both)} problems")


if __name__ == "__main__":
    sys.exit(main())
