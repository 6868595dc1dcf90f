"""Figures in the style of the paper's Figs. 10a and 11b, from the per-step rows (PNG, written atomically).

* ``plot_cost``: the global cost (eq. 11's denominator, seconds) of the repaired GA's best and mean, the
  restarted GA's best and the rooms hierarchy over time, with an arrow where each task is first commanded;
* ``plot_cost_per_place``: cost per place normalised to 100 at the first step,
  ``f(t) = cost(t) / places(t) * 100 / (cost(0) / places(0))``, for the three, with the places on a second axis.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp)
    tmp.replace(path)


def plot_cost(rows: list[dict[str, Any]], first_command: dict[str, float], path: Path) -> None:
    """Fig. 10a: cost over time, arrows at the first command of each task."""
    plt = _pyplot()
    hours = [r["t_h"] for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4.5), dpi=110)
    ax.plot(hours, [r["best_cost"] for r in rows], color="tab:blue", lw=2, label="ELVIRA (repaired GA) best")
    ax.plot(hours, [r["mean_cost"] for r in rows], color="tab:blue", lw=0.8, alpha=0.5,
            label="repaired GA population mean")
    ax.plot(hours, [r["restart_best_cost"] for r in rows], color="tab:red", lw=1.2,
            label="GA restarted at every world change")
    ax.plot(hours, [r["rooms_cost"] for r in rows], color="tab:green", ls="--", lw=1.2, label="fixed rooms hierarchy")
    costs = [r["best_cost"] for r in rows]
    low, high = min(costs), max(costs)
    rise = 0.12 * (high - low or high or 1.0)
    for name, t in sorted(first_command.items(), key=lambda kv: kv[1]):
        h = t / 3600.0
        y = costs[min(range(len(rows)), key=lambda k: abs(rows[k]["t_h"] - h))]
        ax.annotate(name.split("-")[0], xy=(h, y), xytext=(h, y + rise), ha="center", fontsize=8,
                    arrowprops={"arrowstyle": "->", "color": "black"})
    ax.set_ylim(top=high + 2 * rise)
    ax.set_xlabel("time [h]")
    ax.set_ylabel("cost: sum of freq * (p + h)  [s]")
    ax.set_title("global cost of the robot's tasks (cf. paper Fig. 10a)")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def plot_cost_per_place(rows: list[dict[str, Any]], path: Path) -> None:
    """Fig. 11b: cost per place normalised to 100 at the first step, and the number of places."""
    plt = _pyplot()
    hours = [r["t_h"] for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4.5), dpi=110)
    series = (("cost_per_place", "ELVIRA (repaired GA)", "tab:blue", "-"),
              ("restart_cost_per_place", "GA restarted at every world change", "tab:red", "-"),
              ("rooms_cost_per_place", "fixed rooms hierarchy", "tab:green", "--"))
    for column, label, colour, style in series:
        base = rows[0][column]
        ax.plot(hours, [100.0 * r[column] / base for r in rows], color=colour, ls=style, lw=1.5, label=label)
    ax.set_xlabel("time [h]")
    ax.set_ylabel("cost per place (first step = 100)")
    ax.set_title("cost per anchored place (cf. paper Fig. 11b)")
    other = ax.twinx()
    other.plot(hours, [r["places"] for r in rows], color="grey", lw=1, alpha=0.6, label="places")
    other.set_ylabel("places")
    lines = ax.get_legend_handles_labels()
    extra = other.get_legend_handles_labels()
    ax.legend(lines[0] + extra[0], lines[1] + extra[1], fontsize=8, loc="upper right")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
