"""The directly written SAS+ task: its format, its agreement with Fast Downward's translator and with the PDDL
domain's state space (explored with pyperplan), and the search log parser."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from collections import deque

import pytest
from independent import pyperplan_task
from test_engines import SOLVABLE, _problem, _variant

from elvira_pddl.domains.pddl import domain_pddl, problem_pddl
from elvira_pddl.errors import BadInput
from elvira_pddl.planner import fdlog
from elvira_pddl.planner.fast_engine import LAMA_FIRST, search_string
from elvira_pddl.planner.sas import sas_text


def _operators(sas: str) -> dict[str, int]:
    """Operator name -> cost of a SAS+ file."""
    blocks = re.findall(r"begin_operator\n(.*?)\n.*?\n(-?\d+)\nend_operator", sas, re.DOTALL)
    return {name: int(cost) for name, cost in blocks}


def test_sas_layout():
    text = sas_text(SOLVABLE["holding"])
    assert text.startswith("begin_version\n3\nend_version\nbegin_metric\n1\nend_metric\n")
    assert text.endswith("\n0\n")  # no axioms
    # robot, per box loc/floor/top, hand
    assert text.count("begin_variable") == 1 + 3 * 2 + 1
    assert "move p1 p5" in _operators(text) and "stack a b p3" in _operators(text)
    assert not any(" z" in name for name in _operators(text)), "z is unreachable: nothing is grounded there"
    assert "begin_metric\n0\nend_metric" in sas_text(_variant(SOLVABLE["holding"], False))


def test_lama_first_is_fast_downwards_alias():
    from up_fast_downward.downward.driver.aliases import ALIASES

    option, alias = ALIASES["lama-first"]
    assert option == "--search"
    assert re.sub(r"\s", "", alias) == re.sub(r"\s", "", LAMA_FIRST.format(limit=""))
    assert search_string("lama-first", 2.5).endswith("reopen_closed=false, max_time=2.500)))")
    assert search_string("optimal", None) == "astar(lmcut())"
    assert search_string("astar(blind())", 1.0) == "astar(blind())"


@pytest.mark.parametrize("use_costs", [False, True], ids=["unit", "costs"])
@pytest.mark.parametrize("problem_name", list(SOLVABLE) + ["box-out-of-reach"])
def test_operators_are_those_of_fast_downwards_translator(tmp_path, problem_name, use_costs):
    if problem_name == "box-out-of-reach":
        problem = _problem("reach", boxes=["a", "b"], on_floor=[("a", "p2"), ("b", "z")], goal=[("clear", "a")],
                           use_costs=use_costs)
    else:
        problem = _variant(SOLVABLE[problem_name], use_costs)
    (tmp_path / "domain.pddl").write_text(domain_pddl(use_costs))
    (tmp_path / "problem.pddl").write_text(problem_pddl(problem))
    subprocess.run([sys.executable, "-m", "fast_downward.translate", "domain.pddl", "problem.pddl",
                    "--sas-file", "out.sas"], cwd=tmp_path, check=True, capture_output=True)
    translated = (tmp_path / "out.sas").read_text()
    assert _operators(sas_text(problem)) == _operators(translated)


def _sas_states(sas: str):
    """Explore a SAS+ task (no conditional effects) breadth-first; yield (state as PDDL facts, applicable ops)."""
    lines = sas.split("\n")
    values, operators, init, i = [], [], None, 0
    while i < len(lines):
        if lines[i] == "begin_variable":
            n = int(lines[i + 3])
            values.append(lines[i + 4:i + 4 + n])
            i += 4 + n
        elif lines[i] == "begin_state":
            init = tuple(int(v) for v in lines[i + 1:i + 1 + len(values)])
            i += 1 + len(values)
        elif lines[i] == "begin_operator":
            name, n_pre = lines[i + 1], int(lines[i + 2])
            pre = [tuple(map(int, lines[i + 3 + k].split())) for k in range(n_pre)]
            j = i + 3 + n_pre
            effects = [tuple(map(int, lines[j + 1 + k].split()))[1:] for k in range(int(lines[j]))]
            operators.append((name, pre, effects))
            i = j + 1 + len(effects)
        else:
            i += 1

    def facts(state):
        atoms = set()
        for var, val in enumerate(state):
            name = values[var][val]
            if name.startswith("Atom "):
                pred, args = re.fullmatch(r"Atom ([\w-]+)\((.*)\)", name).groups()
                atoms.add("(" + " ".join([pred] + [a for a in args.split(", ") if a]) + ")")
        return frozenset(atoms)

    seen, queue = {init}, deque([init])
    while queue:
        state = queue.popleft()
        applicable = {}
        for name, pre, effects in operators:
            if all(state[v] == x for v, x in pre) and all(p in (-1, state[v]) for v, p, _ in effects):
                succ = list(state)
                for v, _, post in effects:
                    succ[v] = post
                applicable[f"({name})"] = facts(succ)
                if tuple(succ) not in seen:
                    seen.add(tuple(succ))
                    queue.append(tuple(succ))
        yield facts(state), applicable


def _pddl_states(problem):
    task = pyperplan_task(domain_pddl(False), problem_pddl(problem))
    init = frozenset(task.initial_state)
    seen, queue = {init}, deque([init])
    while queue:
        state = queue.popleft()
        applicable = {op.name: frozenset(op.apply(state)) for op in task.operators if op.applicable(state)}
        for succ in applicable.values():
            if succ not in seen:
                seen.add(succ)
                queue.append(succ)
        yield state, applicable


@pytest.mark.parametrize("problem_name", ["buried", "stack", "holding"])
def test_sas_state_space_is_the_pddl_state_space(problem_name):
    """Same reachable states, same applicable actions, same successors (pyperplan on the PDDL text)."""
    problem = _small_map(SOLVABLE[problem_name])
    sas = dict(_sas_states(sas_text(problem)))
    pddl = dict(_pddl_states(problem))
    assert len(sas) > 50
    assert sas == pddl


def _small_map(problem):
    """The problem on a three-place map (keeps the state space small), unit costs, no goal."""
    edges = (("p1", "p2", 1), ("p2", "p3", 1), ("p3", "p1", 1))
    on_floor = tuple((b, "p3") for b, _ in problem.on_floor)
    return dataclasses.replace(problem, locations=("p1", "p2", "p3"), edges=edges, on_floor=on_floor,
                               goal=(), use_costs=False)


@pytest.mark.parametrize("on, holding, message", [
    ((("a", "b"), ("c", "b")), None, "inconsistent stacks"),
    ((("a", "b"),), "b", "held box b"),
    ((("a", "a"),), None, "inconsistent stacks"),
])
def test_inconsistent_initial_states_are_rejected(on, holding, message):
    problem = _problem("bad", boxes=["a", "b", "c"], on_floor=[("b", "p1"), ("c", "p2")], on=on, holding=holding)
    with pytest.raises(BadInput, match=message):
        sas_text(problem)


def test_bad_goal_atoms_are_rejected():
    with pytest.raises(BadInput, match="bad goal atom"):
        sas_text(_problem("bad", goal=[("box-at", "nobox", "p1")]))


SOLVED_LOG = """\
[t=0.004286s, 10544 KB] g=5, 7 evaluated, 6 expanded
[t=0.004855s, 10676 KB] Solution found!
[t=0.004912s, 10676 KB] Plan length: 13 step(s).
[t=0.004912s, 10676 KB] Plan cost: 940
[t=0.004912s, 10676 KB] Expanded 22 state(s).
[t=0.004912s, 10676 KB] Evaluated 23 state(s).
[t=0.004912s, 10676 KB] Generated 52 state(s).
[t=0.004912s, 10676 KB] Expanded until last jump: 11 state(s).
[t=0.004912s, 10676 KB] Search time: 0.001000s
[t=0.004912s, 10676 KB] Total time: 0.004912s
Solution found.
"""


def test_search_log_of_a_solved_task():
    log = fdlog.parse_search_log(SOLVED_LOG, 0)
    assert log.stats() == {"expanded": 22, "generated": 52, "evaluated": 23, "search_time_s": 0.001,
                           "total_time_s": 0.004912, "plan_cost": 940}
    assert not log.unsolvable and not log.timed_out


def test_search_log_verdicts():
    assert fdlog.parse_search_log("[t=0.1s] Completely explored state space -- no solution!\n").unsolvable
    assert fdlog.parse_search_log("", fdlog.EXIT_UNSOLVABLE).unsolvable
    stopped = fdlog.parse_search_log("[t=1.0s, 1 KB] Time limit reached. Abort search.\n", 12)
    assert stopped.timed_out and not stopped.unsolvable
    killed = fdlog.parse_search_log("[t=0.2s, 1 KB] f = 131, 1321 evaluated, 142 expanded\n", None)
    assert killed.stats() == {"expanded": 142}
    assert fdlog.parse_search_log("", fdlog.EXIT_OUT_OF_TIME).timed_out


def test_cyclic_stacks_are_rejected():
    problem = _problem("cycle", boxes=["a", "b"], on=[("a", "b"), ("b", "a")])
    with pytest.raises(BadInput, match="neither in a stack nor held"):
        sas_text(problem)
