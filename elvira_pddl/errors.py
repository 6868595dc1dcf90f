"""The project's exceptions; ``cli.py`` maps them to exit codes (see the README)."""

from __future__ import annotations


class ElviraError(Exception):
    """Base of every error the project raises on purpose; ``exit_code`` is what the CLI returns."""

    exit_code = 3


class UsageError(ElviraError):
    """The command line asks for something that makes no sense (exit 2)."""

    exit_code = 2


class OutputError(ElviraError):
    """An output the command was asked to write cannot be written there (exit 2): a folder, a device, a link,
    a read-only folder, a full device."""

    exit_code = 2


class BadInput(ElviraError):
    """An input file or value is malformed or inconsistent (exit 3)."""

    exit_code = 3


class Unsolvable(ElviraError):
    """The task has no plan (exit 1)."""

    exit_code = 1


class PlannerTimeout(ElviraError):
    """The planner ran out of time (exit 4)."""

    exit_code = 4


class PlannerFailure(ElviraError):
    """The planner crashed or returned something we cannot use (exit 5)."""

    exit_code = 5


class ClusterError(ElviraError):
    """The Dask cluster cannot be reached or went away during the run (exit 6)."""

    exit_code = 6
