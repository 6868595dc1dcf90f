"""Two checkouts side by side: a benchmark's worker command run on either, in alternating order.

The new side is this checkout (the folder above ``bench/``); the old side is another checkout's root, put first
on ``PYTHONPATH`` (its C extensions built in place). The worker script is always this checkout's, so both sides
run the same measurement code on their own package.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path

NEW_ROOT = Path(__file__).resolve().parent.parent


def run_on(root: Path, script: str, args: Sequence[str], out: Path) -> list[dict]:
    """Run ``script`` (a path) with ``args`` and ``--out out`` against the package of checkout ``root``; the JSON
    it wrote."""
    env = dict(os.environ, PYTHONPATH=str(root))
    subprocess.run([sys.executable, str(Path(script).resolve()), *args, "--out", str(out)], env=env, cwd=str(root),
                   check=True)
    return json.loads(out.read_text())


def alternating(old_root: Path, rounds: int) -> Iterator[tuple[str, Path]]:
    """``("old", old_root)`` and ``("new", NEW_ROOT)`` for each of ``rounds`` rounds, the old side first in even
    rounds and the new side first in odd ones."""
    sides = [("old", old_root), ("new", NEW_ROOT)]
    for r in range(rounds):
        yield from sides if r % 2 == 0 else sides[::-1]
