"""Reordering a plan's manipulations: or-opt over blocks of manipulations, dropped stopovers and stacks built
elsewhere, reconnected by shortest routes.

A boxnav plan is its sequence of manipulations (pick-up, put-down, stack, unstack, each at a location) joined by
runs of moves; with the moves recomputed as shortest routes, its cost is the manipulations' cost plus the length
of the tour through their places, from the robot's start (and on to the goal's robot place when the goal names
one). Greedy searches solve multi-box tasks fast but visit the boxes in a poor order (box A carried across the
building, then box B fetched from next to A's start) and make stopovers (a box set down on the way to free the
hand, and taken again later from the same place), and build a stack where its bottom box stands, however far
the others are. ``reorder_manipulations`` repeats five local-search moves until none helps (at most
``MAX_PASSES`` rounds):

* **or-opt** (the local search of vehicle routing, Or 1976): a block of up to ``MAX_BLOCK`` consecutive
  manipulations is moved to the position where it shortens the tour most. The robot has one hand and every
  manipulation takes or releases a box, so only a block that starts and ends with the hand empty can move, and
  only to where the hand is empty: that rules out most candidates before any simulation.
* **dropping a stopover**: a box released at a place and taken again there by its next manipulation is carried
  straight on instead; the manipulations in between (which needed the hand) move to where the hand is empty, and
  the order is then or-opted; kept when the tour is shorter.
* **moving a stack's base**: the bottom box of a stack the plan builds is carried, once clear, to the place of
  another manipulation or to the stack's *hub* (the place, where the problem allows manipulation, nearest in sum
  to the places its boxes come from: a tower of boxes from far apart is built best between them), and every
  later manipulation of the stack's boxes follows it there; a base the plan carried to its place is set down at
  the new one instead. The order is then or-opted and, for the most promising candidates, rid of the stopovers
  the move leaves behind; kept when the tour is shorter and the goal still holds (a goal that fixes the stack's
  place keeps it).
* **moving a stopover**: a box set down and taken again at one place is set down and taken at another place of
  the tour instead, where the robot passes between the two.
* **splitting a carry**: a box taken at one place and stacked or set down at another is carried along on an
  earlier pass and set down at its destination until its turn; or-opt places the earlier leg.

Every candidate is simulated from the state before its first change (the states before each manipulation are
kept) and must reach the goal; the result is a valid plan, never dearer than its input, that moves no box the
input does not move. Distances come from one Dijkstra per place the manipulations use, never all pairs of the
graph.
"""

from __future__ import annotations

import itertools
from collections.abc import Container, Iterable, Iterator, Sequence

from elvira_pddl.domains.problem import Action, Atom, PlanningProblem
from elvira_pddl.domains.routes import Routes
from elvira_pddl.domains.semantics import InvalidPlan, State, apply_step, drive, record_steps, run_steps
from elvira_pddl.domains.towers import nearest_in_sum, towers

#: The longest block of consecutive manipulations moved at once (a box fetched from under two others and carried
#: away is six: unstack, put-down, unstack, put-down, pick-up, put-down).
MAX_BLOCK = 6
#: Passes over every (block, position) pair at most.
MAX_PASSES = 8
#: Places tried for a stack's base: the valid ones where the tour, before or-opt, is shortest.
BASE_TARGETS = 3
#: Base moves whose stopovers are dropped before they are judged: the shortest after or-opt.
SETTLED = 2
#: Places considered for each stack besides the manipulations' own: those nearest in sum to its boxes.
HUBS = 2

def _place(action: Action) -> str:
    return action[-1]


def _valid(problem: PlanningProblem, prefix: tuple[set[Atom], str], order: Sequence[Action],
           edges: Container[tuple[str, str]]) -> bool:
    """Whether the manipulations ``order``, the robot driven to each one's place, are applicable in turn from the
    state ``prefix`` (atoms and the robot's place) and reach the goal."""
    atoms = set(prefix[0])
    here = run_steps(edges, atoms, prefix[1], order)
    if here is None:
        return False
    end = _goal_place(problem)
    if end is not None:
        drive(atoms, here, end)
    return all(a in atoms for a in problem.goal)


