"""Anchoring layer: occupancy grid map and camera frames to an elvira world (rooms, places, boxes).

Public API: ``load_map`` / ``OccupancyGrid`` (gridmap), ``segment_rooms`` / ``SegmentationParams`` /
``RoomSegmentation`` (rooms), ``anchor_places`` / ``PlaceParams`` / ``AnchoredMap`` (places),
``BoxAnchoring`` / ``AnchorStore`` / ``boxes_in_world`` (anchors), ``BoxTracker`` / ``Camera`` / ``Colour``
(boxes), ``score_segmentation`` (scoring) and the click group ``anchor`` (cli).
"""

from elvira_pddl.anchoring.anchors import Anchor, AnchorEvent, AnchorStore, BoxAnchoring, boxes_in_world
from elvira_pddl.anchoring.boxes import BoxTracker, Camera, Colour, Detection
from elvira_pddl.anchoring.gridmap import OccupancyGrid, load_map
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.places import AnchoredMap, Doorway, PlaceParams, anchor_places
from elvira_pddl.anchoring.rooms import RoomSegmentation, segment_rooms
from elvira_pddl.anchoring.scoring import SegmentationScore, score_segmentation

__all__ = [
    "Anchor",
    "AnchorEvent",
    "AnchorStore",
    "AnchoredMap",
    "BoxAnchoring",
    "BoxTracker",
    "Camera",
    "Colour",
    "Detection",
    "Doorway",
    "OccupancyGrid",
    "PlaceParams",
    "RoomSegmentation",
    "SegmentationParams",
    "SegmentationScore",
    "anchor_places",
    "boxes_in_world",
    "load_map",
    "score_segmentation",
    "segment_rooms",
]
