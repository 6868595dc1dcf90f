"""Room-segmentation parameters, all in metres (or ratios), chosen from building geometry, not from a map."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SegmentationParams:
    """Physical parameters of the room segmentation (see docs/anchoring.md for the reasoning)."""

    #: Half the widest door (doors are 0.7-1.2 m wide): every passage narrower than twice this separates
    #: spaces that are large enough; it is the lowest level of the level tree.
    door_halfwidth: float = 0.6
    #: Spacing of the levels of the tree; above 1 m the levels are 5 % apart (the tests are ratios).
    level_step: float = 0.05
    #: A passage separates a space when it is at most this fraction of the space's widest inscribed disc.
    #: Below 1/sqrt(2), the ratio of the corridor half-width to the disc at a cross junction, so that
    #: junctions of equal corridors never split a corridor.
    narrowing: float = 0.7
    #: Area (m^2) a space must cover to be a room of its own (a 2 x 2 m room).
    min_room_area: float = 4.0
    #: A room's core at the passage level must cover at least this times the passage half-width squared:
    #: the bulge of a corridor junction covers about a third of it, a room much more.
    core_shape: float = 1.0
    #: Regions smaller than this (m^2) are merged into the neighbour they share the longest border with.
    min_fragment_area: float = 1.5
    #: Obstacles smaller than this (m^2: chairs, bins, pillars, small tables) are ignored when finding rooms.
    furniture_area: float = 0.5
    #: Grid cell (m) of the level analysis; the growing back into free space runs at the map's resolution.
    analysis_cell: float = 0.1

    def __post_init__(self) -> None:
        for name in ("door_halfwidth", "level_step", "narrowing", "min_room_area", "analysis_cell"):
            if not getattr(self, name) > 0:
                raise ValueError(f"segmentation parameter {name} must be positive")
