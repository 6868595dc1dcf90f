"""Help texts: every option of every command has one, every command lists its exit codes, and ``--help`` loads
none of the heavy libraries (the command modules import them only when a command runs)."""

from __future__ import annotations

import subprocess
import sys

import click
import pytest
from click.testing import CliRunner

from elvira_pddl.cli import COMMANDS, main


def _commands() -> list[tuple[str, click.Command]]:
    ctx = click.Context(main)
    found = []
    for name in COMMANDS:
        command = main.get_command(ctx, name)
        assert command is not None
        found.append((name, command))
        if isinstance(command, click.Group):
            found += [(f"{name} {sub}", command.commands[sub]) for sub in command.commands]
    return found


COMMAND_LIST = _commands()


@pytest.mark.parametrize(("path", "command"), COMMAND_LIST, ids=[p for p, _ in COMMAND_LIST])
def test_every_option_has_help_and_the_epilog_lists_exit_codes(path, command):
    missing = [p.name for p in command.params if isinstance(p, click.Option) and not (p.help or "").strip()]
    assert not missing, f"{path}: options without help: {missing}"
    result = CliRunner().invoke(main, [*path.split(), "--help"])
    assert result.exit_code == 0
    assert "Exit codes:" in result.stdout and "  0  " in result.stdout and "  2  usage error" in result.stdout
    assert (command.help or "").strip()


def test_plan_help_lists_every_planning_exit_code():
    text = CliRunner().invoke(main, ["plan", "--help"]).stdout
    for line in ("0  solved", "1  the task is unsolvable", "3  bad input file", "4  the planner timed out",
                 "5  planner failure"):
        assert line in text


def test_help_loads_no_heavy_library():
    heavy = ("rich", "matplotlib", "networkx", "numpy", "cv2", "unified_planning", "scipy")
    script = (
        "import sys\n"
        "from click.testing import CliRunner\n"
        "from elvira_pddl.cli import main\n"
        "for args in (['--help'], ['plan', '--help'], ['export', '--help'], ['world', 'render', '--help'],\n"
        "             ['optimize', '--help'], ['simulate', '--help'], ['history', 'generate', '--help'],\n"
        "             ['anchor', 'map', '--help']):\n"
        "    assert CliRunner().invoke(main, args).exit_code == 0, args\n"
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({heavy!r})))\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=False)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"


@pytest.mark.parametrize("path", ["", "world", "anchor", "history", "tasks"])
def test_a_group_without_a_command_prints_its_help_and_exits_2(path):
    result = CliRunner().invoke(main, path.split())
    assert result.exit_code == 2
    assert result.stderr.startswith(f"Usage: {' '.join(['elvira-pddl', *path.split()])} [OPTIONS] COMMAND")
    assert "Commands:" in result.stderr and "Exit codes" in result.stderr and "elvira-pddl: error" not in result.stderr
