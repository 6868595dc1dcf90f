"""What every figure of the project shares: matplotlib off-screen, PNG/SVG/PDF by the suffix, atomic writes,
legends outside the data, and series that stay visible when they coincide.

matplotlib is imported inside the functions, so importing this module costs nothing.

* ``figure_format(path)``: the file format its suffix asks for (``BadInput`` for any other suffix);
* ``save_figure(fig, path)``: write a Figure atomically in that format and close it;
* ``coincident_groups(series)``: which series are equal (within a relative tolerance) at every point;
* ``marker_offsets``: staggered marker positions, so coinciding lines each show their own markers;
* ``legend_outside(ax)``: the legend to the right of the axes, never over the data.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from elvira_pddl.errors import UsageError
from elvira_pddl.fileio import write_bytes_atomic

#: suffix -> matplotlib format name
FIGURE_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
#: relative difference under which two series count as the same line on a plot
COINCIDE_RTOL = 1e-4


def figure_format(path: str | Path) -> str:
    """The format ``path``'s suffix names (png, svg or pdf); ``BadInput`` for any other suffix."""
    suffix = Path(path).suffix.lower()
    if suffix not in FIGURE_FORMATS:
        raise UsageError(f"{path}: a figure file must end in {', '.join(FIGURE_FORMATS)} (got {suffix or 'no suffix'!r})")
    return FIGURE_FORMATS[suffix]


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the off-screen Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path, dpi: int = 110) -> None:
    """Write ``fig`` to ``path`` (format from the suffix, written atomically) and close it."""
    fmt = figure_format(path)
    buffer = io.BytesIO()
    metadata = {"Software": None} if fmt == "png" else {"Date": None} if fmt == "svg" else {}
    try:
        fig.savefig(buffer, format=fmt, dpi=dpi, bbox_inches="tight", metadata=metadata)
    finally:
        pyplot().close(fig)
    write_bytes_atomic(path, buffer.getvalue())


def finite(values: Sequence[float]) -> list[float]:
    """The finite values of a sequence (infinite costs mark failed evaluations)."""
    return [v for v in values if v is not None and math.isfinite(v)]


def _same(a: Sequence[float], b: Sequence[float], rtol: float) -> bool:
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if not (math.isfinite(x) and math.isfinite(y)):
            if x != y:
                return False
        elif abs(x - y) > rtol * max(abs(x), abs(y), 1e-12):
            return False
    return True


def coincident_groups(series: Mapping[str, Sequence[float]], rtol: float = COINCIDE_RTOL) -> list[list[str]]:
    """Groups (of two or more labels, in the order given) of series equal within ``rtol`` at every point."""
    groups: list[list[str]] = []
    for label, values in series.items():
        for group in groups:
            if _same(series[group[0]], values, rtol):
                group.append(label)
                break
        else:
            groups.append([label])
    return [g for g in groups if len(g) > 1]


def marker_offsets(index: int, count: int, points: int, marks: int = 12) -> tuple[int, int]:
    """``markevery`` for series ``index`` of ``count``: about ``marks`` markers, staggered between series."""
    count = max(1, count)
    step = max(count, points // marks)
    return (min(max(points - 1, 0), index * step // count), step)


def padded_limits(values: Sequence[float], fraction: float = 0.08, floor: float | None = None) -> tuple[float, float]:
    """Axis limits holding every finite value with a margin; a flat series gets a margin of its own size."""
    data = finite(values)
    if not data:
        return (0.0, 1.0)
    low, high = min(data), max(data)
    span = high - low
    margin = fraction * span if span > 0 else max(abs(high) * 0.02, 1e-9)
    low, high = low - margin, high + margin
    if floor is not None:
        low = max(low, floor)
    return low, high


def plain_axis(axis: Any) -> None:
    """Tick labels as plain numbers: no offset, no scientific notation."""
    from matplotlib.ticker import ScalarFormatter

    formatter = ScalarFormatter(useOffset=False, useMathText=False)
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)


def integer_axis(axis: Any) -> None:
    """Ticks on whole numbers only (generations, steps)."""
    from matplotlib.ticker import MaxNLocator

    axis.set_major_locator(MaxNLocator(integer=True))


def legend_outside(ax: Any, handles: list[Any] | None = None, labels: list[str] | None = None,
                   title: str | None = None, fontsize: float = 8) -> Any:
    """A legend to the right of ``ax`` (outside the data area)."""
    if handles is None or labels is None:
        handles, labels = ax.get_legend_handles_labels()
    return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                     fontsize=fontsize, title=title, title_fontsize=fontsize, frameon=False)


def coincidence_note(groups: list[list[str]]) -> str:
    """A note saying which series coincide ('' when none do)."""
    if not groups:
        return ""
    return "; ".join(" = ".join(g) for g in groups) + " (identical: drawn on top of each other)"
