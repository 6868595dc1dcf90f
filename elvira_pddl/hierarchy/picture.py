"""A picture of a world and one level of a hierarchy over it, with a plan's route (``elvira-pddl world render``).

The place graph is drawn at the places' coordinates (metres, equal aspect). Each place is coloured by the
cluster (the node of level ``level``) it belongs to: clusters that touch get different colours (a greedy
colouring of the level's graph), and each cluster's id is written at the centroid of its places. Connections
inside a cluster are thin grey lines; connections between two clusters (the edges the abstract level keeps) are
dashed. Markers show the place kinds, the boxes (with the stack height when above one) and the robot. A plan
(``plan --json`` output) is overlaid as its route, with arrows, and the places where it picks up or puts down
a box.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from elvira_pddl.atoms import ACTION_SIGNATURES, Action
from elvira_pddl.errors import BadInput, UsageError
from elvira_pddl.figures import legend_outside, pyplot, save_figure
from elvira_pddl.fileio import read_json
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.world import World

#: colours for clusters (neighbouring clusters never share one while the colouring needs at most ten)
PALETTE = ("#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#76b7b2", "#edc948", "#ff9da7", "#9c755f",
           "#86bcb6")
KIND_MARKERS = {"room-centre": ("s", "room centre"), "door": ("D", "door"), "place": ("o", "other place"),
                "stairs": ("P", "stairs"), "lift": ("X", "lift")}
TAKE = ("pick-up", "unstack")
LEAVE = ("put-down", "stack")
#: at most this many clusters get their id written on the picture
MAX_CLUSTER_LABELS = 150


def read_plan_file(path: str | Path, world: World) -> list[Action]:
    """The plan of a ``plan --json`` output file (or of a JSON list of steps), checked against ``world``."""
    data = read_json(path)
    if isinstance(data, dict):
        status = data.get("status", "solved")
        if status != "solved":
            message = data.get("message") or "no plan"
            raise BadInput(f"{path}: holds no plan (status {status}: {message})")
        data = data.get("plan")
    if not isinstance(data, list) or not all(isinstance(s, list) and s and all(isinstance(x, str) for x in s)
                                             for s in data):
        raise BadInput(f"{path}: expected the output of 'plan --json' (an object with 'plan': a list of steps, "
                       f"each a list of strings)")
    plan = [tuple(step) for step in data]
    known = set(world.places) | set(world.boxes)
    for i, step in enumerate(plan, 1):
        signature = ACTION_SIGNATURES.get(step[0])
        if signature is None or len(signature) != len(step) - 1:
            expected = (f"{step[0]} takes {len(signature)} arguments" if signature is not None
                        else f"actions are {', '.join(ACTION_SIGNATURES)}")
            raise BadInput(f"{path}: step {i} ({' '.join(step)}) is not an action of the domain ({expected})")
        unknown = [x for x in step[1:] if x not in known]
        if unknown:
            raise BadInput(f"{path}: step {i} {' '.join(step)}: {unknown[0]!r} is not a place or box of "
                           f"{world.name}")
        if step[0] == "move" and (len(step) != 3 or not world.graph().has_edge(step[1], step[2])):
            raise BadInput(f"{path}: step {i} ({' '.join(step)}) is not a move along a connection of {world.name}")
    return plan


def cluster_of(world: World, hierarchy: Hierarchy, level: int) -> dict[str, str]:
    """Place -> its node of ``level`` (level 0: the place itself)."""
    if not 0 <= level <= hierarchy.top:
        raise UsageError(f"--level {level}: the {hierarchy.name} hierarchy has levels 0..{hierarchy.top}")
    return {p: hierarchy.ancestor(p, level) for p in world.places}


def cluster_colours(hierarchy: Hierarchy, level: int) -> dict[str, str]:
    """Cluster -> colour, neighbouring clusters (edges of ``level``) in different colours where possible."""
    graph = hierarchy.levels[level].graph
    used = [0] * len(PALETTE)
    result: dict[str, str] = {}
    for node in sorted(graph.nodes, key=lambda v: (-graph.degree(v), str(v))):
        taken = {result[m] for m in graph.neighbors(node) if m in result}
        free = [k for k, colour in enumerate(PALETTE) if colour not in taken] or list(range(len(PALETTE)))
        choice = min(free, key=lambda k: (used[k], k))  # the least used free colour: all ten get used
        used[choice] += 1
        result[node] = PALETTE[choice]
    return result


def _route(world: World, plan: Iterable[Action]) -> list[list[str]]:
    """The plan's moves as runs of consecutive places (a new run where a move does not start at the last end)."""
    runs: list[list[str]] = []
    for step in plan:
        if step[0] != "move":
            continue
        if runs and runs[-1][-1] == step[1]:
            runs[-1].append(step[2])
        else:
            runs.append([step[1], step[2]])
    return runs


def _robot_places(world: World, plan: list[Action]) -> list[str]:
    """Where the robot stands at each step (the place of the last move before it)."""
    here, result = world.robot, []
    for step in plan:
        if step[0] == "move":
            here = step[2]
        result.append(here)
    return result


