"""The hierarchy optimizer wired to the planner: fitness (eq. 11), parallel evaluation, the optimize run."""
