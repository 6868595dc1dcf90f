"""Results of a life-long run: one CSV row per optimizer step, the summary metrics and Figs. 10-11.

Cost per place is ``best_cost / places``. The recovery count of a variant at a world change (a step whose
``world_changed`` is 1) is how many optimizer steps, that step included, it takes until its cost per place is
again at most its value at the step before the change; when the next change (or the end) comes first, the
number of steps until then is counted (a lower bound, which can only bring the two variants' means closer).
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from pathlib import Path
from typing import Any

from elvira_pddl.fileio import write_text_atomic
from elvira_pddl.hierarchy.ga.records import Evaluation, GenerationRecord
from elvira_pddl.world import World

COLUMNS = (
    "step", "t_s", "t_h", "places", "rooms", "boxes", "connections", "world_version", "tasks", "world_changed",
    "restarted", "best_cost", "mean_cost", "cost_per_place", "best_planning_s", "best_execution_s", "best_levels",
    "new_evaluations", "restart_best_cost", "restart_mean_cost", "restart_cost_per_place",
    "restart_new_evaluations", "rooms_cost", "rooms_cost_per_place",
)


def step_row(step: int, t: float, scene: World, world_version: int, tasks: int, world_changed: bool,
             restarted: bool, repaired: GenerationRecord, restart: GenerationRecord, rooms: Evaluation,
             best_levels: list[int]) -> dict[str, Any]:
    """The CSV row of one optimizer step."""
    places = len(scene.places)
    return {
        "step": step, "t_s": t, "t_h": t / 3600.0, "places": places, "rooms": len(scene.rooms()),
        "boxes": len(scene.boxes), "connections": len(scene.connections), "world_version": world_version,
        "tasks": tasks, "world_changed": int(world_changed), "restarted": int(restarted),
        "best_cost": repaired.best_cost, "mean_cost": repaired.mean_cost,
        "cost_per_place": repaired.best_cost / places,
        "best_planning_s": repaired.best_planning_s, "best_execution_s": repaired.best_execution_s,
        "best_levels": "/".join(map(str, best_levels)), "new_evaluations": repaired.new_evaluations,
        "restart_best_cost": restart.best_cost, "restart_mean_cost": restart.mean_cost,
        "restart_cost_per_place": restart.best_cost / places,
        "restart_new_evaluations": restart.new_evaluations,
        "rooms_cost": rooms.cost, "rooms_cost_per_place": rooms.cost / places,
    }


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    """Write the rows (atomically) with a header line."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_cell(row[c]) for c in COLUMNS])
    write_text_atomic(path, buffer.getvalue())


def recovery_steps(rows: list[dict[str, Any]], column: str) -> list[int]:
    """Per world change, the steps the ``column`` cost per place needs to regain its pre-change value."""
    changes = [k for k, row in enumerate(rows) if row["world_changed"] and k > 0]
    counts = []
    for i, k in enumerate(changes):
        end = changes[i + 1] if i + 1 < len(changes) else len(rows)
        before = rows[k - 1][column]
        window = [rows[j][column] for j in range(k, end)]
        counts.append(next((n for n, v in enumerate(window, 1) if v <= before), len(window)))
    return counts


def summarize(rows: list[dict[str, Any]], wall_s: float) -> dict[str, Any]:
    """The RESULT metrics: drop of cost per place, growth of places, repaired/restart recovery ratio, wall."""
    first, last = rows[0], rows[-1]
    repaired = recovery_steps(rows, "cost_per_place")
    restart = recovery_steps(rows, "restart_cost_per_place")
    mean_rep = statistics.fmean(repaired) if repaired else math.nan
    mean_res = statistics.fmean(restart) if restart else math.nan
    return {
        "steps": len(rows),
        "cost_per_place_drop": 1.0 - last["cost_per_place"] / first["cost_per_place"],
        "places_growth": last["places"] / first["places"],
        "repaired_vs_restart_steps": mean_rep / mean_res if restart and mean_res > 0 else math.nan,
        "repaired_recovery_mean": mean_rep,
        "restart_recovery_mean": mean_res,
        "world_changes": len(repaired),
        "restart_cost_per_place_drop": 1.0 - last["restart_cost_per_place"] / first["restart_cost_per_place"],
        "rooms_cost_per_place_drop": 1.0 - last["rooms_cost_per_place"] / first["rooms_cost_per_place"],
        "final_best_cost": last["best_cost"], "final_restart_best_cost": last["restart_best_cost"],
        "final_rooms_cost": last["rooms_cost"],
        "wall_s": wall_s,
    }


def result_line(summary: dict[str, Any]) -> str:
    """``RESULT cost_per_place_drop=... places_growth=... repaired_vs_restart_steps=... wall_s=...``."""
    return (f"RESULT cost_per_place_drop={summary['cost_per_place_drop']:.4f} "
            f"places_growth={summary['places_growth']:.4f} "
            f"repaired_vs_restart_steps={summary['repaired_vs_restart_steps']:.4f} "
            f"wall_s={summary['wall_s']:.1f}")
