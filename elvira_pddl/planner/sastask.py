"""A finite-domain (SAS+) planning task, independent of any domain: the language every search engine speaks.

Each domain compiles its problems to a ``SasTask`` (the box domain in ``planner/sas.py`` today, PDDL read from
files elsewhere); each engine solves one (Fast Downward's ``downward`` binary from its text form, version 3 of
the translator's output format; in-process searches from the structure itself).

Values are indices into a variable's value names. Operators have no conditional effects: an effect is
``(var, pre, post)`` with ``pre == -1`` for "any value". Operator names are the plan's lines without the
parentheses, e.g. ``"move r1 r2"``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from elvira_pddl.errors import BadInput


class SasOperator(NamedTuple):
    """One ground action: conditions that stay (``prevail``), effects ``(var, pre, post)``, a cost.

    A named tuple: tasks hold thousands, built per subproblem, and a tuple is built several times faster than a
    frozen dataclass instance (the compiled search also reads its fields by position).
    """

    name: str
    prevail: tuple[tuple[int, int], ...]
    effects: tuple[tuple[int, int, int], ...]
    cost: int = 1


@dataclass(frozen=True)
class SasTask:
    """Variables (their value names), initial state, goal, operators, and optional mutex groups.

    ``use_costs`` off means every operator costs 1 whatever its ``cost`` (Fast Downward's metric flag).
    """

    variables: tuple[tuple[str, ...], ...]
    initial: tuple[int, ...]
    goal: tuple[tuple[int, int], ...]
    operators: tuple[SasOperator, ...]
    mutexes: tuple[tuple[tuple[int, int], ...], ...] = ()
    use_costs: bool = True
    variable_names: tuple[str, ...] = field(default=())

    def check(self) -> None:
        """``BadInput`` unless every value and variable index is in range (engines may then trust the task)."""
        sizes = [len(values) for values in self.variables]
        if len(self.initial) != len(sizes):
            raise BadInput(f"initial state has {len(self.initial)} values for {len(sizes)} variables")

        def fact(var: int, val: int, what: str, any_ok: bool = False) -> None:
            if not 0 <= var < len(sizes) or not (-1 if any_ok else 0) <= val < sizes[var]:
                raise BadInput(f"{what}: fact ({var}, {val}) out of range")

        for var, val in enumerate(self.initial):
            fact(var, val, "initial state")
        for var, val in self.goal:
            fact(var, val, "goal")
        for op in self.operators:
            for var, val in op.prevail:
                fact(var, val, f"operator {op.name}")
            for var, pre, post in op.effects:
                fact(var, pre, f"operator {op.name}", any_ok=True)
                fact(var, post, f"operator {op.name}")
            if op.cost < 0:
                raise BadInput(f"operator {op.name}: negative cost {op.cost}")


def _variable_text(name: str, values: tuple[str, ...]) -> str:
    return f"begin_variable\n{name}\n-1\n{len(values)}\n" + "\n".join(values) + "\nend_variable\n"


def operator_text(op: SasOperator) -> str:
    """One operator in the translator's format (``begin_operator`` ... ``end_operator``)."""
    prevail = "".join([f"{var} {val}\n" for var, val in op.prevail])
    effects = "".join([f"0 {var} {pre} {post}\n" for var, pre, post in op.effects])
    return (f"begin_operator\n{op.name}\n{len(op.prevail)}\n{prevail}{len(op.effects)}\n{effects}{op.cost}\n"
            "end_operator\n")


def sas_task_text(task: SasTask) -> str:
    """The task in Fast Downward's translator output format (version 3), for the ``downward`` binary."""
    names = task.variable_names or tuple(f"var{i}" for i in range(len(task.variables)))
    parts = [f"begin_version\n3\nend_version\nbegin_metric\n{int(task.use_costs)}\nend_metric\n",
             f"{len(task.variables)}\n"]
    parts.extend(_variable_text(name, values) for name, values in zip(names, task.variables))
    parts.append(f"{len(task.mutexes)}\n")
    for group in task.mutexes:
        parts.append(f"begin_mutex_group\n{len(group)}\n")
        parts.extend(f"{var} {val}\n" for var, val in group)
        parts.append("end_mutex_group\n")
    parts.append("begin_state\n" + "".join(f"{v}\n" for v in task.initial) + "end_state\n")
    parts.append(f"begin_goal\n{len(task.goal)}\n" + "".join(f"{var} {val}\n" for var, val in task.goal)
                 + "end_goal\n")
    parts.append(f"{len(task.operators)}\n")
    parts.extend(map(operator_text, task.operators))
    parts.append("0\n")  # no axioms
    return "".join(parts)
