"""Running the command line in-process for the user-facing test suites, and the check of a one-line error."""

from __future__ import annotations

from click.testing import CliRunner

from elvira_pddl.cli import main


def run(args: list[object]) -> tuple[int, str, str]:
    """``elvira-pddl ARGS`` in this process: exit code, stdout, stderr."""
    result = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def one_line(code: int, err: str, expected: int) -> str:
    """The one line of a command's error, after checking the exit code is ``expected`` and stderr has only it."""
    assert code == expected, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("elvira-pddl: error: "), err
    return lines[0]
