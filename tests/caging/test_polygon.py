"""The shared polygon kernels of :mod:`cagekit.caging.polygon`."""

import math

import numpy as np

from cagekit.caging.polygon import point_in_polygon, polygon_edge, ray_crosses


def test_polygon_edge_wraps_to_the_first_vertex():
    V = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [9.0, 9.0]])
    assert polygon_edge(V, 0, 3) == (0.0, 0.0, 2.0, 0.0, 2.0)
    ax, ay, ex, ey, ln = polygon_edge(V, 2, 3)  # the closing edge of V[:3], back to vertex 0
    assert (ax, ay, ex, ey) == (2.0, 1.0, -2.0, -1.0) and ln == math.sqrt(5.0)


def test_ray_crosses_is_the_even_odd_step():
    assert ray_crosses(0.0, 0.5, 1.0, 0.0, 1.0, 1.0)  # a segment to the right, straddling y
    assert not ray_crosses(2.0, 0.5, 1.0, 0.0, 1.0, 1.0)  # to the left of the point
    assert not ray_crosses(0.0, 2.0, 1.0, 0.0, 1.0, 1.0)  # not straddling y
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert point_in_polygon(0.5, 0.5, square) and not point_in_polygon(1.5, 0.5, square)
