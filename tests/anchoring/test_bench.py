"""bench/segmentation.py on a folder laid out like the benchmark, with the drawn office."""

from __future__ import annotations

import re
from pathlib import Path

import cv2


def test_bench_scores_a_folder_and_ends_with_result(office_folder: Path, office, segmentation_bench, capsys) -> None:
    cv2.imwrite(str(office_folder / "lonely.png"), office.image)  # no ground truth: not scored
    assert segmentation_bench.main([str(office_folder)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2 and lines[0].startswith("office ")
    match = re.fullmatch(r"RESULT maps=1 precision=([\d.]+) recall=([\d.]+) seconds_per_map=[\d.]+", lines[-1])
    assert match and float(match[1]) >= 95.0 and float(match[2]) >= 95.0


def test_bench_without_maps_exits_2(tmp_path: Path, segmentation_bench, capsys) -> None:
    assert segmentation_bench.main([str(tmp_path), "--furnished"]) == 2
    assert "no NAME.png" in capsys.readouterr().err
