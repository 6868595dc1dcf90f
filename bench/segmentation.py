"""Room-segmentation benchmark (protocol of the IPA benchmark, see docs/anchoring.md).

Usage: python bench/segmentation.py MAPS_DIR [--furnished] [--resolution 0.05]

Scores every ``NAME.png`` that has a ``NAME_gt_segmentation.png`` beside it (with ``--furnished``, the map
``NAME_furnitures.png`` against the same ground truth). Prints one line per map, then
``RESULT maps=<n> precision=<mean %> recall=<mean %> seconds_per_map=<mean>``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from elvira_pddl.anchoring.gridmap import load_map_image
from elvira_pddl.anchoring.rooms import segment_rooms
from elvira_pddl.anchoring.scoring import read_ground_truth, score_segmentation
from elvira_pddl.errors import ElviraError

GT_SUFFIX = "_gt_segmentation.png"
FURNISHED_SUFFIX = "_furnitures"


def benchmark_pairs(folder: Path, furnished: bool) -> list[tuple[str, Path, Path]]:
    """(name, map image, ground truth) for every map of ``folder`` laid out as the benchmark is."""
    pairs = []
    for gt in sorted(folder.glob(f"*{GT_SUFFIX}")):
        name = gt.name[: -len(GT_SUFFIX)]
        image = folder / f"{name}{FURNISHED_SUFFIX if furnished else ''}.png"
        if image.is_file():
            pairs.append((name, image, gt))
    return pairs


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; exit 0, or 2 when the folder holds no benchmark map, 3 on unreadable files."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maps_dir", type=Path)
    parser.add_argument("--furnished", action="store_true", help="score NAME_furnitures.png maps")
    parser.add_argument("--resolution", type=float, default=0.05, help="metres per pixel (default 0.05)")
    args = parser.parse_args(argv)
    pairs = benchmark_pairs(args.maps_dir, args.furnished)
    if not pairs:
        print(f"error: no NAME.png with NAME{GT_SUFFIX} in {args.maps_dir}", file=sys.stderr)
        return 2
    precision, recall, seconds = [], [], []
    try:
        for name, image, gt in pairs:
            grid = load_map_image(image, args.resolution)
            start = time.perf_counter()
            rooms = segment_rooms(grid)
            seconds.append(time.perf_counter() - start)
            score = score_segmentation(rooms.labels, read_ground_truth(gt))
            precision.append(100 * score.precision)
            recall.append(100 * score.recall)
            print(
                f"{name:24s} precision={precision[-1]:5.1f} recall={recall[-1]:5.1f} "
                f"rooms={score.segments}/{score.rooms} seconds={seconds[-1]:.2f}"
            )
    except ElviraError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    n = len(pairs)
    print(
        f"RESULT maps={n} precision={sum(precision) / n:.1f} recall={sum(recall) / n:.1f} "
        f"seconds_per_map={sum(seconds) / n:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
