"""Small box-domain problems drawn by hypothesis, shared by the plan-improvement tests.

Random trees of 3-9 locations with random edge costs, 2-6 boxes on the floor or in stacks, a box in the hand or
not, goals on boxes' places and stacks and sometimes the robot's place.
"""

from __future__ import annotations

from hypothesis import strategies as st

from elvira_pddl.domains.problem import PlanningProblem


@st.composite
def drawn_problems(draw: st.DrawFn) -> PlanningProblem:
    n = draw(st.integers(3, 9))
    locations = tuple(f"l{i}" for i in range(n))
    edges = tuple((f"l{draw(st.integers(0, i - 1))}", f"l{i}", draw(st.integers(1, 500))) for i in range(1, n))
    k = draw(st.integers(2, 6))
    boxes = tuple(f"b{i}" for i in range(k))
    holding = draw(st.sampled_from((None,) + boxes))
    on_floor, on, tops = [], [], []
    for box in boxes:
        if box == holding:
            continue
        if tops and draw(st.booleans()):
            under = draw(st.sampled_from(tops))
            on.append((box, under))
            tops[tops.index(under)] = box
        else:
            on_floor.append((box, draw(st.sampled_from(locations))))
            tops.append(box)
    order = draw(st.permutations(boxes))
    goal: list[tuple[str, ...]] = []
    for i, box in enumerate(order[:draw(st.integers(1, k))]):
        if i and draw(st.booleans()):
            goal.append(("on", box, order[i - 1]))
        else:
            goal.append(("box-at", box, draw(st.sampled_from(locations))))
    if draw(st.booleans()):
        goal.append(("robot-at", draw(st.sampled_from(locations))))
    return PlanningProblem(name="drawn", locations=locations, edges=edges, boxes=boxes,
                           robot=draw(st.sampled_from(locations)), on_floor=tuple(on_floor), on=tuple(on),
                           goal=tuple(goal), holding=holding)
