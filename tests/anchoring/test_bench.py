"""bench/segmentation.py on a folder laid out like the benchmark, with the drawn office."""

from __future__ import annotations

import re
from pathlib import Path

import cv2
import pytest


def test_bench_scores_a_folder_and_ends_with_result(office_folder: Path, office, segmentation_bench, capsys) -> None:
    cv2.imwrite(str(office_folder / "lonely.png"), office.image)  # no ground truth: not scored
    assert segmentation_bench.main([str(office_folder)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2 and lines[0].startswith("office ")
    match = re.fullmatch(r"RESULT maps=1 precision=([\d.]+) recall=([\d.]+) seconds_per_map=[\d.]+ cpu_per_map=[\d.]+", lines[-1])
    assert match and float(match[1]) >= 95.0 and float(match[2]) >= 95.0


def test_bench_without_maps_exits_2(tmp_path: Path, segmentation_bench, capsys) -> None:
    assert segmentation_bench.main([str(tmp_path), "--furnished"]) == 2
    assert "no NAME.png" in capsys.readouterr().err


def test_bench_robustness_reports_every_variant_and_their_mean(office_folder: Path, segmentation_bench,
                                                                capsys) -> None:
    assert segmentation_bench.main([str(office_folder), "--robustness", "--seed", "3"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    variants = [line.split()[1] for line in lines if line.startswith("variant ")]
    assert variants == list(segmentation_bench.standard_variants())
    match = re.fullmatch(r"RESULT maps=1 precision=([\d.]+) recall=([\d.]+) robust_precision=([\d.]+) "
                         r"robust_recall=([\d.]+) variants=(\d+) seconds_per_map=[\d.]+ cpu_per_map=[\d.]+",
                         lines[-1])
    assert match and int(match[5]) == len(variants)
    # the drawn office keeps its five rooms under every variant, so the mean stays close to the plain figures
    assert abs(float(match[3]) - float(match[1])) <= 2.0
    assert float(match[2]) - float(match[4]) <= 5.0


def test_bench_param_overrides_a_segmentation_parameter(segmentation_bench) -> None:
    params = segmentation_bench.parse_params(["table_area=0", "join_branches=false"])
    assert params.table_area == 0.0 and params.join_branches is False
    for bad in (["nope=1"], ["table_area"], ["table_area=big"], ["join_branches=1"]):
        with pytest.raises(ValueError, match="--param"):
            segmentation_bench.parse_params(bad)
