"""The ``optimize --plot`` figure: the GA's best and mean cost per generation against the baselines.

Top panel: the cost (eq. 11's denominator, seconds) of the GA's best and of its population mean per generation,
and the baselines' costs as horizontal lines. When the cost has an execution part, a second panel shows the
planning part ``p`` alone (the part a hierarchy changes: the execution estimate is nearly the same for every
hierarchy, so the totals often coincide). Generations are numbered from 1, as the progress lines count them;
axes are linear; series that coincide are named in a note, and each keeps its own staggered markers.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from elvira_pddl.figures import (
    coincidence_note,
    finite,
    integer_axis,
    legend_outside,
    marker_style,
    overlap_tolerance,
    overlapping,
    padded_limits,
    plain_axis,
    pyplot,
    save_figure,
)
from elvira_pddl.optimize.run import OptimizeResult

#: colour and marker of each baseline
BASELINE_STYLE = {"flat": ("tab:red", "s"), "rooms": ("tab:green", "^"), "groups": ("tab:purple", "v"),
                  "site": ("tab:brown", "P"), "community": ("tab:orange", "D")}
GA_BEST = "GA best"
GA_MEAN = "GA population mean"


def _panel(ax: Any, gens: list[int], series: dict[str, list[float]], styles: dict[str, dict[str, Any]],
           ylabel: str) -> str:
    """Draw ``series`` (label -> one value per generation) on ``ax``; the coincidence note."""
    limits = padded_limits([v for values in series.values() for v in values], floor=0.0)
    near = overlap_tolerance(limits)
    crowded = overlapping(series, atol=near)
    for label, values in series.items():
        ax.plot(gens, values, label=label, markevery=marker_style(label, crowded, len(gens)), **styles[label])
    ax.set_ylim(*limits)
    ax.set_ylabel(ylabel)
    plain_axis(ax.yaxis)
    ax.grid(True, alpha=0.3)
    return coincidence_note(series, "generations", atol=near)


def optimize_figure(result: OptimizeResult, world_name: str = "", cost_kind: str = "time") -> Any:
    """The matplotlib Figure of ``result`` (see the module docstring)."""
    plt = pyplot()
    records = result.records
    gens = [r.generation + 1 for r in records]
    with_execution = any(r.best_execution_s for r in records) or any(e.execution_s for e in result.baselines.values())
    rows = 2 if with_execution else 1
    fig, axes = plt.subplots(rows, 1, figsize=(9, 3.4 * rows + 0.6), dpi=110, sharex=True, squeeze=False)
    top = axes[0][0]

    def baseline_style(name: str) -> dict[str, Any]:
        colour, marker = BASELINE_STYLE.get(name, ("grey", "o"))
        return {"color": colour, "ls": ":", "lw": 1.4, "marker": marker, "ms": 5, "mfc": "none", "zorder": 2}

    total = {GA_BEST: [r.best_cost for r in records], GA_MEAN: [r.mean_cost for r in records]}
    styles: dict[str, dict[str, Any]] = {
        GA_BEST: {"color": "tab:blue", "lw": 2.2, "marker": "o", "ms": 5, "zorder": 4},
        GA_MEAN: {"color": "tab:blue", "lw": 1.0, "ls": "--", "alpha": 0.6, "marker": ".", "zorder": 3},
    }
    for name, ev in result.baselines.items():
        total[f"{name} baseline"] = [ev.cost] * len(gens)
        styles[f"{name} baseline"] = baseline_style(name)
    notes = [_panel(top, gens, {k: v for k, v in total.items() if finite(v)}, styles,
                    "cost  Σ freq·(p + h)  [s]")]
    top.set_title("cost of the tasks per hierarchy: the GA's best and mean against the baselines", fontsize=10)
    legend_outside(top)
    if with_execution:
        bottom = axes[1][0]
        planning = {GA_BEST: [r.best_planning_s for r in records]}
        for name, ev in result.baselines.items():
            planning[f"{name} baseline"] = [ev.planning_s] * len(gens)
        notes.append(_panel(bottom, gens, {k: v for k, v in planning.items() if finite(v)}, styles,
                            "planning part  Σ freq·p  [s]"))
        bottom.set_title("its planning part p (what the hierarchy changes most)", fontsize=10)
        legend_outside(bottom)
    last = axes[-1][0]
    last.set_xlabel("generation")
    integer_axis(last.xaxis)
    last.set_xlim(0.5, max(gens, default=1) + 0.5)
    for ax, note in zip((a[0] for a in axes), notes):
        if note:
            ax.text(1.02, 0.0, note, transform=ax.transAxes, fontsize=7, va="bottom", ha="left",
                    color="dimgrey")
    where = f" of {world_name}" if world_name else ""
    fig.suptitle(f"Hierarchy optimization{where} ({len(gens)} generations, cost: {cost_kind})", fontsize=11)
    fig.tight_layout()
    return fig


def plot_costs(result: OptimizeResult, path: str | Path, world_name: str = "", cost_kind: str = "time") -> None:
    """Write ``optimize_figure`` to ``path`` (PNG, SVG or PDF by the suffix), atomically."""
    save_figure(optimize_figure(result, world_name, cost_kind), path)
