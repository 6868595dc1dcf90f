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
    #: Half-width (m) of the widest passage that may separate two spaces, the highest level of the tree: a
    #: 10 m opening is part of a hall, not a door between two (the widest disc of a space above it is measured
    #: all the same). Bounds the work on very large open spaces.
    passage_max: float = 5.0
    #: Area (m^2) a space must cover to be a room of its own (a 2 x 2 m room).
    min_room_area: float = 4.0
    #: A room's core at the passage level must cover at least this times the passage half-width squared:
    #: the bulge of a corridor junction covers about a third of it, a room much more.
    core_shape: float = 1.0
    #: Free space out of reach of every room (cut off by walls, e.g. scanned through a window) is an area of
    #: its own when it covers at least this (m^2, a robot's footprint); smaller specks join the nearest area.
    min_area: float = 0.25
    #: Regions smaller than this (m^2) are merged into the neighbour they share the longest border with.
    min_fragment_area: float = 1.5
    #: Obstacles smaller than this (m^2: chairs, bins, pillars, small tables) are ignored when finding rooms.
    furniture_area: float = 0.5
    #: ... and shorter than this (m, the distance between their two farthest points): chairs, bins, pillars and
    #: small tables fit in 1 m (a 0.7 m square table's diagonal); a longer thin blob is a piece of wall between
    #: two gaps (doors, scan holes), and removing it would join the gaps into one wide opening.
    furniture_extent: float = 1.0
    #: ... and less than this many times as long as wide: walls are long and thin (a 0.1-0.3 m thick piece of
    #: wall between two gaps is at least about three times as long), furniture seen from above is compact.
    wall_elongation: float = 3.0
    #: Free-standing obstacles thicker than any wall (``wall_thickness``) and smaller than this (m^2) are
    #: furniture too: tables and desks for up to six people (2.4 x 1 m); a larger block is a room or a core.
    table_area: float = 2.5
    table_thickness: float = 0.75
    #: Grid cell (m) of the level analysis; the growing back into free space runs at the map's resolution.
    analysis_cell: float = 0.1
    #: Widest opening (m) in a horizontal or vertical wall that is closed as a doorway before the level
    #: analysis: double doors (two 0.9-1.0 m leaves plus the frame), the open front of a cubicle or an office
    #: bay. Wider openings are left to the level tree. 0 disables the closing.
    doorway_max: float = 2.2
    #: Thickest wall (m): an opening is only a doorway where the free run across it is at most this long
    #: (inner walls are 0.1-0.3 m, load-bearing ones up to 0.4 m); a corridor's width is much longer.
    wall_thickness: float = 0.6
    #: The rows of a stack of gap rows are counted for the wall's thickness without a corner row at each face
    #: (an end row more than two pixels longer than the stack's median run: it passes the ragged corners of the
    #: jambs that a turned frame's resampling or a scan adds), so that a doorway in a turned wall measures as
    #: deep as in an unturned one; off: every row counts.
    jamb_corners: bool = True
    #: Distance (m) beyond an opening at which the extent of the free space is compared with the opening's
    #: length. A doorway is set in a wall that continues beside it, so there the space reaches about this far
    #: past each end of the opening; across a corridor it keeps the corridor's width. 0 disables doorway
    #: closing and the merging of corridor cuts.
    jamb_offset: float = 1.0
    #: The space on a side of an opening *widens* when its extent at ``jamb_offset`` exceeds the opening's
    #: length by at least this (m): well under the ~0.85 m one jamb in a 0.3 m wall adds at a 1 m offset, well
    #: over the few centimetres a corridor cut sees.
    jamb_extent: float = 0.4
    #: Narrowest passage (m) a robot or person uses: narrower gaps in walls are holes and always closed, and
    #: shorter common borders never make two segments one.
    min_passage: float = 0.5
    #: Free space that walls and closed doorways enclose and that holds no room core (a room smaller than
    #: ``min_room_area``, an aisle too narrow for a door-wide disc) is an area of its own when it covers at least
    #: ``min_fragment_area``; off (the default): it joins the rooms that grow into it across its doorways.
    #: Measured and left off: no change on the benchmark maps, -0.1 points of precision over their variants.
    enclosed_areas: bool = False
    #: Pieces of a room given up in the clean-up (it keeps its largest piece) are grown over by their neighbours
    #: inside the free space with the doorways closed before they may cross a doorway; off: across doorways as
    #: soon as no door-wide disc passes.
    regrow_inside: bool = True
    #: Merge two segments across a border that widens on one side only when the other side leads on to further
    #: segments (a corridor meeting a wider one); off: only borders that widen on neither side merge.
    join_branches: bool = True
    #: ... and only when the border is at least ``narrowing`` times as wide as the widest disc of the wider side
    #: within the border's length of it (a branch of about the same width, not a corridor opening into a hall:
    #: the level tree's own test for a passage); off (the default): whatever the wider side's width. Measured and
    #: left off: while rooms entered at their full width are still part of a corridor's segment, the corridor
    #: looks like a hall to its branches, which then stay apart (-0.3 points of recall over the variants).
    branch_width: bool = False
    #: ... and only when the side that keeps the border's width is a corridor of about that width beyond it:
    #: the widest disc centred in that side within the border's length plus ``jamb_offset`` of the border is at
    #: most the border's length over ``narrowing`` (a hall or room whose flood ran into a corridor's mouth keeps
    #: the corridor's width at the border, but opens out just behind it); off (the default): whatever lies
    #: behind it. Measured and left off: +0.6-0.7 precision on one map (a hall's corridor stub kept apart from a
    #: room), -0.6-0.7 recall on another, no gain over the robustness variants (-0.1 recall).
    corridor_side: bool = False
    #: A border across which the space widens is only a doorway when, seen from one side at least, the space at
    #: ``jamb_offset`` reaches past both of its ends by half of ``jamb_extent`` (jambs at both ends) or past one
    #: end by at least ``jamb_offset`` less half of ``jamb_extent`` (one jamb whose wall runs on beside the space,
    #: a door in a room's corner); otherwise the widening comes from a bump on a wall (a pillar or a bin that a
    #: turned or coarse grid joins to the wall, a cabinet) and the border is merged as a cut. Off: any widening by
    #: ``jamb_extent`` makes a doorway.
    jamb_walls: bool = True
    #: ... but the one-jamb case does not count across a passage: when the border is at least ``narrowing`` times
    #: the widest disc's diameter of *both* sides within the border's length of it (the level tree's test for a
    #: passage: the space keeps about the border's width on both sides) and both segments lead on to further
    #: segments, only jambs past both ends make a doorway (a corridor cut where it bends or turns a corner, whose
    #: outer wall runs on past one end like a jamb's); otherwise it is merged as a cut. A door in a room's corner
    #: is narrower than the room's disc, a wide opening into a dead-end room leads on on one side only: both
    #: keep the one-jamb case. Off: the one-jamb case holds for every border.
    passage_jambs: bool = True
    #: Close a gap in a straight wall line (wall pieces at least ``sqrt(min_room_area)`` long on both sides of it,
    #: at most twice ``passage_max`` apart, the gap at most ``wall_thickness`` thick across, the free space on
    #: one side running along the wall past it) when a space beside it is a dead end that this gap alone opens,
    #: with no door, covering ``min_room_area``, and the opening is at least ``narrowing`` times that space's
    #: widest disc: a room entered at (nearly) its full width from a corridor whose wall runs on beside the
    #: opening (``wall_gaps``); off: such a room is part of the corridor's segment.
    wall_gap_rooms: bool = True
    #: Doorways are looked for in the walls of every direction (modulo 90 degrees) along which at least this
    #: share of the straight wall length runs (a wing of the building at another angle), the strongest first.
    wall_share: float = 0.15
    #: Walls within this many degrees of the map's rows and columns are scanned as they are; walls of other
    #: directions in a frame turned to them.
    aligned_angle: float = 0.5
    #: Maps finer than this (m per pixel) are segmented on a grid this coarse (pooled: a cell is free only when
    #: all its pixels are), the labels then given back at the map's resolution: the rules are in metres and
    #: need no finer grid (the levels are 0.05 m apart, the narrowest passage 0.5 m).
    working_resolution: float = 0.05
    #: Largest working grid (pixels, after cropping to the free area's bounding box); a larger map is pooled
    #: further, by the smallest integer factor that fits, up to ``coarsest_resolution``.
    max_work_pixels: float = 25e6
    #: Coarsest working grid (m per pixel): the benchmark's maps at 0.1 m per pixel score as at 0.05 m. A map
    #: that does not fit in ``max_work_pixels`` at this resolution is refused.
    coarsest_resolution: float = 0.1

    def __post_init__(self) -> None:
        for name in ("door_halfwidth", "level_step", "narrowing", "min_room_area", "analysis_cell", "min_area",
                     "working_resolution", "max_work_pixels", "coarsest_resolution", "passage_max"):
            if not getattr(self, name) > 0:
                raise ValueError(f"segmentation parameter {name} must be positive")
        for name in ("doorway_max", "wall_thickness", "jamb_offset", "jamb_extent", "min_passage", "furniture_extent",
                     "wall_elongation"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"segmentation parameter {name} must not be negative")
