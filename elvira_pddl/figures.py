"""What every figure of the project shares: matplotlib off-screen, PNG/SVG/PDF by the suffix, atomic writes,
legends outside the data, and series that stay visible when they coincide.

matplotlib is imported inside the functions, so importing this module costs nothing.

* ``figure_format(path)``: the file format its suffix asks for (``BadInput`` for any other suffix);
* ``save_figure(fig, path)``: write a Figure atomically in that format and close it;
* ``coincident_groups(series)``: which series are equal (within a relative tolerance) at every point;
* ``coincidence_note(series)``: a note naming them, and the pairs equal at most points;
* ``overlapping`` and ``marker_style``: staggered marker positions, so lines drawn on top of each other each
  show their own markers;
* ``legend_outside(ax)``: the legend to the right of the axes, never over the data.
"""

from __future__ import annotations

import io
import math
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from elvira_pddl.errors import UsageError
from elvira_pddl.fileio import write_bytes_atomic

#: suffix -> matplotlib format name
FIGURE_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
#: relative difference under which two values count as equal
COINCIDE_RTOL = 1e-4
#: fraction of an axis's span under which two lines are drawn on top of each other
OVERLAP_OF_SPAN = 0.005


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


def _same(a: Sequence[float], b: Sequence[float], rtol: float, atol: float = 0.0) -> bool:
    return len(a) == len(b) and all(_close(x, y, rtol, atol) for x, y in zip(a, b))


def coincident_groups(series: Mapping[str, Sequence[float]], rtol: float = COINCIDE_RTOL,
                      atol: float = 0.0) -> list[list[str]]:
    """Groups (of two or more labels, in the order given) of series equal within ``rtol`` (or ``atol``) at every
    point."""
    groups: list[list[str]] = []
    for label, values in series.items():
        for group in groups:
            if _same(series[group[0]], values, rtol, atol):
                group.append(label)
                break
        else:
            groups.append([label])
    return [g for g in groups if len(g) > 1]


def marker_offsets(index: int, count: int, points: int, marks: int = 12) -> tuple[int, int]:
    """``markevery`` for series ``index`` of ``count`` that lie on top of each other: about ``marks`` markers
    each, at different points for each series."""
    count = max(1, count)
    step = max(count, points // marks)
    return (min(max(points - 1, 0), index * step // count), step)


def overlapping(series: Mapping[str, Sequence[float]], rtol: float = COINCIDE_RTOL, atol: float = 0.0,
                at_least: float = 0.5) -> list[str]:
    """The labels of the series equal to another one at ``at_least`` of the points or more."""
    found = {x for a, b, f in coincidence_fractions(series, rtol, atol) if f >= at_least for x in (a, b)}
    return [label for label in series if label in found]


def marker_style(label: str, crowded: list[str], points: int, marks: int = 12) -> tuple[int, int]:
    """``markevery`` for a series: staggered among the ``crowded`` (overlapping) ones, else regular."""
    if label in crowded:
        return marker_offsets(crowded.index(label), len(crowded), points, marks)
    return (0, max(1, points // marks))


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


def _close(x: float, y: float, rtol: float, atol: float = 0.0) -> bool:
    if not (math.isfinite(x) and math.isfinite(y)):
        return x == y
    return abs(x - y) <= max(atol, rtol * max(abs(x), abs(y), 1e-12))


def coincidence_fractions(series: Mapping[str, Sequence[float]], rtol: float = COINCIDE_RTOL,
                          atol: float = 0.0) -> list[tuple[str, str, float]]:
    """For every pair of series (in the order given), the fraction of points where the two are equal."""
    labels = list(series)
    result = []
    for i, a in enumerate(labels):
        for b in labels[i + 1:]:
            pairs = list(zip(series[a], series[b]))
            if pairs:
                result.append((a, b, sum(_close(x, y, rtol, atol) for x, y in pairs) / len(pairs)))
    return result


def overlap_tolerance(limits: tuple[float, float]) -> float:
    """The distance under which two lines on an axis with ``limits`` are drawn on top of each other."""
    return OVERLAP_OF_SPAN * abs(limits[1] - limits[0])


def coincidence_note(series: Mapping[str, Sequence[float]], points: str = "points",
                     rtol: float = COINCIDE_RTOL, atol: float = 0.0, at_least: float = 0.5, width: int = 44) -> str:
    """A note (wrapped to ``width``) naming the series drawn on top of each other (equal within ``rtol``, or
    closer than ``atol``): those that are at every point, and the pairs that are at ``at_least`` of the points or
    more ('' when none are)."""
    groups = coincident_groups(series, rtol, atol)
    parts = [" = ".join(g) + f": at every one of the {points}" for g in groups]
    grouped = [set(g) for g in groups]
    for a, b, fraction in coincidence_fractions(series, rtol, atol):
        if at_least <= fraction < 1 and not any({a, b} <= g for g in grouped):
            parts.append(f"{a} = {b}: at {100 * fraction:.0f}% of the {points}")
    if not parts:
        return ""
    head = (f"Drawn on top of each other (less than {100 * OVERLAP_OF_SPAN:g}% of the axis apart):" if atol
            else f"Drawn on top of each other where equal (within {100 * rtol:g}%):")
    return "\n".join(textwrap.fill(text, width, subsequent_indent="  ") for text in (head, *parts))
