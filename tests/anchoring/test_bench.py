"""bench/segmentation.py on a folder laid out like the benchmark, with the drawn office."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import cv2

BENCH = Path(__file__).resolve().parents[2] / "bench" / "segmentation.py"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_segmentation", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bench_scores_a_folder_and_ends_with_result(tmp_path: Path, office, capsys) -> None:
    gt = office.image.copy()  # the ground truth closes the four 0.9 m doors with black lines
    for (x0, y0), (x1, y1) in [((58, 130), (82, 130)), ((163, 130), (187, 130)),
                               ((220, 58), (220, 82)), ((228, 170), (252, 170))]:
        cv2.line(gt, (x0, y0), (x1, y1), 0, 3)
    cv2.imwrite(str(tmp_path / "office.png"), office.image)
    cv2.imwrite(str(tmp_path / "office_gt_segmentation.png"), gt)
    cv2.imwrite(str(tmp_path / "lonely.png"), office.image)  # no ground truth: not scored
    assert _bench().main([str(tmp_path)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2 and lines[0].startswith("office ")
    match = re.fullmatch(r"RESULT maps=1 precision=([\d.]+) recall=([\d.]+) seconds_per_map=[\d.]+", lines[-1])
    assert match and float(match[1]) >= 95.0 and float(match[2]) >= 95.0


def test_bench_without_maps_exits_2(tmp_path: Path, capsys) -> None:
    assert _bench().main([str(tmp_path), "--furnished"]) == 2
    assert "no NAME.png" in capsys.readouterr().err
