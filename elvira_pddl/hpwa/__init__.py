"""Hierarchical planning through world abstraction (HPWA): plan high, refine level by level."""
