"""The ``anchor map`` and ``anchor boxes`` commands, run through the CLI's entry point."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from anchoring_synthetic import SceneBox, render_frame

from elvira_pddl.anchoring.boxes import Camera
from elvira_pddl.cli import main as cli
from elvira_pddl.graphs import is_connected
from elvira_pddl.world import load_world


def main(argv: list[str]) -> int:
    """``elvira-pddl anchor ARGV``: its exit code (output goes to the captured streams)."""
    try:
        cli.main(["anchor", *argv], prog_name="elvira-pddl")
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


@pytest.fixture
def office_png(tmp_path: Path, office) -> Path:
    path = tmp_path / "office.png"
    cv2.imwrite(str(path), office.image)
    return path


def test_map_from_bare_png_writes_world_labels_and_render(tmp_path: Path, office_png: Path, office, capsys) -> None:
    out, labels, render = tmp_path / "w.json", tmp_path / "labels.png", tmp_path / "rooms.png"
    code = main(["map", str(office_png), "--resolution", "0.05", "--out", str(out),
                 "--labels", str(labels), "--render", str(render), "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    world = load_world(out)
    assert summary["rooms"] == 5 and summary["places"] == len(world.places)
    assert is_connected(world.graph())
    label_image = cv2.imread(str(labels), cv2.IMREAD_UNCHANGED)
    assert label_image.dtype == np.uint16 and label_image.shape == office.image.shape
    assert set(np.unique(label_image)) == set(range(6))
    assert (label_image[office.image < 250] == 0).all()
    picture = cv2.imread(str(render), cv2.IMREAD_COLOR)
    assert picture is not None and picture.ndim == 3  # a figure: the map with a key and a scale bar
    assert cv2.imread(str(tmp_path / "labels.preview.png"), cv2.IMREAD_COLOR).shape[:2] == office.image.shape


def test_map_from_yaml_uses_its_origin(tmp_path: Path, office_png: Path) -> None:
    (tmp_path / "office.yaml").write_text(
        "image: office.png\nresolution: 0.05\norigin: [100.0, -50.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
        encoding="utf-8",
    )
    out = tmp_path / "w.json"
    assert main(["map", str(tmp_path / "office.yaml"), "--out", str(out)]) == 0
    xs = [p.x for p in load_world(out).places.values()]
    assert 100.0 < min(xs) and max(xs) < 116.0


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["map", "{dir}/absent.yaml", "--out", "{dir}/w.json"], 3, "cannot read"),
        (["map", "{png}", "--out", "{dir}/w.json"], 2, "--resolution"),
        (["map", "{png}", "--resolution", "-1", "--out", "{dir}/w.json"], 2, "not in the range"),
        (["map", "{dir}/bad.yaml", "--out", "{dir}/w.json"], 3, "missing key 'resolution'"),
        (["map", "{dir}/bad.yaml", "--resolution", "0.05", "--out", "{dir}/w.json"], 2, "only for bare images"),
        (["map", "{png}"], 2, "--out"),
    ],
)
def test_map_errors_are_one_line_with_exit_codes(tmp_path: Path, office_png: Path, capsys, args, code, message) -> None:
    (tmp_path / "bad.yaml").write_text("image: office.png\norigin: [0, 0, 0]\n", encoding="utf-8")
    argv = [a.format(dir=tmp_path, png=office_png) for a in args]
    assert main(argv) == code
    err = capsys.readouterr().err.strip()
    assert message in err
    assert not (tmp_path / "w.json").exists()


def _observations(tmp_path: Path) -> Path:
    """Six frames of a red box at world (4, 10.5) seen from the corridor, one broken line, one missing image."""
    camera = Camera()
    lines = []
    for i in range(6):
        pose = (1.0 + 0.1 * i, 10.5, 0.0)
        image = render_frame(camera, pose, [SceneBox(4.0, 10.5, (0, 0, 220))])
        cv2.imwrite(str(tmp_path / f"f{i}.png"), image)
        lines.append(json.dumps({"t": 0.5 * i, "pose": list(pose), "image": f"f{i}.png"}))
    lines.insert(2, '{"t": 1.0, "pose": [0, 0]}')
    lines.append(json.dumps({"t": 9.0, "pose": [0, 0, 0], "image": "gone.png"}))
    path = tmp_path / "obs.jsonl"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_boxes_puts_the_seen_box_in_its_room(tmp_path: Path, office_png: Path, capsys) -> None:
    """Room A of the drawn office spans world x 0.5-6.5, y 5.5-11.5; the box at (4, 10.5) is in it."""
    world_file = tmp_path / "w.json"
    assert main(["map", str(office_png), "--resolution", "0.05", "--out", str(world_file)]) == 0
    capsys.readouterr()
    out = tmp_path / "w2.json"
    obs = _observations(tmp_path)
    code = main(["boxes", str(world_file), "--observations", str(obs), "--out", str(out),
                 "--map", str(office_png), "--resolution", "0.05", "--json"])
    assert code == 0
    captured = capsys.readouterr()
    assert f"{obs}:3: missing key 'image'" in captured.err
    assert f"{obs}:8: " in captured.err and "cannot read" in captured.err.split(f"{obs}:8: ")[1].splitlines()[0]
    summary = json.loads(captured.out)
    assert summary["skipped"] == 2 and summary["events"]["find"] == 1
    world = load_world(out)
    (box,) = world.boxes.values()
    assert box.id == "b1" and box.colour == "red"
    centre_a = next(p for p in world.places.values() if p.kind == "room-centre" and abs(p.x - 3.5) < 0.3)
    assert world.places[box.at].room == centre_a.room


def test_boxes_config_and_bad_inputs(tmp_path: Path, capsys) -> None:
    world_file = tmp_path / "w.json"
    world_file.write_text(json.dumps({
        "places": [{"id": "p", "x": 0, "y": 0, "room": "r1", "kind": "room-centre"}],
        "connections": [], "robot": "p"}), encoding="utf-8")
    obs = tmp_path / "obs.jsonl"
    obs.write_text("", encoding="utf-8")
    bad = tmp_path / "cfg.yaml"
    bad.write_text("camera: {fx: -1}\n", encoding="utf-8")
    assert main(["boxes", str(world_file), "--observations", str(obs), "--out", str(tmp_path / "o.json"),
                 "--config", str(bad)]) == 3
    assert "positive" in capsys.readouterr().err
    bad.write_text("colours: {red: [[[0, 0, 0], [200, 255, 255]]]}\n", encoding="utf-8")
    assert main(["boxes", str(world_file), "--observations", str(obs), "--out", str(tmp_path / "o.json"),
                 "--config", str(bad)]) == 3
    assert "bad range" in capsys.readouterr().err
    assert main(["boxes", str(world_file), "--observations", str(tmp_path / "none.jsonl"),
                 "--out", str(tmp_path / "o.json")]) == 3
    good = tmp_path / "good.yaml"
    good.write_text("camera: {height: 0.4}\nsame_box: 0.3\nmin_pixels: 10\n", encoding="utf-8")
    assert main(["boxes", str(world_file), "--observations", str(obs), "--out", str(tmp_path / "o.json"),
                 "--config", str(good)]) == 0
    assert load_world(tmp_path / "o.json").boxes == {}