def world_figure(world: World, hierarchy: Hierarchy, level: int = 1, plan: list[Action] | None = None) -> Any:
    """The matplotlib Figure (see the module docstring)."""
    plt = pyplot()
    clusters = cluster_of(world, hierarchy, level)
    colours = cluster_colours(hierarchy, level) if level > 0 else {p: PALETTE[0] for p in world.places}
    xy = {p.id: (p.x, p.y) for p in world.places.values()}
    xs, ys = [x for x, _ in xy.values()], [y for _, y in xy.values()]
    width, height = (max(xs) - min(xs)) or 1.0, (max(ys) - min(ys)) or 1.0
    fig_w = 11.0
    fig_h = min(11.0, max(4.0, fig_w * 0.72 * height / width + 1.2))
    fig, ax = plt.subplots(figsize=(fig_w, fig_h), dpi=110)
    n = len(world.places)
    size = max(6.0, min(60.0, 6000.0 / n))

    inside: list[list[tuple[float, float]]] = []
    between: list[list[tuple[float, float]]] = []
    for c in world.connections:
        segment = [xy[c.a], xy[c.b]]
        (inside if clusters[c.a] == clusters[c.b] else between).append(segment)
    from matplotlib.collections import LineCollection

    ax.add_collection(LineCollection(inside, colors="0.65", linewidths=0.8, zorder=1))
    if between and level > 0:
        ax.add_collection(LineCollection(between, colors="0.25", linewidths=1.0, linestyles="--", zorder=1,
                                         label="connection between two clusters"))
    elif between:
        ax.add_collection(LineCollection(between, colors="0.65", linewidths=0.8, zorder=1))

    for kind, (marker, label) in KIND_MARKERS.items():
        ids = [p.id for p in world.places.values() if p.kind == kind]
        if not ids:
            continue
        ax.scatter([xy[i][0] for i in ids], [xy[i][1] for i in ids], s=size * (1.4 if kind != "place" else 1.0),
                   c=[colours[clusters[i]] for i in ids], marker=marker, edgecolors="0.2", linewidths=0.4,
                   zorder=3)
        ax.scatter([], [], s=30, c="white", marker=marker, edgecolors="0.2", linewidths=0.6, label=label)

    if level > 0 and len(set(clusters.values())) <= MAX_CLUSTER_LABELS:
        members: dict[str, list[str]] = {}
        for place, cluster in clusters.items():
            members.setdefault(cluster, []).append(place)
        font = max(5.0, min(9.0, 300.0 / math.sqrt(len(members) + 1)))
        for cluster, places in members.items():
            cx = sum(xy[p][0] for p in places) / len(places)
            cy = sum(xy[p][1] for p in places) / len(places)
            ax.text(cx, cy, cluster, fontsize=font, ha="center", va="center", zorder=6, color="black",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.7})

    stacks = world.stacks()
    if stacks:
        where: dict[str, int] = {}
        for stack in stacks:
            place = world.box_place(stack[0])
            where[place] = where.get(place, 0) + len(stack)
        ax.scatter([xy[p][0] for p in where], [xy[p][1] for p in where], s=size * 3.2, facecolors="none",
                   edgecolors="black", linewidths=1.2, marker="s", zorder=4,
                   label="boxes (number: boxes there, when more than one)")
        for place, count in where.items():
            if count > 1:
                ax.annotate(str(count), xy[place], xytext=(4, 4), textcoords="offset points", fontsize=7, zorder=7)
    rx, ry = xy[world.robot]
    ax.scatter([rx], [ry], s=size * 6, marker="*", c="gold", edgecolors="black", linewidths=0.8, zorder=8,
               label="robot")

    route_note = ""
    if plan:
        moves = [s for s in plan if s[0] == "move"]
        metres = sum(world.graph().edges[s[1], s[2]]["length"] for s in moves)
        for k, run in enumerate(_route(world, plan)):
            px, py = [xy[p][0] for p in run], [xy[p][1] for p in run]
            ax.plot(px, py, color="purple", lw=2.4, alpha=0.75, zorder=5, solid_capstyle="round",
                    label=f"plan route ({len(moves)} moves, {metres:.1f} m)" if k == 0 else None)
            for i in range(0, len(run) - 1, max(1, (len(run) - 1) // 6 or 1)):
                ax.annotate("", xy=xy[run[i + 1]], xytext=xy[run[i]], zorder=6,
                            arrowprops={"arrowstyle": "-|>", "color": "purple", "lw": 1.2, "mutation_scale": 12})
        stands = _robot_places(world, plan)
        for names, marker, label in ((TAKE, "^", "picks up a box"), (LEAVE, "v", "puts down / stacks a box")):
            spots = [(stands[i], s) for i, s in enumerate(plan) if s[0] in names]
            if not spots:
                continue
            ax.scatter([xy[p][0] for p, _ in spots], [xy[p][1] for p, _ in spots], s=size * 4.5, marker=marker,
                       c="purple", edgecolors="white", linewidths=0.8, zorder=9, label=label)
            for p, s in spots:
                ax.annotate(s[1], xy[p], xytext=(6, -10 if marker == "v" else 6), textcoords="offset points",
                            fontsize=7, color="purple", zorder=9)
        route_note = f"; plan of {len(plan)} actions"

    pad = 0.04 * max(width, height)
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    count = len(set(clusters.values()))
    what = (f"level {level} of the '{hierarchy.name}' hierarchy: {count} clusters" if level > 0
            else "level 0 (the place graph itself)")
    ax.set_title(f"{world.name}: {n} places, {len(world.connections)} connections, {len(world.boxes)} boxes\n"
                 f"coloured by {what}{route_note}", fontsize=10)
    legend_outside(ax, title="key")
    fig.tight_layout()
    return fig


def render_world(world: World, hierarchy: Hierarchy, path: str | Path, level: int = 1,
                 plan: list[Action] | None = None) -> None:
    """Write ``world_figure`` to ``path`` (PNG, SVG or PDF by the suffix), atomically."""
    save_figure(world_figure(world, hierarchy, level, plan), path)