def _prefixes(problem: PlanningProblem, order: Sequence[Action], edges: Container[tuple[str, str]],
              known: _Reordering | None = None) -> tuple[list[tuple[set[Atom], str]], list[bool]]:
    """The state before each manipulation of ``order`` (and after the last), and whether the hand is empty there;
    ``known``: a reordering whose states before the manipulations ``order`` shares with it are taken as they are
    (states are never changed once made)."""
    keep = 0
    if known is not None:
        limit = min(len(order), len(known.order))
        while keep < limit and order[keep] == known.order[keep]:
            keep += 1
    if keep:
        assert known is not None
        states, empty = known.states[:keep + 1], known.empty[:keep + 1]
        atoms, here = set(states[-1][0]), states[-1][1]
    else:
        atoms = State.initial(problem).atoms
        here = problem.robot
        states, empty = [(set(atoms), here)], [("hand-empty",) in atoms]
    more_states, more_empty = record_steps(edges, atoms, here, order[keep:])
    states.extend(more_states)
    empty.extend(more_empty)
    return states, empty


def _goal_place(problem: PlanningProblem) -> str | None:
    return next((a[1] for a in problem.goal if a[0] == "robot-at"), None)


def reorder_manipulations(problem: PlanningProblem, plan: Sequence[Action], costs: dict[tuple[str, str], int],
                          routes: Routes | None = None) -> list[Action]:
    """``plan`` (valid) with its manipulations reordered (or-opt, stopovers dropped, stacks built elsewhere) and
    its moves made shortest routes when that shortened the manipulations' tour; else ``plan`` unchanged.
    ``costs`` holds both directions of every edge (``improve.edge_costs``); ``routes``: the shortest routes over
    them, when the caller has them already."""
    order = [step for step in plan if step[0] != "move"]
    if len(order) < 2:
        return list(plan)
    routes = Routes(costs) if routes is None else routes
    search = _Reordering(problem, order, routes, costs.keys(), hubs=_hubs(problem, order, routes))
    improved = False
    for _ in range(MAX_PASSES):
        changed = search.or_opt()
        changed = search.drop_stopover() or changed
        changed = search.move_base() or changed
        changed = search.move_stopover() or changed
        changed = search.split_carry() or changed
        improved = improved or changed
        if not changed:
            break
    return _with_routes(search.order, search.start, search.end, search.routes) if improved else list(plan)


