"""Two runs of ``bench/segmentation.py --json`` side by side: the ablation tables of docs/anchoring.md.

Usage: python bench/segmentation_diff.py BEFORE.json AFTER.json [--all]

Prints the means (precision / recall, plain maps and over the variants) of both runs and their difference,
then one line per variant (mean over the maps), one per map (its mean over the variants) and one per map and
variant whose precision or recall moved by more than 0.05 points (``--all``: every one), each with
``before -> after (delta)``. Both files must score the same maps and variants (the same folder, with or
without ``--furnished`` and ``--robustness``); the last line is
``RESULT maps=<n> variants=<k> delta_precision=<plain> delta_recall=<plain> delta_robust_precision=<variants>
delta_robust_recall=<variants>``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from elvira_pddl.errors import BadInput, ElviraError
from elvira_pddl.fileio import read_json

Scores = dict[str, dict[str, float]]
#: changes smaller than this (points) are not listed per map and variant without ``--all``
_MOVED = 0.05


def load_run(path: Path) -> tuple[Scores, dict[str, Scores]]:
    """(per map, per variant and map) scores of one ``--json`` file."""
    data: Any = read_json(path)
    if not isinstance(data, dict) or not isinstance(data.get("maps"), dict) or not isinstance(
            data.get("variants"), dict):
        raise BadInput(f"{path}: not a bench/segmentation.py --json file (no maps and variants)")
    return data["maps"], data["variants"]


def mean_pair(scores: list[dict[str, float]]) -> tuple[float, float]:
    """Mean precision and recall of ``scores`` (0, 0 when empty)."""
    if not scores:
        return 0.0, 0.0
    return (sum(s["precision"] for s in scores) / len(scores), sum(s["recall"] for s in scores) / len(scores))


def side_by_side(label: str, before: tuple[float, float], after: tuple[float, float]) -> str:
    """``label  b.p / b.r -> a.p / a.r  (+dp / +dr)``."""
    return (f"{label:36s} {before[0]:5.1f} / {before[1]:5.1f} -> {after[0]:5.1f} / {after[1]:5.1f}  "
            f"({after[0] - before[0]:+.2f} / {after[1] - before[1]:+.2f})")


def compare(a: Path, b: Path, every: bool = False) -> list[str]:
    """The lines of the comparison of runs ``a`` (before) and ``b`` (after)."""
    maps_a, variants_a = load_run(a)
    maps_b, variants_b = load_run(b)
    if set(maps_a) != set(maps_b) or set(variants_a) != set(variants_b) or any(
            set(variants_a[v]) != set(variants_b[v]) for v in variants_a):
        raise BadInput(f"{a} and {b} do not score the same maps and variants")
    names = sorted(maps_a)
    plain = (mean_pair([maps_a[n] for n in names]), mean_pair([maps_b[n] for n in names]))
    every_a = [variants_a[v][n] for v in variants_a for n in variants_a[v]]
    every_b = [variants_b[v][n] for v in variants_a for n in variants_a[v]]
    robust = (mean_pair(every_a), mean_pair(every_b))
    lines = [side_by_side("plain maps", *plain)]
    if variants_a:
        lines.append(side_by_side("mean of the variants", *robust))
        lines += [side_by_side(f"variant {v}", mean_pair(list(variants_a[v].values())),
                               mean_pair([variants_b[v][n] for n in variants_a[v]])) for v in variants_a]
        for n in names:
            lines.append(side_by_side(f"variants of {n}", mean_pair([variants_a[v][n] for v in variants_a]),
                                      mean_pair([variants_b[v][n] for v in variants_a])))
    pairs = [(f"map {n}", maps_a[n], maps_b[n]) for n in names]
    pairs += [(f"{v} {n}", variants_a[v][n], variants_b[v][n]) for v in variants_a for n in sorted(variants_a[v])]
    for label, sa, sb in pairs:
        moved = max(abs(sb["precision"] - sa["precision"]), abs(sb["recall"] - sa["recall"]))
        if every or moved > _MOVED:
            lines.append(side_by_side(label, mean_pair([sa]), mean_pair([sb])))
    lines.append(f"RESULT maps={len(names)} variants={len(variants_a)} "
                 f"delta_precision={plain[1][0] - plain[0][0]:+.2f} delta_recall={plain[1][1] - plain[0][1]:+.2f} "
                 f"delta_robust_precision={robust[1][0] - robust[0][0]:+.2f} "
                 f"delta_robust_recall={robust[1][1] - robust[0][1]:+.2f}")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Print the comparison; exit 0, or 3 when a file is unreadable or the two runs do not match."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--all", action="store_true", help="list every map and variant, moved or not")
    args = parser.parse_args(argv)
    try:
        print("\n".join(compare(args.before, args.after, args.all)))
    except ElviraError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main())
