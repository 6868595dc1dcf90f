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

The last section gives the checks the tests share, one call per accepted plan. They take the PDDL text from
the project's exporter (``export_pddl``: the text *is* the problem a plan claims to solve) and leave the verdict
to the validators above, never to the project's simulator or planner:

* ``check_problem_plan``: a plan of a ``PlanningProblem`` (engines, portfolios, reordering, improvement),
  applied by pyperplan (and tarski on request) to the problem's STRIPS export.
* ``check_world_plan``: a world-id plan of a goal (flat planning, HPWA, the GA's and life-long runs' plans, the
  CLI's ``plan --json``), applied to the FULL ground problem (all places, all boxes, level 0, as
  ``export WORLD --goal ... --no-costs`` writes it) by pyperplan and tarski, and simulated in world ids from the
  world JSON; with ``cost``, the metres the plan drives must be that cost; ``checked_planner`` wraps a
  ``(world, goal) -> plan`` planner (a robot's missions) so that each plan it gives is checked so. (A world too big to ground whole is
  checked on the plan's scope, as ``plans.check`` restricts it; the simulation still runs on the whole world.)
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import logging
import math
from collections.abc import Callable, Iterable, Sequence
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


# --------------------------------------------------------------------------- the shared checks of accepted plans
#: above this many ground operators pyperplan's full grounding takes over a fifth of a second (once per world and
#: goal): a world's plan is then checked on its scope, a ``PlanningProblem``'s plan by tarski (which grounds only
#: the plan's steps)
PYPERPLAN_MAX_OPERATORS = 20_000
_EXPORT_CACHE: dict[str, tuple[str, str, dict[str, str]]] = {}


def strips_texts(problem) -> tuple[str, str]:
    """The domain and problem texts of a ``PlanningProblem`` in the STRIPS profile (validity ignores costs)."""
    from dataclasses import replace

    from elvira_pddl.domains.pddl import PddlProfile, export_pddl

    return export_pddl(replace(problem, use_costs=False), PddlProfile.STRIPS)


def _operator_estimate(n_locations: int, n_edges: int, n_boxes: int) -> int:
    return 2 * n_edges + 2 * n_boxes * n_locations + 2 * n_boxes * n_boxes * n_locations


def check_problem_plan(problem, plan: Iterable[Step], tarski: bool = False) -> None:
    """``plan`` (PDDL names) solves ``problem`` (a ``PlanningProblem``): pyperplan on its STRIPS export, tarski
    as well with ``tarski`` (or instead, when the problem is too big to ground whole)."""
    steps = [tuple(s) for s in plan]
    domain, text = strips_texts(problem)
    grounded = _operator_estimate(len(problem.locations), len(problem.edges), len(problem.boxes))
    big = grounded > PYPERPLAN_MAX_OPERATORS
    if not big:
        validate_pyperplan(domain, text, steps)
    if tarski or big:
        validate_tarski(domain, text, steps)


def full_export(world, goal: Iterable[Sequence[str]]) -> tuple[str, str, dict[str, str]]:
    """The FULL ground STRIPS export of ``goal`` on ``world`` (all places, all boxes, level 0) and its names
    (PDDL name -> world id), as ``export WORLD --goal ... --no-costs`` writes them; once per world and goal."""
    from elvira_pddl.domains.compile import compile_ground

    atoms = tuple(tuple(str(x) for x in a) for a in goal)
    key = hashlib.sha256(json.dumps([world.to_dict(), atoms], sort_keys=True).encode()).hexdigest()
    if key not in _EXPORT_CACHE:
        compiled = compile_ground(world, atoms, use_costs=False)
        _EXPORT_CACHE[key] = (*strips_texts(compiled.problem), dict(compiled.to_id))
    return _EXPORT_CACHE[key]


def scope_export(world, goal: Iterable[Sequence[str]], plan: Sequence[Step]) -> tuple[str, str, dict[str, str]]:
    """The STRIPS export of the ground problem restricted to the plan's scope (``plans.check.scope_problem``: the
    places and stacks the plan and the goal name; the same verdict as the full problem), for worlds too big to
    ground whole."""
    from elvira_pddl.domains.semantics import InvalidPlan
    from elvira_pddl.plans.check import scope_problem

    try:
        scoped = scope_problem(world, [tuple(a) for a in goal], [tuple(s) for s in plan])
    except InvalidPlan as exc:  # a step that names no action or object of the world has no scope
        raise PlanInvalid(str(exc)) from None
    return (*strips_texts(scoped.problem), dict(scoped.to_id))


def check_world_plan(world, goal: Iterable[Sequence[str]], plan: Iterable[Step], cost: float | None = None,
                     tarski: bool = False) -> None:
    """``plan`` (world ids) reaches ``goal`` from ``world``'s state: pyperplan (and tarski with ``tarski``) on
    the full ground export, and a direct simulation from the world JSON; with ``cost``, the plan drives that
    many metres. A world too big for pyperplan's full grounding is checked on the plan's scope instead
    (``scope_export``); the simulation always runs on the whole world."""
    goal = [tuple(a) for a in goal]
    steps = [tuple(s) for s in plan]
    world_json = json.loads(json.dumps(world.to_dict()))
    big = _operator_estimate(len(world_json["places"]), len(world_json["connections"]),
                             len(world_json.get("boxes", []))) > PYPERPLAN_MAX_OPERATORS
    domain, problem, names = scope_export(world, goal, steps) if big else full_export(world, goal)
    in_names = plan_to_names(steps, names)
    validate_pyperplan(domain, problem, in_names)
    if tarski:
        validate_tarski(domain, problem, in_names)
    simulate_world_plan(world_json, steps, goal)
    if cost is not None:
        driven = world_plan_length(world_json, steps)
        if not math.isclose(cost, driven, rel_tol=1e-9, abs_tol=1e-3):
            raise PlanInvalid(f"the reported cost {cost} is not the {driven} metres the plan drives")


def checked_planner(planner: Callable, checked: list | None = None) -> Callable:
    """A ``(world, goal) -> plan | None`` planner whose every plan is checked independently on the world and
    goal it was asked for (appended to ``checked`` when given)."""
    def plan(world, goal):
        found = planner(world, goal)
        if found is not None:
            check_world_plan(world, goal, found)
            if checked is not None:
                checked.append(found)
        return found

    return plan
