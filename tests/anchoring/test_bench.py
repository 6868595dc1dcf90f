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


def _load_diff():
    import importlib.util
    import sys

    path = Path(__file__).resolve().parents[2] / "bench" / "segmentation_diff.py"
    spec = importlib.util.spec_from_file_location("bench_segmentation_diff", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_bench_json_holds_every_score_and_the_diff_puts_two_runs_side_by_side(
        office_folder: Path, segmentation_bench, tmp_path: Path, capsys) -> None:
    import json

    before, after = tmp_path / "out" / "before.json", tmp_path / "out" / "after.json"
    assert segmentation_bench.main([str(office_folder), "--robustness", "--quiet", "--json", str(before)]) == 0
    # an ablation that changes the rooms: with door-wide discs of 6 m no passage separates the office's rooms
    assert segmentation_bench.main([str(office_folder), "--robustness", "--quiet", "--json", str(after),
                                    "--param", "door_halfwidth=3"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    result = [line for line in out if line.startswith("RESULT")]
    data = json.loads(before.read_text())
    assert set(data["maps"]) == {"office"} and list(data["variants"]) == list(segmentation_bench.standard_variants())
    plain = float(re.search(r"precision=([\d.]+)", result[0])[1])
    assert abs(data["maps"]["office"]["precision"] - plain) < 0.06
    assert data["params"] == [] and json.loads(after.read_text())["params"] == ["door_halfwidth=3"]
    diff = _load_diff()
    lines = diff.compare(before, after)
    match = re.fullmatch(r"RESULT maps=1 variants=(\d+) delta_precision=([-+][\d.]+) delta_recall=([-+][\d.]+) "
                         r"delta_robust_precision=([-+][\d.]+) delta_robust_recall=([-+][\d.]+)", lines[-1])
    assert match and int(match[1]) == len(data["variants"])
    after_data = json.loads(after.read_text())
    expected = after_data["maps"]["office"]["precision"] - data["maps"]["office"]["precision"]
    assert expected < 0 and abs(float(match[2]) - expected) < 0.006  # the merged office loses precision
    assert any(line.startswith("map office") for line in lines)  # it moved, so it is listed
    assert diff.compare(before, before)[-1].endswith("delta_robust_precision=+0.00 delta_robust_recall=+0.00")
    assert not any(line.startswith("map office") for line in diff.compare(before, before))


def test_segmentation_diff_refuses_runs_of_other_maps(tmp_path: Path, capsys) -> None:
    import json

    diff = _load_diff()
    score = {"precision": 90.0, "recall": 90.0, "segments": 1, "rooms": 1, "cpu": 0.1}
    a, b, bad = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "bad.json"
    a.write_text(json.dumps({"maps": {"x": score}, "variants": {}}))
    b.write_text(json.dumps({"maps": {"y": score}, "variants": {}}))
    bad.write_text(json.dumps([1, 2]))
    assert diff.main([str(a), str(b)]) == 3
    assert "do not score the same maps" in capsys.readouterr().err
    assert diff.main([str(a), str(bad)]) == 3
    assert "not a bench/segmentation.py --json file" in capsys.readouterr().err
    assert diff.main([str(a), str(a)]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1].startswith("RESULT maps=1 variants=0 ")
