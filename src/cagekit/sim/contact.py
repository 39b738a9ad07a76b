"""The contact geometry shared by the physics model and the energy model: the object inflated by the
links' radius (:func:`contact_shape`), which a zero-thickness link must avoid exactly when a capsule of
that radius avoids the object."""

from __future__ import annotations

import math

import numpy as np

from cagekit.geometry.shapes import Shape, circle

__all__ = ["contact_shape"]


def contact_shape(shape: Shape, radius: float) -> Shape:
    """The object inflated by ``radius`` (its Minkowski sum with a disc): what a zero-thickness link
    of the energy model must avoid so that a capsule of that radius avoids ``shape``.

    Discs grow by ``radius``; each convex polygon becomes the 2m-gon of its edges pushed out by
    ``radius`` plus a disc of that radius at each vertex, so the union of primitives is exact.  The
    kind (and with it the symmetry period) is kept; circles stay circles with a parseable spec.
    """
    r = float(radius)
    if r <= 0:
        return shape
    if shape.kind == "circle" and len(shape.discs) == 1 and not shape.polys:
        return circle(shape.discs[0][2] + r)
    discs = [(cx, cy, rad + r) for cx, cy, rad in shape.discs]
    polys = []
    for p in shape.polys:
        v = np.asarray(p, dtype=float)
        m = len(v)
        out = []
        for i in range(m):
            a, b = v[i], v[(i + 1) % m]
            e = b - a
            n = np.array([e[1], -e[0]]) / math.hypot(*e)  # outward normal of a counter-clockwise edge
            out += [a + r * n, b + r * n]
            discs.append((float(a[0]), float(a[1]), r))
        polys.append(tuple((float(x), float(y)) for x, y in out))
    return Shape(shape.kind, f"{shape.spec}+inflated={r:.12g}", discs=tuple(discs), polys=tuple(polys),
                 rotational=shape.rotational)

