"""Planar objects and exact segment-object distance and overlap tests."""

from cagekit.geometry.shapes import Shape, circle, egg, parse_object, polygon, rectangle, square
from cagekit.geometry.distance import segment_distance, segment_gap, segments_overlap, shape_min_y

#: The object API, also exported by the top-level package :mod:`cagekit`.
SHAPE_API = ["Shape", "circle", "square", "rectangle", "egg", "polygon", "parse_object"]

__all__ = [*SHAPE_API, "segment_distance", "segment_gap", "segments_overlap", "shape_min_y"]
