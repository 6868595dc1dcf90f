"""Every figure the project draws, checked as a matplotlib Figure: axis ranges, visible series, legends outside
the data, labels and titles, notes where series coincide; and the files in each format the suffix asks for."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import independent as ind
import pytest
from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.errors import UsageError
from elvira_pddl.figures import (
    coincidence_note,
    coincident_groups,
    figure_format,
    marker_offsets,
    marker_style,
    overlapping,
    pyplot,
    save_figure,
)
from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.records import Evaluation, GenerationRecord
from elvira_pddl.hierarchy.picture import cluster_colours, world_figure
from elvira_pddl.lifelong.plots import cost_figure, cost_per_place_figure
from elvira_pddl.optimize.plots import optimize_figure
from elvira_pddl.world import load_world

ROOT = Path(__file__).resolve().parents[1]


def drawn(fig):
    fig.canvas.draw()
    return fig


def data_lines(ax) -> list:
    """The lines of ``ax`` that are visible and hold data (legend proxies and axvlines excluded)."""
    return [line for line in ax.get_lines() if line.get_visible() and len(line.get_xdata()) > 2]


def legend_is_outside(fig, ax) -> bool:
    legend = ax.get_legend()
    assert legend is not None
    renderer = fig.canvas.get_renderer()
    return legend.get_window_extent(renderer).x0 >= ax.get_window_extent(renderer).x1


def texts(fig) -> str:
    """Every text of the figure, on one line (notes are wrapped)."""
    found = " ".join(t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text")) if t.get_text())
    return " ".join(found.split())


# --------------------------------------------------------------------------- shared helpers
def test_figure_formats_follow_the_suffix(tmp_path):
    assert [figure_format(f"a{s}") for s in (".png", ".SVG", ".pdf")] == ["png", "svg", "pdf"]
    for bad in ("a.jpg", "a", "a.png.txt"):
        with pytest.raises(UsageError, match="must end in"):
            figure_format(bad)
    plt = pyplot()
    for suffix, magic in ((".png", b"\x89PNG"), (".pdf", b"%PDF")):
        fig, ax = plt.subplots()
        ax.plot([1, 2], [3, 4])
        save_figure(fig, tmp_path / f"f{suffix}")
        assert (tmp_path / f"f{suffix}").read_bytes().startswith(magic)
    fig, ax = plt.subplots()
    ax.plot([1, 2], [3, 4])
    save_figure(fig, tmp_path / "f.svg")
    assert ET.parse(tmp_path / "f.svg").getroot().tag.endswith("svg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.pdf", "f.png", "f.svg"]  # no temporary file left


def test_coincident_series_are_grouped_and_their_markers_staggered():
    series = {"a": [1.0, 2.0, 3.0], "b": [1.0, 2.00001, 3.0], "c": [1.0, 2.5, 3.0], "d": [math.inf, 2.0, 3.0]}
    assert coincident_groups(series) == [["a", "b"]]
    starts = {marker_offsets(i, 4, 40)[0] for i in range(4)}
    assert len(starts) == 4  # each series has its own marker positions
    assert all(marker_offsets(i, 4, 40)[1] >= 4 for i in range(4))
    # lines closer than a given distance (``atol``) count as drawn on top of each other
    lines = {"a": [1.0, 2.0, 3.0], "b": [1.0, 2.00001, 3.0], "c": [1.0, 2.5, 3.5], "d": [5.0, 6.0, 7.0]}
    assert overlapping(lines) == ["a", "b"]
    assert overlapping(lines, atol=0.6) == ["a", "b", "c"]
    assert marker_style("c", ["a", "b"], 40) == (0, 3) and marker_style("b", ["a", "b"], 40) != (0, 3)
    note = " ".join(coincidence_note(lines, "steps", atol=0.6).split())
    assert "a = b = c: at every one of the steps" in note and "d" not in note.split(":")[-1]
    assert coincidence_note({"a": lines["a"], "c": lines["c"]}, "steps") == ""
    assert "a = c: at 33% of the steps" in coincidence_note({"a": lines["a"], "c": lines["c"]}, "steps",
                                                             at_least=0.3)


# --------------------------------------------------------------------------- optimize --plot
def _result(best: list[float], mean: list[float], baselines: dict[str, tuple[float, float, float]],
            execution: float = 100.0):
    from types import SimpleNamespace

    individual = Individual()
    records = [GenerationRecord(k, b, m, individual, b - execution, execution, 1.0, 10 * (k + 1), 10)
               for k, (b, m) in enumerate(zip(best, mean))]
    return SimpleNamespace(records=records, baselines={k: Evaluation(*v) for k, v in baselines.items()})


def test_optimize_figure_numbers_generations_from_one_with_linear_plain_axes():
    best = [100.3, 100.2, 100.2, 100.1, 100.1, 100.1, 100.1]
    mean = [104.0, 103.0, 102.5, 101.0, 100.9, 100.8, 100.5]
    result = _result(best, mean, {"flat": (100.1, 0.1, 100.0), "rooms": (100.4, 0.4, 100.0),
                                  "community": (100.6, 0.6, 100.0)})
    fig = drawn(optimize_figure(result, "lab", "time"))
    top, bottom = fig.axes
    assert top.get_yscale() == bottom.get_yscale() == "linear"
    low, high = bottom.get_xlim()
    assert (low, high) == (0.5, 7.5)
    ticks = [t for t in bottom.get_xticks() if low <= t <= high]
    assert ticks and all(float(t).is_integer() and 1 <= t <= 7 for t in ticks)
    assert [line.get_xdata()[0] for line in data_lines(top)] == [1] * 5
    # the y range holds every series and little else
    values = best + mean + [100.1, 100.4, 100.6]
    y0, y1 = top.get_ylim()
    assert y0 <= min(values) and y1 >= max(values) and (y1 - y0) < 1.5 * (max(values) - min(values))
    assert top.yaxis.get_major_formatter().get_offset() == ""  # plain numbers, no "1e2 + ..." offset
    assert "e" not in "".join(t.get_text() for t in top.get_yticklabels())
    assert len(data_lines(top)) == 5 and len(data_lines(bottom)) == 4  # best, mean, 3 baselines; p: best + 3
    assert legend_is_outside(fig, top) and legend_is_outside(fig, bottom)
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert labels == ["GA best", "GA population mean", "flat baseline", "rooms baseline", "community baseline"]
    assert top.get_ylabel() and bottom.get_ylabel() and bottom.get_xlabel() == "generation"
    assert "lab" in fig._suptitle.get_text() and "7 generations" in fig._suptitle.get_text()
    # the GA's best ends equal to the flat baseline (4 of 7 generations): a note says so
    assert "GA best = flat baseline: at 57% of the generations" in texts(fig)
    same = _result([100.1] * 7, mean, {"flat": (100.1, 0.1, 100.0), "rooms": (100.4, 0.4, 100.0)})
    fig = drawn(optimize_figure(same, "lab", "time"))
    assert "GA best = flat baseline: at every one of the generations" in texts(fig)
    markers = {line.get_label(): line.get_markevery() for line in data_lines(fig.axes[0])}
    assert markers["GA best"] != markers["flat baseline"]


def test_optimize_figure_without_execution_part_has_one_panel():
    result = _result([0.5, 0.4, 0.4], [0.9, 0.7, 0.5], {"flat": (0.6, 0.6, 0.0)}, execution=0.0)
    fig = drawn(optimize_figure(result, "", "planning"))
    assert len(fig.axes) == 1
    assert fig.axes[0].get_xlim() == (0.5, 3.5)


def test_optimize_plot_from_the_command_line_in_svg(tmp_path):
    history = tmp_path / "h.jsonl"
    runner = CliRunner()
    result = runner.invoke(main, ["history", "generate", str(ROOT / "problems" / "tiny.json"), "--tasks",
                                  str(ROOT / "problems" / "tiny-tasks.json"), "--runs", "4", "--seed", "1",
                                  "--out", str(history), "--quiet"])
    assert result.exit_code == 0, result.stderr
    plot = tmp_path / "fitness.svg"
    result = runner.invoke(main, ["optimize", str(ROOT / "problems" / "tiny.json"), "--history", str(history),
                                  "--generations", "2", "--population", "4", "--cost", "effort", "--workers", "1",
                                  "--out", str(tmp_path / "best.json"), "--plot", str(plot)])
    assert result.exit_code == 0, result.stderr
    root = ET.parse(plot).getroot()
    assert root.tag.endswith("svg")
    bad = runner.invoke(main, ["optimize", str(ROOT / "problems" / "tiny.json"), "--history", str(history),
                               "--plot", str(tmp_path / "fitness.jpg")])
    assert bad.exit_code == 2 and "must end in" in bad.stderr


# --------------------------------------------------------------------------- Figs. 10 and 11
def _rows(steps: int = 24) -> list[dict]:
    rows = []
    for k in range(steps):
        places = 20 + 4 * (k // 6)
        cost = 10.0 + 0.5 * (k // 6) - 0.01 * (k % 6)
        rows.append({"t_h": k / 6.0, "world_changed": int(k % 6 == 0 and k > 0), "places": places,
                     "best_cost": cost, "mean_cost": cost + 1.0, "restart_best_cost": cost,
                     "rooms_cost": cost + 0.2, "cost_per_place": cost / places,
                     "restart_cost_per_place": cost / places, "rooms_cost_per_place": (cost + 0.2) / places})
    return rows


def test_fig10_shows_every_series_keys_the_task_arrows_and_names_coinciding_series():
    rows = _rows()
    fig = drawn(cost_figure(rows, {"t1-stack-b12-on-b7": 600.0, "t2-goto-r3-c": 7200.0}))
    (ax,) = fig.axes
    lines = data_lines(ax)
    assert [line.get_label() for line in lines] == ["ELVIRA: repaired GA, best", "repaired GA, population mean",
                                                    "GA restarted at every world change, best",
                                                    "fixed rooms hierarchy"]
    assert legend_is_outside(fig, ax)
    assert [t.get_text() for t in ax.get_legend().get_texts()].count("world change (anchoring)") == 1
    everything = texts(fig)
    assert "t1 = t1-stack-b12-on-b7" in everything and "t2 = t2-goto-r3-c" in everything  # the arrows' key
    assert "ELVIRA: repaired GA, best = GA restarted at every world change, best: at every one" in everything
    assert "= fixed rooms hierarchy" not in everything  # 0.2 s apart on a 2.7 s axis: visibly apart
    arrows = [a for a in ax.texts if a.get_text() in ("t1", "t2")]
    assert len(arrows) == 2
    marks = {line.get_label(): line.get_markevery() for line in lines if line.get_marker() not in ("None", None)}
    assert len(marks) == 3  # the two lines on top of each other show their markers at different steps
    assert marks["ELVIRA: repaired GA, best"] != marks["GA restarted at every world change, best"]
    y0, y1 = ax.get_ylim()
    assert y0 <= min(r["best_cost"] for r in rows) and y1 >= max(r["mean_cost"] for r in rows)
    x0, x1 = ax.get_xlim()
    assert x0 <= 0 and x1 >= rows[-1]["t_h"] and ax.get_xlabel() == "time [h]"
    assert ax.get_title() and ax.get_ylabel()


def test_fig11_has_absolute_cost_per_place_and_one_common_reference():
    rows = _rows()
    fig = drawn(cost_per_place_figure(rows))
    ax, places = [a for a in fig.axes if a.get_label() != "<colorbar>"][:2]
    lines = data_lines(ax)
    assert len(lines) == 3 and ax.get_ylabel() == "cost per place  [s / place]"
    assert [line.get_ydata()[0] for line in lines] == pytest.approx(
        [rows[0]["cost_per_place"], rows[0]["restart_cost_per_place"], rows[0]["rooms_cost_per_place"]])
    reference = rows[0]["rooms_cost_per_place"]
    assert f"100% = {reference:.4g} s per place" in texts(fig)
    secondary = [child for child in ax.child_axes if "%" in child.get_ylabel()]
    assert len(secondary) == 1
    assert legend_is_outside(fig, ax)
    assert places.get_ylim()[0] == 0 and places.get_ylabel() == "places"
    assert max(places.get_lines()[-1].get_ydata()) == rows[-1]["places"]


# --------------------------------------------------------------------------- world render
@pytest.fixture(scope="module")
def tiny():
    return load_world(ROOT / "problems" / "tiny.json")


def test_world_figure_colours_clusters_draws_the_route_and_keys_it(tiny):
    h = rooms_hierarchy(tiny)
    plan = [("move", "r0-c", "r0-d1"), ("move", "r0-d1", "r1-d0"), ("move", "r1-d0", "r1-c")]
    fig = drawn(world_figure(tiny, h, 1, plan))
    (ax,) = fig.axes
    colours = cluster_colours(h, 1)
    for a, b in h.levels[1].graph.edges:
        assert colours[a] != colours[b]  # neighbouring rooms never share a colour
    assert {t.get_text() for t in ax.texts} >= set(tiny.rooms())  # every room's id is written on it
    route = [line for line in ax.get_lines() if "plan route" in line.get_label()]
    assert len(route) == 1 and list(route[0].get_xdata()) == [tiny.places[p].x for p in
                                                               ("r0-c", "r0-d1", "r1-d0", "r1-c")]
    assert "3 moves" in route[0].get_label()
    assert "level 1 of the 'rooms' hierarchy: 3 clusters" in ax.get_title()
    assert legend_is_outside(fig, ax) and ax.get_aspect() == 1.0
    xs = [p.x for p in tiny.places.values()]
    assert ax.get_xlim()[0] < min(xs) and ax.get_xlim()[1] > max(xs)
    legend = {t.get_text() for t in ax.get_legend().get_texts()}
    assert {"robot", "door", "room centre"} <= legend


def test_world_figure_at_another_level_and_without_clusters(tiny):
    h = groups_hierarchy(tiny)
    fig = drawn(world_figure(tiny, h, h.top))
    assert "1 clusters" in fig.axes[0].get_title()
    fig = drawn(world_figure(tiny, h, 0))
    assert "level 0" in fig.axes[0].get_title()
    with pytest.raises(UsageError, match="--level"):
        world_figure(tiny, h, h.top + 1)


def test_world_render_from_the_command_line_with_a_plan(tmp_path):
    runner = CliRunner()
    world = str(ROOT / "problems" / "tiny.json")
    planned = runner.invoke(main, ["plan", world, "--tasks", str(ROOT / "problems" / "tiny-tasks.json"),
                                   "--task", "t3-fetch-b2-to-r2-d0", "--json"])
    assert planned.exit_code == 0
    out = json.loads(planned.stdout)
    ind.check_world_plan(load_world(world), [("box-at", "b2", "r2-d0")], out["plan"], cost=out["cost"])
    (tmp_path / "plan.json").write_text(planned.stdout)
    for suffix in (".png", ".svg"):
        out = tmp_path / f"w{suffix}"
        result = runner.invoke(main, ["world", "render", world, "--plan", str(tmp_path / "plan.json"),
                                      "--out", str(out)])
        assert result.exit_code == 0, result.stderr
        assert f"a plan of {len(json.loads(planned.stdout)['plan'])} actions" in result.stdout
    assert (tmp_path / "w.png").read_bytes().startswith(b"\x89PNG")
    (tmp_path / "bad.json").write_text(json.dumps({"status": "unsolvable", "plan": [], "message": "no way"}))
    (tmp_path / "jump.json").write_text(json.dumps({"status": "solved", "plan": [["move", "r0-c", "r2-c"]]}))
    (tmp_path / "fly.json").write_text(json.dumps([["fly", "r0-c", "r2-c"]]))
    (tmp_path / "short.json").write_text(json.dumps([["pick-up", "r0-c"]]))
    for plan, text in (("bad.json", "holds no plan (status unsolvable: no way)"), ("jump.json", "not a move along"),
                       ("fly.json", "not an action of the domain (actions are move,"),
                       ("short.json", "pick-up takes 2 arguments")):
        result = runner.invoke(main, ["world", "render", world, "--plan", str(tmp_path / plan), "--out",
                                      str(tmp_path / "x.png")])
        assert result.exit_code == 3 and text in result.stderr and not (tmp_path / "x.png").exists()
    result = runner.invoke(main, ["world", "render", world, "--out", str(tmp_path / "x.gif")])
    assert result.exit_code == 2 and "must end in" in result.stderr
