"""Option types that refuse what makes no sense before any work starts (exit 2, one line)."""

from __future__ import annotations

import math
from typing import Any

import click


class FiniteFloat(click.ParamType):
    """A finite number in ``[low, high]`` (``low`` excluded when ``low_open``); ``inf`` and ``nan`` are refused."""

    name = "number"

    def __init__(self, low: float, high: float, low_open: bool = False) -> None:
        self.low, self.high, self.low_open = low, high, low_open

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float):
            number = value
        else:
            try:
                number = float(value)
            except (TypeError, ValueError):
                self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        too_low = number <= self.low if self.low_open else number < self.low
        if too_low or number > self.high:
            low = f"{'>' if self.low_open else '>='} {self.low:g}"
            self.fail(f"{number:g} is not in the range {low} and <= {self.high:g}", param, ctx)
        return number


#: a time limit or budget in seconds (at most about 4 months)
SECONDS = FiniteFloat(0.0, 1.0e7, low_open=True)
#: a random seed (numpy takes any non-negative integer)
SEED = click.IntRange(0, 2**63 - 1)
#: metres per pixel of a map: from 0.1 mm to 10 m
RESOLUTION = FiniteFloat(1.0e-4, 10.0)


class OutputFile(click.ParamType):
    """A file the command will write: refused before any work when it is a folder, a device, a FIFO or a link."""

    name = "file"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        from elvira_pddl.errors import OutputError
        from elvira_pddl.fileio import check_output_target

        try:
            check_output_target(value)
        except OutputError as exc:
            self.fail(str(exc), param, ctx)
        return value


class OutputFolder(click.ParamType):
    """A folder the command will write into: refused before any work when it exists as something else."""

    name = "folder"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        from pathlib import Path

        path = Path(value)
        if path.is_symlink() and not path.is_dir():
            self.fail(f"{path}: is a symbolic link that does not lead to a folder", param, ctx)
        if path.exists() and not path.is_dir():
            self.fail(f"{path}: exists and is not a folder", param, ctx)
        return value


OUTPUT_FILE = OutputFile()
OUTPUT_FOLDER = OutputFolder()
