"""Independent checks of plans, written without any of elvira_pddl's code.

Everything here works from PDDL *text* (as ``elvira-pddl export --no-costs`` writes it) and from the world
*JSON* (read with ``json``, not with ``elvira_pddl.world``):

* ``validate_pyperplan``: parse with pyperplan's parser, ground with pyperplan's grounder (all operators, no
  relevance pruning) and apply the ground operators one by one, checking each precondition and the goal.
* ``validate_tarski``: parse with tarski's PDDL reader, ground each plan step's schema with tarski's own
  substitution (``ground_schema_into_plain_operator_from_grounding``), check applicability with tarski's
  evaluator and progress the state with tarski's ``progress``; the goal is evaluated on the final model.
  (tarski's reachability grounder needs clingo, which is not installed, so steps are grounded one at a time.)
* ``solve_pyperplan``: pyperplan's own greedy best-first search with h^FF (or breadth-first search).
* ``world_plan_length``: metres driven by a plan, from the world JSON's connection lengths (straight-line
  distance when a connection has no length, as the world format says).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import logging
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

Step = Sequence[str]


class PlanInvalid(AssertionError):
    """An independent validator rejected a plan."""


def _step_text(step: Step) -> str:
    return "(" + " ".join(str(x).lower() for x in step) + ")"


# --------------------------------------------------------------------------- pyperplan
_PYPERPLAN_CACHE: dict[tuple[str, bool], object] = {}


def pyperplan_task(domain_text: str, problem_text: str, prune: bool = False):
    """The pyperplan ``Task`` of the PDDL texts (grounded; ``prune``: pyperplan's relevance analysis)."""
    from pyperplan.grounding import ground
    from pyperplan.pddl.parser import Parser

    key = (hashlib.sha256((domain_text + "\0" + problem_text).encode()).hexdigest(), prune)
    if key not in _PYPERPLAN_CACHE:
        parser = Parser(None)
        parser.domInput = domain_text
        domain = parser.parse_domain(read_from_file=False)
        parser.probInput = problem_text
        problem = parser.parse_problem(domain, read_from_file=False)
        logging.disable(logging.CRITICAL)
        try:
            task = ground(problem, remove_statics_from_initial_state=True, remove_irrelevant_operators=prune)
        finally:
            logging.disable(logging.NOTSET)
        _PYPERPLAN_CACHE[key] = task
    return _PYPERPLAN_CACHE[key]


def validate_pyperplan(domain_text: str, problem_text: str, plan: Iterable[Step]) -> frozenset:
    """Apply ``plan`` with pyperplan's ground operators; ``PlanInvalid`` on the first problem. Returns the final state."""
    task = pyperplan_task(domain_text, problem_text)
    operators = {op.name: op for op in task.operators}
    state = frozenset(task.initial_state)
    for i, step in enumerate(plan, start=1):
        name = _step_text(step)
        op = operators.get(name)
        if op is None:
            raise PlanInvalid(f"step {i} {name}: no such ground operator (unknown object, wrong arity or a "
                              f"static precondition such as connected is false)")
        missing = sorted(op.preconditions - state)
        if missing:
            raise PlanInvalid(f"step {i} {name}: preconditions {missing} do not hold")
        state = op.apply(state)
    missing_goal = sorted(task.goals - state)
    if missing_goal:
        raise PlanInvalid(f"goal atoms {missing_goal} do not hold at the end of the plan")
    return state


def solve_pyperplan(domain_text: str, problem_text: str, search: str = "gbf") -> list[tuple[str, ...]] | None:
    """A plan by pyperplan's own search (``gbf``: greedy best-first with h^FF; ``bfs``: breadth-first); None if none."""
    from pyperplan.heuristics.relaxation import hFFHeuristic
    from pyperplan.search import breadth_first_search, greedy_best_first_search

    task = pyperplan_task(domain_text, problem_text, prune=True)
    logging.disable(logging.CRITICAL)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            if search == "bfs":
                ops = breadth_first_search(task)
            else:
                ops = greedy_best_first_search(task, hFFHeuristic(task))
    finally:
        logging.disable(logging.NOTSET)
    if ops is None:
        return None
    return [tuple(op.name[1:-1].split()) for op in ops]


# --------------------------------------------------------------------------- tarski
_TARSKI_CACHE: dict[str, object] = {}


def tarski_problem(domain_text: str, problem_text: str):
    """The tarski problem of the PDDL texts (tarski's own ANTLR-based reader; parsed once per text).

    Validation never changes the problem: ``progress`` works on a deep copy of the state.
    """
    from tarski.io import PDDLReader

    key = hashlib.sha256((domain_text + "\0" + problem_text).encode()).hexdigest()
    if key not in _TARSKI_CACHE:
        reader = PDDLReader(raise_on_error=True)
        reader.parse_domain_string(domain_text)
        _TARSKI_CACHE[key] = reader.parse_instance_string(problem_text)
    return _TARSKI_CACHE[key]


def validate_tarski(domain_text: str, problem_text: str, plan: Iterable[Step]):
    """Apply ``plan`` with tarski's grounding and progression; ``PlanInvalid`` on the first problem."""
    from tarski.evaluators.simple import evaluate
    from tarski.search.operations import is_applicable, progress
    from tarski.syntax.transform.action_grounding import ground_schema_into_plain_operator_from_grounding

    problem = tarski_problem(domain_text, problem_text)
    lang = problem.language
    state = problem.init
    for i, step in enumerate(plan, start=1):
        name, *args = [str(x).lower() for x in step]
        try:
            action = problem.get_action(name)
        except Exception as exc:  # noqa: BLE001 - tarski raises its own error types
            raise PlanInvalid(f"step {i} {_step_text(step)}: unknown action ({exc})") from None
        if len(args) != len(action.parameters):
            raise PlanInvalid(f"step {i} {_step_text(step)}: {name} takes {len(action.parameters)} arguments")
        constants = []
        for arg, param in zip(args, action.parameters):
            try:
                c = lang.get_constant(arg)
            except Exception:  # noqa: BLE001
                raise PlanInvalid(f"step {i} {_step_text(step)}: unknown object {arg}") from None
            if not lang.is_subtype(c.sort, param.sort):
                raise PlanInvalid(f"step {i} {_step_text(step)}: {arg} is a {c.sort.name}, not a {param.sort.name}")
            constants.append(c)
        op = ground_schema_into_plain_operator_from_grounding(action, constants)
        if not is_applicable(state, op):
            raise PlanInvalid(f"step {i} {_step_text(step)}: not applicable (tarski)")
        state = progress(state, op)
    if not evaluate(problem.goal, state):
        raise PlanInvalid("the goal does not hold at the end of the plan (tarski)")
    return state


# --------------------------------------------------------------------------- both, and plan lengths
def validate_independently(domain_text: str, problem_text: str, plan: Iterable[Step], tarski: bool = True) -> None:
    """Both independent validators (tarski optional: it is slower on big problems)."""
    steps = [tuple(s) for s in plan]
    validate_pyperplan(domain_text, problem_text, steps)
    if tarski:
        validate_tarski(domain_text, problem_text, steps)


def read_export(out_dir: str | Path) -> tuple[str, str, dict[str, str]]:
    """domain.pddl, problem.pddl and names.json (PDDL name -> world id) of an export folder."""
    out = Path(out_dir)
    names = json.loads((out / "names.json").read_text()) if (out / "names.json").exists() else {}
    return (out / "domain.pddl").read_text(), (out / "problem.pddl").read_text(), names


def plan_to_names(plan: Iterable[Step], names: dict[str, str]) -> list[tuple[str, ...]]:
    """A plan in world ids -> PDDL names, with the export's names.json (PDDL name -> world id)."""
    to_name = {v: k for k, v in names.items()}
    return [(step[0], *(to_name.get(x, x) for x in step[1:])) for step in plan]


def world_edge_lengths(world_json: dict) -> dict[frozenset, float]:
    """Undirected edge -> length in metres, straight from the world JSON."""
    places = {p["id"]: p for p in world_json["places"]}
    lengths = {}
    for c in world_json["connections"]:
        if "length" in c:
            length = float(c["length"])
        else:
            a, b = places[c["a"]], places[c["b"]]
            length = math.dist((a["x"], a["y"]), (b["x"], b["y"]))
        lengths[frozenset((c["a"], c["b"]))] = length
    return lengths


def world_plan_length(world_json: dict, plan: Iterable[Step]) -> float:
    """Metres driven by a world-id plan (sum of the lengths of its moves)."""
    lengths = world_edge_lengths(world_json)
    return sum(lengths[frozenset((s[1], s[2]))] for s in plan if s[0] == "move")


def simulate_world_plan(world_json: dict, plan: Iterable[Step], goal: Iterable[Sequence[str]]) -> None:
    """A third, tiny, direct check in world ids (from the world JSON): robot position, stacks, goal atoms."""
    edges = world_edge_lengths(world_json)
    robot = world_json["robot"]
    on = {b["id"]: b["on"] for b in world_json.get("boxes", []) if "on" in b}
    floor = {b["id"]: b["at"] for b in world_json.get("boxes", []) if "at" in b}
    holding = None

    def place_of(box: str) -> str | None:
        while box in on:
            box = on[box]
        return floor.get(box)

    def clear(box: str) -> bool:
        return box not in on.values() and holding != box

    arity = {"move": 2, "pick-up": 2, "put-down": 2, "stack": 3, "unstack": 3}
    for i, (name, *args) in enumerate(plan, start=1):
        where = f"step {i} ({name} {' '.join(args)})"
        if arity.get(name) != len(args):
            raise PlanInvalid(f"{where}: unknown action or wrong number of arguments")
        if name == "move":
            if robot != args[0] or frozenset(args) not in edges:
                raise PlanInvalid(f"{where}: robot at {robot}, or no connection")
            robot = args[1]
        elif name == "pick-up":
            b, loc = args
            if holding or robot != loc or b not in floor or floor[b] != loc or not clear(b):
                raise PlanInvalid(f"{where}: not applicable")
            del floor[b]
            holding = b
        elif name == "put-down":
            b, loc = args
            if holding != b or robot != loc:
                raise PlanInvalid(f"{where}: not applicable")
            floor[b], holding = loc, None
        elif name == "stack":
            b, u, loc = args
            if holding != b or robot != loc or not clear(u) or place_of(u) != loc:
                raise PlanInvalid(f"{where}: not applicable")
            on[b], holding = u, None
        elif name == "unstack":
            b, u, loc = args
            if holding or robot != loc or on.get(b) != u or not clear(b) or place_of(b) != loc:
                raise PlanInvalid(f"{where}: not applicable")
            del on[b]
            holding = b
        else:
            raise PlanInvalid(f"{where}: unknown action")
    for pred, *args in goal:
        if pred == "robot-at":
            ok = robot == args[0]
        elif pred == "box-at":
            ok = place_of(args[0]) == args[1]
        elif pred == "on":
            ok = on.get(args[0]) == args[1]
        elif pred == "on-floor":
            ok = args[0] in floor
        elif pred == "clear":
            ok = clear(args[0])
        elif pred == "holding":
            ok = holding == args[0]
        elif pred == "hand-empty":
            ok = holding is None
        else:
            raise PlanInvalid(f"unknown goal predicate {pred}")
        if not ok:
            raise PlanInvalid(f"goal atom ({pred} {' '.join(args)}) does not hold")