class _Reordering:
    """The current order of the manipulations, the places of its tour, the state before each manipulation."""

    def __init__(self, problem: PlanningProblem, order: list[Action], routes: Routes,
                 edges: Container[tuple[str, str]], like: _Reordering | None = None, hubs: Sequence[str] = ()) -> None:
        """The reordering of ``order``; ``like``: one of the same manipulations whose distance table (and hubs) to
        share; ``hubs``: places where a stack may be built besides those of the manipulations."""
        self.problem = problem
        self.routes, self.edges = routes, edges
        self.start, self.end = problem.robot, _goal_place(problem)
        self.index: dict[str, int]
        self.dist: list[list[float]]
        self.hubs: tuple[str, ...]
        if like is not None:
            self.index, self.dist, self.hubs = like.index, like.dist, like.hubs
        else:  # places as indices into a distance table: 0 the start, 1 the end (none: 0 from and to everywhere)
            self.hubs = tuple(hubs)
            names = [self.start, self.end] + sorted(({_place(m) for m in order} | set(hubs))
                                                    - {self.start, self.end})
            self.index = {name: k for k, name in enumerate(names) if name is not None}
            self.dist = [[0.0] * len(names) if a is None else routes.distance_row(a, names) for a in names]
        self.manipulation = problem.manipulation_cost
        self._set(order, like)

    def _set(self, order: list[Action], known: _Reordering | None) -> None:
        """Make ``order`` the current one; ``known``: a reordering whose states to reuse where the orders agree."""
        self.states, self.empty = _prefixes(self.problem, order, self.edges, known)
        self.order = order
        self.places = self.place_indices(order)

    def place_indices(self, order: Sequence[Action]) -> list[int]:
        """The tour of ``order``: the start, each manipulation's place, the end (indices into ``dist``)."""
        index = self.index
        return [0] + [index[_place(m)] for m in order] + [1]

    def tour(self, order: Sequence[Action]) -> float:
        """The length of ``order``'s tour (``place_indices``) plus its manipulations' cost."""
        dist, index = self.dist, self.index
        total: float = 0  # summed in the order of the tour, as sum() over its legs
        here = 0
        for step in order:
            there = index[step[-1]]
            total += dist[here][there]
            here = there
        return total + dist[here][1] + len(order) * self.manipulation

    def valid(self, candidate: Sequence[Action], low: int) -> bool:
        """Whether ``candidate``, equal to the current order before index ``low``, is a plan."""
        return _valid(self.problem, self.states[low], candidate[low:], self.edges)

    def or_opt(self) -> bool:
        """One pass of or-opt over blocks of even length; whether a block moved."""
        moved = False
        order, places, empty, dist = self.order, self.places, self.empty, self.dist
        n = len(order)
        for length in range(2, min(MAX_BLOCK, n - 1) + 1, 2):
            i = 0
            while i + length <= n:
                # the block order[i:i+length], between places[i] (before it) and places[i+length+1] (after it);
                # one hand: only a block that takes and puts back as much as it takes can move, and only to
                # where the hand is empty (each manipulation takes or releases a box)
                if not (empty[i] and empty[i + length]):
                    i += 1
                    continue
                first, last = places[i + 1], places[i + length]
                before, after = places[i], places[i + length + 1]
                saved = dist[before][first] + dist[last][after] - dist[before][after]
                if saved <= 0:  # with the block elsewhere the tour only grows (triangle inequality)
                    i += 1
                    continue
                rest = places[:i + 1] + places[i + length + 1:]  # start, the other manipulations, end
                best_gain, best = 0.0, None
                for j in range(len(rest) - 1):  # insert between rest[j] and rest[j + 1], before order's j-th
                    if j == i or not empty[j if j < i else j + length]:
                        continue
                    a, b = rest[j], rest[j + 1]
                    added = dist[a][first] + dist[last][b] - dist[a][b]
                    if saved - added > best_gain:
                        candidate = order[:i] + order[i + length:]
                        candidate[j:j] = order[i:i + length]
                        if self.valid(candidate, min(i, j)):
                            best_gain, best = saved - added, candidate
                if best is not None:
                    self._set(best, self)
                    order, places, empty = self.order, self.places, self.empty
                    moved = True
                else:
                    i += 1
        return moved

    def drop_stopover(self) -> bool:
        """Drop the most profitable stopover, if any: a box released at a place and taken again there by the next
        manipulation of it, the manipulations in between (which needed the hand) moved to where the hand is empty
        and the box carried straight on. The rest of the order then often wants to change too (what came before
        the box was taken may now fit better elsewhere), so each candidate is judged after or-opt on it; whether
        one was dropped."""
        return self._adopt_best(self._without_stopovers())

    def _without_stopovers(self) -> Iterator[list[Action]]:
        """For each stopover, the order without it (the manipulations in between placed best), when valid."""
        order, empty = self.order, self.empty
        for i, step in enumerate(order):
            if step[0] not in ("put-down", "stack"):
                continue
            box = step[1]
            k = next((m for m in range(i + 1, len(order)) if order[m][1] == box), None)
            if k is None or order[k][0] not in ("pick-up", "unstack") or _place(order[k]) != _place(step):
                continue
            between, rest, shift = order[i + 1:k], order[:i] + order[k + 1:], k + 1 - i
            if between:
                first = self._placed(between, rest, [j for j in range(len(rest) + 1)
                                                     if empty[j if j < i else j + shift]], i)
            else:
                first = rest if self.valid(rest, i) else None
            if first is not None:
                yield first

    def move_stopover(self) -> bool:
        """Set a stopover's box down elsewhere, if that pays: a box put down at a place and picked up there again
        by its next manipulation is put down and picked up at another place of the tour (a manipulation's place or
        a stack's hub) instead, best where the robot passes between the two; the order is then or-opted; kept when
        the tour is shorter. Whether one was moved."""
        return self._adopt_best(self._with_stopovers_moved())

    def _with_stopovers_moved(self) -> Iterator[list[Action]]:
        """For each stopover, the order with its place moved where the tour is shortest, when valid."""
        order = self.order
        targets = sorted({_place(m) for m in order} | set(self.hubs))
        current = self.tour(order)
        for i, step in enumerate(order):
            if step[0] != "put-down":
                continue
            box, here = step[1], step[2]
            k = next((m for m in range(i + 1, len(order)) if order[m][1] == box), None)
            if k is None or order[k] != ("pick-up", box, here):
                continue
            ranked = []
            for there in targets:
                if there != here:
                    candidate = list(order)
                    candidate[i], candidate[k] = ("put-down", box, there), ("pick-up", box, there)
                    ranked.append((self.tour(candidate), candidate))
            ranked.sort(key=lambda r: r[0])
            yield from itertools.islice((c for cost, c in ranked if cost < current and self.valid(c, i)), 1)

    def split_carry(self) -> bool:
        """Carry a box in two legs, if that pays: a box taken at one place and stacked or set down at another is
        set down at its destination on an earlier pass instead (a new stopover there), and taken the last few
        metres when its turn comes; the earlier leg is placed by or-opt. Whether one was split."""
        return self._adopt_best(self._with_carries_split())

    def _with_carries_split(self) -> Iterator[list[Action]]:
        """For each carry between two places, the order with it split at its destination, when valid."""
        order = self.order
        for i, step in enumerate(order):
            if step[0] not in ("pick-up", "unstack") or i + 1 >= len(order):
                continue
            box, here, end = step[1], _place(step), order[i + 1]
            there = _place(end)
            if end[1] != box or there == here:
                continue
            candidate = order[:i + 1] + [("put-down", box, there), ("pick-up", box, there)] + order[i + 1:]
            if self.valid(candidate, i):
                yield candidate

    def move_base(self) -> bool:
        """Build a stack elsewhere, if that pays: the box at the bottom of a stack the plan builds (a box that a
        later manipulation stacks onto for the first time) is carried, once clear and before the first box is
        stacked on it, to the place of another manipulation or to a stack's hub and set on the floor there (a
        base the plan carried to its place is set down at the new one instead); every later manipulation of the
        stack's boxes follows it there (``_follow``). Each candidate is or-opted, and the ``SETTLED`` shortest
        have the stopovers the move leaves behind dropped; kept when the tour is shorter and the goal (which may
        fix the stack's place) still holds. Whether one was moved."""
        return self._adopt_best(self._with_bases_moved(), settle_stopovers=True)

    def _with_bases_moved(self) -> Iterator[list[Action]]:
        """For each stack the plan builds, the order with its base moved where the tour is shortest, when valid."""
        order, states, empty = self.order, self.states, self.empty
        targets = sorted({_place(m) for m in order} | set(self.hubs))
        for k, step in enumerate(order):
            if step[0] != "stack":
                continue
            base, here = step[2], step[3]
            if any(m[0] == "stack" and m[2] == base for m in order[:k]):
                continue  # not the first box stacked on it
            # the last point before k where the hand is empty and the base is clear at its place
            j = next((j for j in range(k, -1, -1) if empty[j] and ("clear", base) in states[j][0]
                      and ("box-at", base, here) in states[j][0]), None)
            if j is None:
                continue
            atoms = states[j][0]
            under = next((a[2] for a in atoms if a[0] == "on" and a[1] == base), None)
            take = ("pick-up", base, here) if under is None else ("unstack", base, under, here)
            # a base the plan carried here is set down at the new place in the first place
            last = next((p for p in range(k - 1, -1, -1) if order[p][1] == base), None)
            carried = last if last is not None and order[last] == ("put-down", base, here) else None
            ranked = []
            for there in targets:
                if there == here:
                    continue
                if carried is not None:
                    start, steps = carried, [("put-down", base, there)] + order[carried + 1:]
                else:
                    start, steps = j, [take, ("put-down", base, there)] + order[j:]
                moved = _follow(self.problem, states[start], steps, here, there, self.edges)
                if moved is not None:
                    ranked.append((self.tour(order[:start] + moved), there, order[:start] + moved))
            ranked.sort(key=lambda r: r[0])
            low = j if carried is None else carried
            yield from itertools.islice((c for _, _, c in ranked if self.valid(c, low)), BASE_TARGETS)

    def _adopt_best(self, candidates: Iterable[list[Action]], settle_stopovers: bool = False) -> bool:
        """Each of ``candidates`` (valid orders) or-opted until no block moves; with ``settle_stopovers`` the
        ``SETTLED`` shortest of them then have their stopovers dropped in turn, or-opting after each. The one with
        the shortest tour becomes the current order when it is shorter than the current one. Whether it did."""
        trials: list[tuple[float, int, _Reordering]] = []
        for first in candidates:
            trial = _Reordering(self.problem, first, self.routes, self.edges, like=self)
            trial.settle(False)
            trials.append((trial.tour(trial.order), len(trials), trial))
        trials.sort(key=lambda t: t[:2])
        if settle_stopovers:
            for _, _, trial in trials[:SETTLED]:
                trial.settle(True)
            trials = sorted(((t.tour(t.order), k, t) for _, k, t in trials), key=lambda t: t[:2])
        if not trials or trials[0][0] >= self.tour(self.order):
            return False
        winner = trials[0][2]
        self._set(winner.order, winner)  # its states are all made already
        return True

    def settle(self, stopovers: bool) -> None:
        """Or-opt until no block moves (with ``stopovers``, dropping a stopover whenever or-opt is done)."""
        for _ in range(MAX_PASSES):
            if not self.or_opt() and not (stopovers and self.drop_stopover()):
                break

    def _placed(self, block: list[Action], rest: list[Action], slots: list[int], i: int) -> list[Action] | None:
        """``block`` inserted into ``rest`` at the slot (an index of ``rest``) where the tour is shortest among those
        where the result is valid; ``rest`` equals the current order before index ``i``."""
        dist, tour = self.dist, self.place_indices(rest)
        into, out = self.index[_place(block[0])], self.index[_place(block[-1])]
        # inserted before rest[j], the block replaces the leg tour[j] -> tour[j + 1] by two (its own legs are the
        # same wherever it goes)
        ranked = sorted(slots, key=lambda j: dist[tour[j]][into] + dist[out][tour[j + 1]] - dist[tour[j]][tour[j + 1]])
        for j in ranked:
            candidate = rest[:j] + block + rest[j:]
            if self.valid(candidate, min(i, j)):
                return candidate
        return None


