"""Regenerate the shipped example worlds, task files and task histories (deterministic):
``python problems/generate.py``.

Histories (``NAME-history.jsonl``, with the simulator's hidden durations in ``NAME-truth.json``) come from
executing HPWA plans in the simulator, as ``elvira-pddl history generate`` does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from elvira_pddl.execution.history_gen import generate_history
from elvira_pddl.execution.truth import TrueDurations, save_truth
from elvira_pddl.generator import generate_world
from elvira_pddl.history import write_history
from elvira_pddl.methods import make_planner
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.tasks import save_tasks
from elvira_pddl.world import save_world

HERE = Path(__file__).resolve().parent
SEED = 2026
#: worlds that get a task history, and how many runs it holds
HISTORY_RUNS = {"elvira-start": 40, "elvira-end": 60}
#: name -> (rooms, places, boxes, tasks)
WORLDS = {
    "tiny": (3, 16, 3, 3),
    "elvira-start": (20, 128, 5, 3),
    "elvira-end": (53, 384, 40, 6),
    "elvira-xl": (200, 1500, 100, 6),
}


def main() -> None:
    for name, (rooms, places, boxes, n_tasks) in WORLDS.items():
        world = generate_world(rooms, SEED, places, boxes, name=name)
        save_world(world, HERE / f"{name}.json")
        for attempt in range(100):
            tasks = random_tasks(world, n_tasks, np.random.default_rng(SEED + attempt))
            kinds = {t.name.split("-")[1] for t in tasks}
            if n_tasks < 3 or kinds >= {"stack", "fetch", "goto"}:
                break
        save_tasks(HERE / f"{name}-tasks.json", tasks)
        if name in HISTORY_RUNS:
            rng = np.random.default_rng(SEED)
            truth = TrueDurations.random(world, rng)
            save_truth(truth, HERE / f"{name}-truth.json")
            records = generate_history(world, tasks, HISTORY_RUNS[name], rng, make_planner(get_engine("fast")), truth)
            write_history(HERE / f"{name}-history.jsonl", records)
        print(f"{name}: {len(world.places)} places, {len(world.rooms())} rooms, {len(world.boxes)} boxes, "
              f"tasks: {', '.join(t.name for t in tasks)}")


if __name__ == "__main__":
    main()
