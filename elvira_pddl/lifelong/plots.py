"""Figures in the style of the paper's Figs. 10a and 11b, from the per-step rows (PNG or SVG by the suffix).

* ``cost_figure`` (Fig. 10a): the global cost (eq. 11's denominator, seconds) of the repaired GA's best and
  population mean, the restarted GA's best and the fixed rooms hierarchy over time; a downward arrow ``tN``
  where task N is first commanded (keyed beside the legend), a thin vertical line at every world change.
* ``cost_per_place_figure`` (Fig. 11b): the absolute cost per place (seconds per place) of the three variants,
  with a right-hand scale in percent of ONE common reference, the rooms hierarchy's cost per place at the first
  step (so the curves stay comparable: each curve's own first step is a single noisy measurement); and, below,
  the number of anchored places.

Series that coincide (equal within ``figures.COINCIDE_RTOL`` at every step, as under eq. 11 where the execution
estimate is the same for every hierarchy) keep their own staggered markers and are named in a note.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from elvira_pddl.figures import (
    coincidence_note,
    legend_outside,
    marker_style,
    overlap_tolerance,
    overlapping,
    padded_limits,
    plain_axis,
    pyplot,
    save_figure,
)

REPAIRED = "ELVIRA: repaired GA, best"
MEAN = "repaired GA, population mean"
RESTARTED = "GA restarted at every world change, best"
ROOMS = "fixed rooms hierarchy"
#: label -> line style, for the three compared variants (the mean is styled apart)
STYLES: dict[str, dict[str, Any]] = {
    REPAIRED: {"color": "tab:blue", "lw": 2.0, "marker": "o", "ms": 4.5, "zorder": 4},
    RESTARTED: {"color": "tab:red", "lw": 1.3, "marker": "s", "ms": 4.5, "mfc": "none", "zorder": 3},
    ROOMS: {"color": "tab:green", "lw": 1.3, "ls": "--", "marker": "^", "ms": 5, "mfc": "none", "zorder": 3},
    MEAN: {"color": "tab:blue", "lw": 0.8, "alpha": 0.45, "zorder": 2},
}
CHANGE_STYLE = {"color": "0.6", "lw": 0.6, "ls": "-", "alpha": 0.6, "zorder": 1}


def task_labels(names: list[str]) -> dict[str, str]:
    """Short labels for task names: the part before the first '-' when that is unique, else T1, T2, ..."""
    short = {name: name.split("-")[0] for name in names}
    if len(set(short.values())) == len(short) and all(short.values()):
        return short
    return {name: f"T{k}" for k, name in enumerate(names, 1)}


def _series(ax: Any, hours: list[float], series: dict[str, list[float]], limits: tuple[float, float]) -> str:
    """Draw the series; the note on the ones drawn on top of each other (on an axis with ``limits``)."""
    compared = {label: values for label, values in series.items() if label != MEAN}
    near = overlap_tolerance(limits)
    crowded = overlapping(compared, atol=near)
    for label, values in series.items():
        style = dict(STYLES[label])
        if "marker" in style:
            style["markevery"] = marker_style(label, crowded, len(hours))
        ax.plot(hours, values, label=label, **style)
    return coincidence_note(compared, "steps", atol=near)


def _world_changes(ax: Any, rows: list[dict[str, Any]], label: bool) -> None:
    changes = [r["t_h"] for k, r in enumerate(rows) if r["world_changed"] and k > 0]
    for n, h in enumerate(changes):
        ax.axvline(h, label="world change (anchoring)" if label and n == 0 else None, **CHANGE_STYLE)


def _time_axis(ax: Any, rows: list[dict[str, Any]]) -> None:
    last = max((r["t_h"] for r in rows), default=1.0)
    last = last if last > 0 else 1.0
    ax.set_xlim(-0.01 * last, last * 1.02)
    ax.set_xlabel("time [h]")
    ax.grid(True, alpha=0.3)


def _note(ax: Any, text: str, y: float) -> None:
    """Text to the right of ``ax``, below the legend, its top at ``y`` (axes fraction)."""
    if text:
        ax.text(1.02, y, text, transform=ax.transAxes, fontsize=7, va="top", ha="left", color="dimgrey")


def cost_figure(rows: list[dict[str, Any]], first_command: dict[str, float]) -> Any:
    """Fig. 10a as a matplotlib Figure (see the module docstring)."""
    plt = pyplot()
    hours = [r["t_h"] for r in rows]
    series = {REPAIRED: [r["best_cost"] for r in rows], MEAN: [r["mean_cost"] for r in rows],
              RESTARTED: [r["restart_best_cost"] for r in rows], ROOMS: [r["rooms_cost"] for r in rows]}
    fig, ax = plt.subplots(figsize=(10, 4.8), dpi=110)
    _world_changes(ax, rows, label=True)
    low, high = padded_limits([v for values in series.values() for v in values], floor=0.0)
    note = _series(ax, hours, series, (low, high))
    band = high + 0.10 * (high - low)
    ax.set_ylim(low, high + 0.22 * (high - low))
    ordered = sorted(first_command.items(), key=lambda kv: kv[1])
    labels = task_labels([name for name, _ in ordered])
    best = series[REPAIRED]
    for k, (name, t) in enumerate(ordered):
        h = t / 3600.0
        y = best[min(range(len(rows)), key=lambda i: abs(hours[i] - h))] if rows else low
        ax.annotate(labels[name], xy=(h, y), xytext=(h, band + (0.06 * (high - low) if k % 2 else 0.0)),
                    ha="center", va="bottom", fontsize=8,
                    arrowprops={"arrowstyle": "->", "color": "black", "lw": 0.8})
    ax.set_ylabel("cost  Σ freq·(p + h)  [s]")
    plain_axis(ax.yaxis)
    _time_axis(ax, rows)
    ax.set_title("Global cost of the robot's tasks: repaired GA vs restarted GA vs fixed rooms (cf. paper Fig. 10a)",
                 fontsize=10)
    handles, names = ax.get_legend_handles_labels()
    legend_outside(ax, handles, names)
    key = ("arrows: first command of a task\n" + "\n".join(f"{labels[n]} = {n}" for n, _ in ordered)
           if ordered else "")
    _note(ax, "\n\n".join(part for part in (key, note) if part), y=0.45)
    fig.tight_layout()
    return fig


def cost_per_place_figure(rows: list[dict[str, Any]]) -> Any:
    """Fig. 11b as a matplotlib Figure (see the module docstring)."""
    plt = pyplot()
    hours = [r["t_h"] for r in rows]
    series = {REPAIRED: [r["cost_per_place"] for r in rows], RESTARTED: [r["restart_cost_per_place"] for r in rows],
              ROOMS: [r["rooms_cost_per_place"] for r in rows]}
    reference = rows[0]["rooms_cost_per_place"] if rows and rows[0]["rooms_cost_per_place"] > 0 else 1.0
    fig, (ax, places) = plt.subplots(2, 1, figsize=(10, 6.4), dpi=110, sharex=True,
                                     gridspec_kw={"height_ratios": [2.2, 1]})
    _world_changes(ax, rows, label=True)
    limits = padded_limits([v for values in series.values() for v in values], floor=0.0)
    note = _series(ax, hours, series, limits)
    ax.set_ylim(*limits)
    ax.set_ylabel("cost per place  [s / place]")
    plain_axis(ax.yaxis)
    percent = ax.secondary_yaxis("right", functions=(lambda v: 100.0 * v / reference,
                                                     lambda p: p * reference / 100.0))
    percent.set_ylabel("% of the rooms hierarchy at the first step", fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title("Cost per anchored place: repaired GA vs restarted GA vs fixed rooms (cf. paper Fig. 11b)",
                 fontsize=10)
    legend = legend_outside(ax)
    legend.set_bbox_to_anchor((1.12, 1.0))
    ax.text(1.12, 0.74, f"100% = {reference:.4g} s per place\n(the rooms hierarchy, first step)" +
            (f"\n\n{note}" if note else ""), transform=ax.transAxes, fontsize=7, va="top", ha="left",
            color="dimgrey")
    _world_changes(places, rows, label=False)
    places.step(hours, [r["places"] for r in rows], where="post", color="0.3", lw=1.4, label="anchored places")
    places.set_ylabel("places")
    places.set_ylim(0, max((r["places"] for r in rows), default=1) * 1.1)
    _time_axis(places, rows)
    legend_outside(places)
    fig.tight_layout()
    return fig


def plot_cost(rows: list[dict[str, Any]], first_command: dict[str, float], path: Path) -> None:
    """Write Fig. 10a (``cost_figure``) to ``path``, atomically."""
    save_figure(cost_figure(rows, first_command), path)


def plot_cost_per_place(rows: list[dict[str, Any]], path: Path) -> None:
    """Write Fig. 11b (``cost_per_place_figure``) to ``path``, atomically."""
    save_figure(cost_per_place_figure(rows), path)