def _hubs(problem: PlanningProblem, order: Sequence[Action], routes: Routes) -> list[str]:
    """For each stack ``order`` builds, the ``HUBS`` places (where the problem allows manipulation) nearest in
    sum to the places its boxes come from (``towers.nearest_in_sum``), from the shortest-route trees of the
    boxes' places, which the tour needs anyway."""
    under: dict[str, str] = {}
    source: dict[str, str] = {}
    for step in order:
        source.setdefault(step[1], _place(step))
        if step[0] == "stack":
            under.setdefault(step[1], step[2])
            source.setdefault(step[2], _place(step))
    allowed = None if problem.sites is None else set(problem.sites)
    found: set[str] = set()
    for boxes in towers(under).values():
        places = [source[b] for b in boxes]
        if len(set(places)) >= 3:  # two places: building at either is as short as anywhere between
            found.update(nearest_in_sum(routes, places, allowed, HUBS))
    return sorted(found)


def _follow(problem: PlanningProblem, prefix: tuple[set[Atom], str], steps: Sequence[Action], old: str, new: str,
            edges: Container[tuple[str, str]]) -> list[Action] | None:
    """``steps`` from the state ``prefix`` with every manipulation at ``old`` of a box that is now at ``new`` (a box
    taken, or the box stacked onto) made there; None when a step does not apply."""
    atoms, here = set(prefix[0]), prefix[1]
    out: list[Action] = []
    for step in steps:
        if _place(step) == old and step[0] != "put-down":
            touched = step[2] if step[0] == "stack" else step[1]
            if ("box-at", touched, new) in atoms:
                step = (*step[:-1], new)
        here = drive(atoms, here, _place(step))
        try:
            apply_step(edges, atoms, step)
        except InvalidPlan:
            return None
        out.append(step)
    return out


def _with_routes(order: Sequence[Action], start: str, end: str | None, routes: Routes) -> list[Action]:
    steps: list[Action] = []
    here = start
    for step in order:
        if _place(step) != here:
            steps.extend(routes.moves(here, _place(step)))
            here = _place(step)
        steps.append(step)
    if end is not None and end != here:
        steps.extend(routes.moves(here, end))
    return steps
