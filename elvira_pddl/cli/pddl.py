"""``elvira-pddl pddl ...``: plan PDDL problems over their scene graph, export pruned problems. Parsing only.

Exit codes as ``plan``: 0 solved, 1 unsolvable, 2 usage, 3 bad input, 4 timeout, 5 planner failure.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from elvira_pddl.cli.help import EPILOG, PDDL_EPILOG, PDDL_EXPORT_EPILOG
from elvira_pddl.cli.types import OUTPUT_FILE, OUTPUT_FOLDER, FiniteFloat

EXIT_CODES = {"solved": 0, "unsolvable": 1, "timeout": 4, "error": 5}

_files = [
    click.argument("domain_file", metavar="DOMAIN", type=click.Path()),
    click.argument("problem_file", metavar="PROBLEM", type=click.Path()),
    click.option("--mapping", "mapping_file", type=click.Path(),
                 help="Scene-graph mapping file (JSON); Taskography's is built in."),
]


def _with_files(f):  # type: ignore[no-untyped-def]
    for option in reversed(_files):
        f = option(f)
    return f


@click.group("pddl", epilog=EPILOG)
def pddl_group() -> None:
    """Plan typed STRIPS PDDL problems over their scene graph (Taskography built in)."""


@pddl_group.command("plan", epilog=PDDL_EPILOG)
@_with_files
@click.option("--method", type=click.Choice(["hpwa", "flat"]), default="hpwa", show_default=True,
              help="hpwa: plan over the scene graph's rooms and refine, grounding only what the plan touches; "
                   "flat: ground the whole problem and search it once.")
@click.option("--search", default="wastar", show_default=True,
              help="wastar (in process), greedy (in process), lama-first, optimal, or a Fast Downward search string "
                   "(no 'auto' portfolio here: that is the box domain's).")
@click.option("--timeout", default=300.0, show_default=True, type=FiniteFloat(0.01, 1.0e7),
              help="Seconds for the whole command (exit 4 when they run out).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (the keys of plan --json).")
@click.option("--out", "out_file", type=OUTPUT_FILE, help="Also write the plan to this file.")
def plan_command(domain_file: str, problem_file: str, mapping_file: str | None, method: str, search: str,
                 timeout: float, as_json: bool, out_file: str | None) -> None:
    """Plan PROBLEM of DOMAIN: one (action arg ...) a line, then a '; cost = N' line."""
    from elvira_pddl.cli.options import check_distinct_outputs
    from elvira_pddl.lifetime import seconds_since_command_start
    from elvira_pddl.pddl.planning import plan_files
    from elvira_pddl.planner.inprocess_engine import check_search

    check_search(search)
    check_distinct_outputs({"--out": out_file},
                           {"DOMAIN": domain_file, "PROBLEM": problem_file, "--mapping": mapping_file})
    left = max(1e-3, timeout - seconds_since_command_start())  # the limit is the whole command's
    result = plan_files(domain_file, problem_file, method, left, mapping_file, search)
    if result.solved and out_file:
        from elvira_pddl.fileio import write_text_atomic

        write_text_atomic(out_file, result.plan_text())
    if as_json:
        click.echo(json.dumps(result.to_json()))
    elif result.solved:
        click.echo(result.plan_text(), nl=False)
        click.echo(f"; {len(result.plan)} actions, planned in {result.planning_time_s:.3f} s "
                   f"({result.method})", err=True)
    code = EXIT_CODES[result.status.value]
    if code and not as_json:
        message = " ".join((result.message or "no plan").split())  # one line, whatever the planner said
        click.echo(f"elvira-pddl: {result.status.value}: {message}", err=True)
    sys.exit(code)


@pddl_group.command("export", epilog=PDDL_EXPORT_EPILOG)
@_with_files
@click.option("--prune", is_flag=True, help="Keep only what HPWA's plan and the goal need.")
@click.option("--timeout", default=300.0, show_default=True, type=FiniteFloat(0.01, 1.0e7),
              help="Seconds for the plan that --prune follows.")
@click.option("--out", "out_dir", required=True, type=OUTPUT_FOLDER,
              help="Folder for domain.pddl and problem.pddl (created if missing).")
def export_command(domain_file: str, problem_file: str, mapping_file: str | None, prune: bool, timeout: float,
                   out_dir: str) -> None:
    """Write DOMAIN and PROBLEM (pruned with --prune) to --out for any PDDL planner."""
    from elvira_pddl.cli.options import check_distinct_outputs
    from elvira_pddl.fileio import write_text_atomic
    from elvira_pddl.pddl.planning import load, pruned_problem
    from elvira_pddl.pddl.writer import problem_text

    out = Path(out_dir)
    check_distinct_outputs({"--out's domain.pddl": out / "domain.pddl", "--out's problem.pddl": out / "problem.pddl"},
                           {"DOMAIN": domain_file, "PROBLEM": problem_file, "--mapping": mapping_file})
    loaded = load(domain_file, problem_file, mapping_file)
    problem = pruned_problem(loaded, timeout)[0] if prune else loaded.problem
    write_text_atomic(out / "domain.pddl", Path(domain_file).read_text(encoding="utf-8"))
    write_text_atomic(out / "problem.pddl", problem_text(problem, loaded.domain))
    click.echo(f"wrote {out / 'domain.pddl'} and {out / 'problem.pddl'} ({len(problem.objects)} of "
               f"{len(loaded.problem.objects)} objects, {len(problem.init)} of {len(loaded.problem.init)} facts)")


__all__ = ["pddl_group"]
