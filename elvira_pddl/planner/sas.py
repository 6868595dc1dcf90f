"""The box domain's ``PlanningProblem`` as a SAS+ task (``SasTask``), and its Fast Downward text form.

The boxnav domain is fixed, so the translator is skipped: ``sas_task`` builds the task every engine solves (Fast
Downward's ``downward`` binary from ``sas_text``, which renders the same task as ``sastask.sas_task_text`` would,
from cached pieces; the in-process engine has the same task built in the compiled extension from its numbers,
``planner.boxtask``, on this module's ``Numbering``, ``task_numbers`` and ``MapPart``). The variables are the
ones Fast Downward's own invariant synthesis finds for this domain:

* ``robot``: one value per location (``robot-at``);
* per box ``b``: ``loc(b)`` = ``box-at(b, l)`` for each location, or ``holding(b)``;
  ``floor(b)`` = ``on-floor(b)`` or not; ``top(b)`` = ``clear(b)``, ``on(x, b)`` for each other box ``x``, or
  none of those (``b`` is held);
* ``hand`` = ``hand-empty`` or not;
* when some goal atom can never hold (``on(b, b)``, two values of one variable), a last variable
  ``impossible-goal`` that no operator changes, with its goal value unreachable.

On states reachable from a consistent initial state this is the PDDL domain exactly (``box-at`` holds for every
box of a stack, ``clear``/``on`` on a box exclude each other, a held box is in no stack). Operators are grounded
only for locations in the robot's connected component and boxes it can reach; operator names are the PDDL
actions (``move a b``), so ``sas_plan`` lines are the plan. The variables, mutexes and their text depend only on
the map and box set, the operators (and their text) on the component, boxes and sites: both are cached, and a
cached operator set is the same tuple object on every hit (engines may cache their compiled form by identity).
What depends on the map alone (the location numbering, components, move costs, the robot's and each box's
location value names, each component's move operators) is cached a level below, keyed by the map's content
(locations, edges, costs flag), so every box set on one map shares it: HPWA's abstract level is one map across a
world's tasks, flat planning's ground level too. The mutex groups depend only on the numbers of locations and
boxes and are cached by those.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

from elvira_pddl.domains.problem import MANIPULATION_COST, Atom, PlanningProblem
from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import component_labels
from elvira_pddl.planner.native import _search
from elvira_pddl.planner.sastask import SasOperator, SasTask, operator_text

#: variable index of the robot; box ``i`` has ``loc`` at ``1 + 3 i``, ``floor`` at ``2 + 3 i``, ``top`` at ``3 + 3 i``
ROBOT_VAR = 0
#: values of ``floor(b)`` and ``hand``
TRUE, FALSE = 0, 1
#: value of ``top(b)`` meaning ``clear(b)``
CLEAR = 0


@dataclass(frozen=True, eq=False)
class Numbering:
    """The variable and value numbering of one map and box set: what a search needs of a layout (the in-process
    engine's ``boxtask`` builds its task from it alone, without the value names)."""

    locations: tuple[str, ...]
    boxes: tuple[str, ...]
    loc_index: dict[str, int]
    box_index: dict[str, int]
    component: dict[str, int]

    def loc_var(self, box: str) -> int:
        return 1 + 3 * self.box_index[box]

    def floor_var(self, box: str) -> int:
        return 2 + 3 * self.box_index[box]

    def top_var(self, box: str) -> int:
        return 3 + 3 * self.box_index[box]

    @property
    def hand_var(self) -> int:
        return 1 + 3 * len(self.boxes)

    @property
    def impossible_var(self) -> int:
        return 2 + 3 * len(self.boxes)

    @property
    def held(self) -> int:
        """The value of ``loc(b)`` meaning ``holding(b)``."""
        return len(self.locations)

    @property
    def top_none(self) -> int:
        """The value of ``top(b)`` meaning neither clear nor under a box."""
        return len(self.boxes)

    def on_value(self, box: str, under: str) -> int:
        """The value of ``top(under)`` meaning ``on(box, under)`` (boxes other than ``under``, in order)."""
        i, j = self.box_index[box], self.box_index[under]
        return 1 + i - (i > j)


@dataclass(frozen=True, eq=False)
class SasLayout(Numbering):
    """Variable numbering for one map and box set (shared by every task on them), and the text of its variables
    and mutexes for Fast Downward, rendered on first use (the in-process engine never needs it)."""

    #: directed move -> cost (the edge's cost with action costs, else 1)
    move_costs: dict[tuple[str, str], int]
    manipulation_cost: int
    #: the base variables' value names and names (the impossible-goal variable is added per task)
    variable_values: tuple[tuple[str, ...], ...]
    variable_names: tuple[str, ...]
    use_costs: bool
    #: the map's share of the layout (its move operators are cached there)
    map_part: MapPart

    @cached_property
    def mutex_groups(self) -> tuple[tuple[tuple[int, int], ...], ...]:
        # they depend only on how many locations and boxes there are
        shape = (len(self.locations), len(self.boxes))
        hit = _MUTEX_CACHE.get(shape)
        if hit is None:
            if len(_MUTEX_CACHE) >= _MUTEX_CACHE_SIZE:
                _MUTEX_CACHE.clear()
            hit = _MUTEX_CACHE[shape] = _mutex_groups(self)
        return hit

    @cached_property
    def header(self) -> str:
        return f"begin_version\n3\nend_version\nbegin_metric\n{int(self.use_costs)}\nend_metric\n"

    @cached_property
    def variables(self) -> str:
        return "".join(_variable(name, vals) for name, vals in zip(self.variable_names, self.variable_values))

    @property
    def impossible_variable(self) -> str:
        return _IMPOSSIBLE_TEXT

    @cached_property
    def mutexes(self) -> str:
        return _mutex_text(self.mutex_groups)


#: name and values of the variable added when some goal atom can never hold
IMPOSSIBLE_VARIABLE = ("impossible-goal", ("NegatedAtom impossible-goal()", "Atom impossible-goal()"))


def _variable(name: str, values: tuple[str, ...]) -> str:
    return f"begin_variable\n{name}\n-1\n{len(values)}\n" + "\n".join(values) + "\nend_variable\n"


_IMPOSSIBLE_TEXT = _variable(*IMPOSSIBLE_VARIABLE)


def _components(locations: tuple[str, ...], loc_index: dict[str, int],
                edges: tuple[tuple[str, str, int], ...]) -> dict[str, int]:
    """Location -> id of its connected component over the undirected edges; ids numbered in the order of each
    component's first location."""
    labels = component_labels(len(locations), [(loc_index[a], loc_index[b]) for a, b, _ in edges])
    if labels and labels.count(labels[0]) == len(labels):  # connected (HPWA's subproblems are)
        return dict.fromkeys(locations, 0)
    ids: dict[int, int] = {}
    return {loc: ids.setdefault(label, len(ids)) for loc, label in zip(locations, labels)}


_MUTEX_CACHE: dict[tuple[int, int], tuple[tuple[tuple[int, int], ...], ...]] = {}
_MUTEX_CACHE_SIZE = 256


def _mutex_groups(layout: SasLayout) -> tuple[tuple[tuple[int, int], ...], ...]:
    """The invariants the variables do not capture, as mutex groups (they guide Fast Downward's heuristics)."""
    boxes, held = layout.boxes, layout.held
    groups: list[tuple[tuple[int, int], ...]] = []
    for b in boxes:
        # b is held, or clear, or under exactly one box
        groups.append(((layout.loc_var(b), held),) + tuple((layout.top_var(b), v) for v in range(len(boxes))))
        # b is held, on the floor, or on exactly one box
        groups.append(((layout.loc_var(b), held), (layout.floor_var(b), TRUE))
                      + tuple((layout.top_var(u), layout.on_value(b, u)) for u in boxes if u != b))
    groups.append(((layout.hand_var, TRUE),) + tuple((layout.loc_var(b), held) for b in boxes))
    return tuple(groups)


def _mutex_text(groups: tuple[tuple[tuple[int, int], ...], ...]) -> str:
    text = [f"{len(groups)}\n"]
    for group in groups:
        text.append(f"begin_mutex_group\n{len(group)}\n")
        text.extend(f"{var} {val}\n" for var, val in group)
        text.append("end_mutex_group\n")
    return "".join(text)


class DeadlineReached(Exception):
    """Writing the task took longer than the caller's time limit."""


def _check(deadline: float | None) -> None:
    """``DeadlineReached`` once ``time.perf_counter()`` has passed ``deadline`` (None: never)."""
    if deadline is not None and time.perf_counter() > deadline:
        raise DeadlineReached


#: a bounded run of work between two deadline checks (operators, edges)
_CHUNK = 4096


@dataclass(eq=False)
class MapPart:
    """What a layout takes from its map alone, shared by the layouts of every box set on that map: location
    numbering, components, the directed moves, and (filled on first use) the move costs, the robot's and each
    box's location value names and each component's move operators."""

    locations: tuple[str, ...]
    loc_index: dict[str, int]
    #: the directed moves, flat (from, to, cost) location indices, in the order of ``move_costs``
    flat_moves: tuple[int, ...]
    #: each location's component id (None: the map is connected)
    labels: list[int] | None
    #: how many components there are
    components: int = 1
    box_values: dict[str, tuple[str, ...]] = field(default_factory=dict)
    moves: dict[int, tuple[SasOperator, ...]] = field(default_factory=dict)
    #: per component, its moves in the order of ``moves``: (from, to, cost) location indices, flat
    move_numbers: dict[int, tuple[int, ...]] = field(default_factory=dict)
    _robot_values: tuple[str, ...] | None = None
    _component: dict[str, int] | None = None
    _move_costs: dict[tuple[str, str], int] | None = None

    @property
    def component(self) -> dict[str, int]:
        """Location -> id of its connected component; ids numbered in the order of each component's first
        location."""
        if self._component is None:
            self._component = (dict.fromkeys(self.locations, 0) if self.labels is None
                               else dict(zip(self.locations, self.labels)))
        return self._component

    @property
    def move_costs(self) -> dict[tuple[str, str], int]:
        """Directed move -> cost (the edge's cost with action costs, else 1)."""
        if self._move_costs is None:
            loc, flat = self.locations, self.flat_moves
            self._move_costs = {(loc[flat[i]], loc[flat[i + 1]]): flat[i + 2] for i in range(0, len(flat), 3)}
        return self._move_costs

    @property
    def robot_values(self) -> tuple[str, ...]:
        """The value names of ``robot`` (rendered on first use)."""
        if self._robot_values is None:
            self._robot_values = tuple([f"Atom robot-at({loc})" for loc in self.locations])
        return self._robot_values

    def moves_of(self, component: int) -> tuple[int, ...]:
        """The moves within ``component``, in the order of its move operators (``_move_operators``): their
        (from, to, cost) location indices, flat."""
        if self.labels is None:
            return self.flat_moves
        hit = self.move_numbers.get(component)
        if hit is None:
            flat, labels = self.flat_moves, self.labels
            hit = self.move_numbers[component] = tuple(
                x for i in range(0, len(flat), 3) if labels[flat[i]] == component for x in flat[i:i + 3])
        return hit

    def loc_values(self, box: str) -> tuple[str, ...]:
        """The value names of ``loc(box)``: at each location, then held."""
        hit = self.box_values.get(box)
        if hit is None:
            hit = self.box_values[box] = tuple([f"Atom box-at({box}, {loc})" for loc in self.locations]
                                               + [f"Atom holding({box})"])
        return hit


def _map_numbers(locations: tuple[str, ...], edges: tuple[tuple[str, str, int], ...],
                 use_costs: bool) -> tuple[dict[str, int], tuple[int, ...], list[int] | None, int]:
    """``_search.map_numbers`` in Python (where the extension is not built): the location numbering, the
    directed moves (flat), the component labels (None: connected) and how many components there are."""
    if len(set(locations)) != len(locations):
        raise BadInput("duplicate location or box names")
    loc_index = {loc: i for i, loc in enumerate(locations)}
    move_costs: dict[tuple[int, int], int] = {}
    for a, b, cost in edges:
        if a not in loc_index or b not in loc_index:
            raise BadInput(f"edge ({a}, {b}) has an unknown location")
        if a != b:
            ia, ib = loc_index[a], loc_index[b]
            move_costs[(ia, ib)] = move_costs[(ib, ia)] = cost if use_costs else 1
    flat = tuple(x for (a, b), cost in move_costs.items() for x in (a, b, cost))
    component = _components(locations, loc_index, edges)
    if not component or all(c == 0 for c in component.values()):
        return loc_index, flat, None, 1
    return loc_index, flat, [component[loc] for loc in locations], 1 + max(component.values())


def _map_part(locations: tuple[str, ...], edges: tuple[tuple[str, str, int], ...], use_costs: bool,
              deadline: float | None = None) -> MapPart:
    if _search is None:
        loc_index, flat, labels, count = _map_numbers(locations, edges, use_costs)
    else:
        try:
            loc_index, flat, labels, count = _search.map_numbers(tuple(locations), tuple(edges), use_costs)
        except KeyError:
            raise BadInput("duplicate location or box names") from None
        except LookupError as exc:
            raise BadInput(str(exc)) from None
        except (TypeError, ValueError) as exc:
            raise BadInput(f"bad edges: {exc}") from None
    _check(deadline)
    return MapPart(locations, loc_index, flat, labels, count)


_MAP_CACHE: dict[tuple, MapPart] = {}
_MAP_CACHE_SIZE = 64
#: the same cache by the identity of the locations and edges tuples (a problem compiler that reuses its tuples,
#: as ``domains.compile`` does for the node sets it meets again, is spared hashing them): id pair -> (the tuples,
#: the part), the tuples kept so that the ids stay theirs
_MAP_BY_ID: dict[tuple[int, int, bool], tuple[tuple, tuple, MapPart]] = {}


def map_part(locations: tuple[str, ...], edges: tuple[tuple[str, str, int], ...], use_costs: bool,
             deadline: float | None = None) -> MapPart:
    """What a task takes from its map alone, from a bounded cache (the deadline is not part of the key; nothing
    is cached when it passes): ``BadInput`` for duplicate locations or an edge with an unknown location,
    ``DeadlineReached`` once ``deadline`` passes."""
    id_key = (id(locations), id(edges), use_costs)
    seen = _MAP_BY_ID.get(id_key)
    if seen is not None and seen[0] is locations and seen[1] is edges:
        return seen[2]
    key = (locations, edges, use_costs)
    hit = _MAP_CACHE.get(key)
    if hit is None:
        hit = _map_part(locations, edges, use_costs, deadline)
        if len(_MAP_CACHE) >= _MAP_CACHE_SIZE:
            _MAP_CACHE.clear()
        _MAP_CACHE[key] = hit
    if len(_MAP_BY_ID) >= _MAP_CACHE_SIZE:
        _MAP_BY_ID.clear()
    _MAP_BY_ID[id_key] = (locations, edges, hit)
    return hit


def _layout(locations: tuple[str, ...], edges: tuple[tuple[str, str, int], ...], boxes: tuple[str, ...],
            use_costs: bool, deadline: float | None = None) -> SasLayout:
    if len(set(boxes)) != len(boxes):
        raise BadInput("duplicate location or box names")
    part = map_part(locations, edges, use_costs, deadline)
    box_index = {b: i for i, b in enumerate(boxes)}
    names = ["robot"]
    values = [part.robot_values]
    for b in boxes:
        _check(deadline)
        names += [f"loc-{b}", f"floor-{b}", f"top-{b}"]
        values.append(part.loc_values(b))
        values.append((f"Atom on-floor({b})", f"NegatedAtom on-floor({b})"))
        values.append((f"Atom clear({b})",) + tuple(f"Atom on({x}, {b})" for x in boxes if x != b)
                      + ("<none of those>",))
    names.append("hand")
    values.append(("Atom hand-empty()", "NegatedAtom hand-empty()"))
    _check(deadline)
    return SasLayout(
        locations=locations,
        boxes=boxes,
        loc_index=part.loc_index,
        box_index=box_index,
        component=part.component,
        move_costs=part.move_costs,
        manipulation_cost=MANIPULATION_COST if use_costs else 1,
        variable_values=tuple(values),
        variable_names=tuple(names),
        use_costs=use_costs,
        map_part=part,
    )


_LAYOUT_CACHE: dict[tuple, SasLayout] = {}
_LAYOUT_CACHE_SIZE = 64


def layout_for(problem: PlanningProblem, deadline: float | None = None) -> SasLayout:
    """The (cached) layout of the problem's map and boxes; ``DeadlineReached`` if building it passes
    ``deadline`` (nothing is cached then)."""
    key = (problem.locations, problem.edges, problem.boxes, problem.use_costs)
    hit = _LAYOUT_CACHE.get(key)
    if hit is None:
        hit = _layout(*key, deadline=deadline)
        if len(_LAYOUT_CACHE) >= _LAYOUT_CACHE_SIZE:
            _LAYOUT_CACHE.clear()
        _LAYOUT_CACHE[key] = hit
    return hit


@dataclass(eq=False)
class OperatorSet:
    """The operators usable from one component on some boxes (and sites), and their text, rendered once."""

    operators: tuple[SasOperator, ...]
    _text: str | None = None

    def text(self, deadline: float | None = None) -> str:
        """The operators in the translator's format (``DeadlineReached`` if rendering passes ``deadline``)."""
        if self._text is None:
            ops, parts = self.operators, []
            for start in range(0, len(ops), _CHUNK):
                _check(deadline)
                parts.append("".join(map(operator_text, ops[start:start + _CHUNK])))
            self._text = "".join(parts)
        return self._text


_OPERATOR_CACHE: dict[tuple, OperatorSet] = {}
_OPERATOR_CACHE_SIZE = 256


def clear_caches() -> None:
    """Forget the cached layouts and operator sets (benchmarks measuring first calls use this)."""
    _LAYOUT_CACHE.clear()
    _MAP_CACHE.clear()
    _MAP_BY_ID.clear()
    _MUTEX_CACHE.clear()
    _OPERATOR_CACHE.clear()


def _cached_operators(layout: SasLayout, component: int, movable: tuple[str, ...],
                      sites: tuple[str, ...] | None, deadline: float | None) -> OperatorSet:
    """``_operators`` with a bounded cache (the deadline is not part of the key)."""
    key = (layout, component, movable, sites)
    hit = _OPERATOR_CACHE.get(key)
    if hit is None:
        hit = OperatorSet(_operators(layout, component, movable, sites, deadline))
        if len(_OPERATOR_CACHE) >= _OPERATOR_CACHE_SIZE:
            _OPERATOR_CACHE.clear()
        _OPERATOR_CACHE[key] = hit
    return hit


def _move_operators(part: MapPart, component: int, deadline: float | None) -> tuple[SasOperator, ...]:
    """The move operators within ``component`` of a map (cached in ``part``; ``DeadlineReached`` as
    ``_operators``, nothing cached then)."""
    hit = part.moves.get(component)
    if hit is not None:
        return hit
    make, op, li, where = tuple.__new__, SasOperator, part.loc_index, part.component
    moves = list(part.move_costs.items())
    if part.components > 1:
        moves = [move for move in moves if where[move[0][0]] == component]
    ops: list[SasOperator] = []
    for start in range(0, len(moves), _CHUNK):
        _check(deadline)
        ops += [make(op, (f"move {a} {b}", (), ((ROBOT_VAR, li[a], li[b]),), cost))
                for (a, b), cost in moves[start:start + _CHUNK]]
    hit = part.moves[component] = tuple(ops)
    return hit


def _operators(layout: SasLayout, component: int, movable: tuple[str, ...],
               sites: tuple[str, ...] | None = None, deadline: float | None = None) -> tuple[SasOperator, ...]:
    """The operators usable from ``component`` on the ``movable`` boxes, with manipulation only at ``sites``
    when given.

    Raises ``DeadlineReached`` once ``time.perf_counter()`` passes ``deadline`` (checked per location).
    """
    op = SasOperator
    make = tuple.__new__  # SasOperator(...) without the named tuple's Python-level __new__: same object
    li = layout.loc_index
    ops = list(_move_operators(layout.map_part, component, deadline))
    places = manipulation_places(layout, component, sites)
    held, none, hand, m = layout.held, layout.top_none, layout.hand_var, layout.manipulation_cost
    # the effects that do not depend on the location, per box and per pair of boxes
    boxes = []
    for b in movable:
        lv, fv, tv = layout.loc_var(b), layout.floor_var(b), layout.top_var(b)
        pairs = [(u, layout.loc_var(u), (layout.top_var(u), CLEAR, layout.on_value(b, u)),
                  (layout.top_var(u), layout.on_value(b, u), CLEAR)) for u in movable if u != b]
        boxes.append((b, lv, ((fv, TRUE, FALSE), (tv, CLEAR, none), (hand, TRUE, FALSE)),
                      ((fv, -1, TRUE), (tv, -1, CLEAR), (hand, -1, TRUE)),
                      ((tv, -1, CLEAR), (hand, -1, TRUE)), ((tv, CLEAR, none), (hand, TRUE, FALSE)), pairs))
    for loc in places:
        _check(deadline)
        il = li[loc]
        at = ((ROBOT_VAR, il),)
        for b, lv, pick, put, stack, unstack, pairs in boxes:
            take, leave = (lv, il, held), (lv, held, il)
            ops.append(make(op, (f"pick-up {b} {loc}", at, (take, *pick), m)))
            ops.append(make(op, (f"put-down {b} {loc}", at, (leave, *put), m)))
            for u, lu, onto, off in pairs:
                ops.append(make(op, (f"stack {b} {u} {loc}", ((ROBOT_VAR, il), (lu, il)),
                                     (leave, onto, *stack), m)))
                ops.append(make(op, (f"unstack {b} {u} {loc}", at, (take, off, *unstack), m)))
    return tuple(ops)


def initial_state(problem: PlanningProblem, layout: Numbering) -> tuple[list[int], dict[str, str]]:
    """The initial values of the base variables and each box's location (``held`` boxes left out)."""
    location = problem.box_location()
    floor = dict(problem.on_floor)
    on_top: dict[str, str] = {}
    for box, under in problem.on:
        if under in on_top or box in floor or box == under:
            raise BadInput(f"inconsistent stacks at box {under}")
        on_top[under] = box
    values = [layout.loc_index[problem.robot]]
    for b in layout.boxes:
        if b == problem.holding:
            if b in floor or b in on_top or b in location:
                raise BadInput(f"held box {b} is also in a stack")
            values += [layout.held, FALSE, layout.top_none]
        elif b not in location:
            raise BadInput(f"box {b} is neither in a stack nor held")
        else:
            top = layout.on_value(on_top[b], b) if b in on_top else CLEAR
            values += [layout.loc_index[location[b]], TRUE if b in floor else FALSE, top]
    values.append(TRUE if problem.holding is None else FALSE)
    return values, location


def goal_fact(layout: Numbering, atom: Atom) -> tuple[int, int] | None:
    """The (variable, value) for a goal atom, or None if the atom can never hold."""
    name, *args = atom
    try:
        if name == "robot-at":
            return ROBOT_VAR, layout.loc_index[args[0]]
        if name == "box-at":
            return layout.loc_var(args[0]), layout.loc_index[args[1]]
        if name == "holding":
            return layout.loc_var(args[0]), layout.held
        if name == "on-floor":
            return layout.floor_var(args[0]), TRUE
        if name == "clear":
            return layout.top_var(args[0]), CLEAR
        if name == "on":
            b, under = args
            return None if b == under else (layout.top_var(under), layout.on_value(b, under))
        if name == "hand-empty" and not args:
            return layout.hand_var, TRUE
    except (KeyError, ValueError, IndexError):
        raise BadInput(f"bad goal atom {atom!r}") from None
    raise BadInput(f"bad goal atom {atom!r}")


@dataclass(frozen=True)
class _Parts:
    """What a task adds to its cached layout and operator set."""

    layout: SasLayout
    values: tuple[int, ...]
    goal: tuple[tuple[int, int], ...]
    impossible: bool
    operators: OperatorSet


@dataclass(frozen=True)
class TaskNumbers:
    """What a task sets on its numbering: initial values (the impossible-goal variable's included), goal facts
    (sorted), whether some goal atom can never hold, the robot's component, the boxes it can move (in the
    numbering's order) and the sites (sorted; None: everywhere)."""

    values: tuple[int, ...]
    goal: tuple[tuple[int, int], ...]
    impossible: bool
    component: int
    movable: tuple[str, ...]
    sites: tuple[str, ...] | None


def task_numbers(problem: PlanningProblem, numbering: Numbering) -> TaskNumbers:
    """The task's initial state, goal, component, movable boxes and sites on ``numbering`` (``BadInput`` for an
    inconsistent state or a bad goal atom)."""
    if problem.robot not in numbering.loc_index:
        raise BadInput(f"robot location {problem.robot} is not a location")
    values, location = initial_state(problem, numbering)
    goal: dict[int, int] = {}
    impossible = False
    for atom in problem.goal:
        fact = goal_fact(numbering, atom)
        if fact is None or goal.setdefault(fact[0], fact[1]) != fact[1]:
            impossible = True
    if impossible:
        values.append(0)
        goal[numbering.impossible_var] = 1
    where = numbering.component
    component = where[problem.robot]
    movable = tuple(b for b in numbering.boxes if b == problem.holding or where[location[b]] == component)
    sites = None if problem.sites is None else tuple(sorted(problem.sites))
    return TaskNumbers(tuple(values), tuple(sorted(goal.items())), impossible, component, movable, sites)


def manipulation_places(numbering: Numbering, component: int, sites: tuple[str, ...] | None) -> list[str]:
    """Where the operators of ``component`` manipulate boxes: its locations, or the sites among them (in the
    locations' order)."""
    li, where = numbering.loc_index, numbering.component
    if sites is None:
        return [loc for loc in numbering.locations if where[loc] == component]
    return sorted((loc for loc in set(sites) if loc in li and where[loc] == component), key=li.__getitem__)


def _parts(problem: PlanningProblem, deadline: float | None) -> _Parts:
    layout = layout_for(problem, deadline)
    numbers = task_numbers(problem, layout)
    operators = _cached_operators(layout, numbers.component, numbers.movable, numbers.sites, deadline)
    return _Parts(layout, numbers.values, numbers.goal, numbers.impossible, operators)


def sas_task(problem: PlanningProblem, deadline: float | None = None, mutexes: bool = True) -> SasTask:
    """The SAS+ task for ``problem`` (its operators a cached tuple shared by tasks on the same component).

    With a ``deadline`` (a ``time.perf_counter()`` value), raises ``DeadlineReached`` when it passes; a malformed
    problem raises ``BadInput``. Without ``mutexes`` the task has no mutex groups (a search that does not read
    them, as ``native.search``, is spared computing them for every new number of locations and boxes).
    """
    parts = _parts(problem, deadline)
    layout = parts.layout
    extra_names, extra_values = ((IMPOSSIBLE_VARIABLE[0],), (IMPOSSIBLE_VARIABLE[1],)) if parts.impossible else ((), ())
    return SasTask(
        variables=layout.variable_values + extra_values,
        initial=parts.values,
        goal=parts.goal,
        operators=parts.operators.operators,
        mutexes=layout.mutex_groups if mutexes else (),
        use_costs=problem.use_costs,
        variable_names=layout.variable_names + extra_names,
    )


def sas_text(problem: PlanningProblem, deadline: float | None = None) -> str:
    """The complete SAS+ task for ``problem`` in Fast Downward's ``output.sas`` format (version 3): the text
    ``sastask.sas_task_text(sas_task(problem))`` gives, from cached pieces.

    With a ``deadline`` (a ``time.perf_counter()`` value), raises ``DeadlineReached`` when it passes.
    """
    parts = _parts(problem, deadline)
    layout = parts.layout
    n_vars = len(layout.variable_values) + parts.impossible
    return "".join((
        layout.header,
        f"{n_vars}\n", layout.variables, layout.impossible_variable if parts.impossible else "",
        layout.mutexes,
        "begin_state\n", "\n".join(map(str, parts.values)), "\nend_state\n",
        f"begin_goal\n{len(parts.goal)}\n", "".join(f"{var} {val}\n" for var, val in parts.goal),
        "end_goal\n",
        f"{len(parts.operators.operators)}\n", parts.operators.text(deadline), "0\n",
    ))
