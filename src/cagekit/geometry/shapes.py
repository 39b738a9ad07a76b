"""Planar rigid objects.

A :class:`Shape` is an immutable object described in its own body frame as a union of primitives
(discs and convex polygons); that covers circles, squares, rectangles, any convex polygon, the
dissertation's "egg" (the convex hull of two circles), non-convex simple polygons (split into convex
parts, :mod:`cagekit.geometry.decompose`) and unions of these (``union:PART|PART|...``, with
off-centre discs ``disc:x=X,y=Y,radius=R``), and it lets every shape use the same exact distance
kernels.  The class itself is in :mod:`cagekit.geometry.body`; spec strings are read by
:mod:`cagekit.geometry.specs` (shared with the spatial solids).

A pose is ``(x, y, beta)``: the body frame's origin in the hand frame and its rotation (rad,
counter-clockwise).
"""

from __future__ import annotations

import math
import re

import numpy as np

from cagekit.errors import UserError
from cagekit.geometry.body import Shape, transform_points  # noqa: F401  (Shape: the constructors' type)
from cagekit.geometry.specs import fmt_number as _fmt
from cagekit.geometry.specs import positive, spec_params, split_spec

__all__ = ["Shape", "circle", "square", "rectangle", "egg", "polygon", "disc", "union", "parse_object"]


def circle(radius: float, *, source: str | None = None) -> Shape:
    """A circle of the given radius centred on its reference point."""
    r = positive("radius", radius, source)
    return Shape("circle", f"circle:radius={_fmt(r)}", discs=((0.0, 0.0, r),), rotational=False)


def rectangle(width: float, height: float, *, source: str | None = None) -> Shape:
    """A ``width`` (body x) by ``height`` (body y) rectangle centred on its reference point."""
    w = positive("width", width, source) / 2
    h = positive("height", height, source) / 2
    poly = ((-w, -h), (w, -h), (w, h), (-w, h))
    return Shape("rect", f"rect:width={_fmt(2 * w)},height={_fmt(2 * h)}", polys=(poly,))


def square(side: float, *, source: str | None = None) -> Shape:
    """A square of the given side centred on its reference point."""
    s = positive("side", side, source) / 2
    poly = ((-s, -s), (s, -s), (s, s), (-s, s))
    return Shape("square", f"square:side={_fmt(2 * s)}", polys=(poly,))


def egg(r1: float, r2: float, offset: float, *, source: str | None = None) -> Shape:
    """The convex hull of two circles: radius ``r1`` at (-offset/2, 0), ``r2`` at (+offset/2, 0).

    The reference point is the midpoint of the two centres.  The hull is the union of the two discs
    and the quadrilateral between the outer tangent points, so distances stay exact.
    """
    r1 = positive("r1", r1, source)
    r2 = positive("r2", r2, source)
    if not (isinstance(offset, (int, float)) and math.isfinite(offset) and offset >= 0):
        raise UserError(f"must be a finite number >= 0, got {offset!r}", source=source, field="offset")
    spec = f"egg:r1={_fmt(r1)},r2={_fmt(r2)},offset={_fmt(offset)}"
    d = float(offset)
    c1 = np.array([-d / 2, 0.0])
    c2 = np.array([d / 2, 0.0])
    if d <= abs(r1 - r2):  # one circle contains the other: the hull is the larger disc
        big = (c1, r1) if r1 >= r2 else (c2, r2)
        return Shape("egg", spec, discs=((float(big[0][0]), float(big[0][1]), big[1]),), rotational=d > 0)
    g = math.acos((r1 - r2) / d)  # angle between the centre line and the tangent-point normals
    n_plus = np.array([math.cos(g), math.sin(g)])
    n_minus = np.array([math.cos(g), -math.sin(g)])
    quad = (c1 + r1 * n_minus, c2 + r2 * n_minus, c2 + r2 * n_plus, c1 + r1 * n_plus)
    # The normals point from c1's side; the quad is the band between the two tangent lines.
    quad = tuple((float(p[0]), float(p[1])) for p in _ccw(np.array(quad)))
    return Shape("egg", spec, discs=((c1[0], c1[1], r1), (c2[0], c2[1], r2)), polys=(quad,))


def _ccw(p: np.ndarray) -> np.ndarray:
    c = p.mean(axis=0)
    order = np.argsort(np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0]))
    return p[order]


def _boundary_order(hull_indices, n: int) -> bool:
    """True when the vertex order 0, 1, ..., n-1 walks the hull (given counter-clockwise) either way round."""
    h = list(int(i) for i in hull_indices)
    k = h.index(0)
    h = h[k:] + h[:k]
    return h == list(range(n)) or h == [0] + list(range(n - 1, 0, -1))


def polygon(vertices, *, source: str | None = None) -> Shape:
    """A simple polygon with the given vertices (body frame); at least 3, distinct, positive area.

    The vertices are listed in order around the boundary, counter-clockwise or clockwise, starting
    anywhere (the shape stores them counter-clockwise, from the lowest x, then y).  A convex polygon is
    one primitive.  A non-convex one (a reflex vertex, e.g. an L or a star) is stored as a union of
    convex parts (:func:`cagekit.geometry.decompose.convex_parts`: ear clipping merged greedily), whose
    union is the polygon exactly; its outline is kept for figures.  An order whose edges cross (a
    self-intersecting polygon) is rejected.  Vertices on the straight line between their neighbours
    are dropped, and so is a closing vertex equal to the first one (``0 0;1 0;0 1;0 0``).
    """
    from scipy.spatial import ConvexHull, QhullError

    from cagekit.geometry import decompose as dc

    try:
        v = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        raise UserError("vertices must be a list of (x, y) pairs", source=source, field="vertices") from None
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise UserError("a polygon needs at least 3 (x, y) vertices", source=source, field="vertices")
    if not np.all(np.isfinite(v)):
        raise UserError("vertices must be finite numbers (no NaN or inf)", source=source, field="vertices")
    if len(v) > 3 and np.array_equal(v[0], v[-1]):
        v = v[:-1]  # a closed ring: the last vertex repeats the first
    if len(np.unique(v, axis=0)) != len(v):
        raise UserError("the vertices must be distinct (a vertex is repeated)", source=source, field="vertices")
    try:
        hull = ConvexHull(v)
    except QhullError:
        raise UserError("the vertices are collinear or coincide: a polygon needs positive area",
                        source=source, field="vertices") from None
    crossing = UserError("the vertices must be listed in order around the boundary (counter-clockwise or "
                         "clockwise); in the order given the edges cross (a self-intersecting polygon)",
                         source=source, field="vertices")
    if len(hull.vertices) == len(v):
        if not _boundary_order(hull.vertices, len(v)):
            raise crossing
        ring = v[hull.vertices]  # qhull returns 2-D hull vertices counter-clockwise
    else:
        problem = dc.simple_polygon_problem(v)
        if problem == "crossing":
            raise crossing
        if problem == "area":
            raise UserError("the vertices are collinear or coincide: a polygon needs positive area",
                            source=source, field="vertices")
        ring = dc.drop_collinear(v if dc.signed_area(v) > 0 else v[::-1])
    first = min(range(len(ring)), key=lambda i: (ring[i, 0], ring[i, 1]))
    ring = np.roll(ring, -first, axis=0)  # canonical start: the lowest x (then y), whatever the input order
    poly = tuple((float(a), float(b)) for a, b in ring)
    spec = "polygon:vertices=" + ";".join(f"{_fmt(a)} {_fmt(b)}" for a, b in poly)
    if dc.is_convex(ring):
        return Shape("polygon", spec, polys=(poly,))
    try:
        parts = dc.convex_parts(np.array(poly))
    except ValueError:
        raise UserError("cannot split this polygon into convex parts (nearly degenerate vertices)",
                        source=source, field="vertices") from None
    return Shape("polygon", spec, polys=tuple(tuple((float(a), float(b)) for a, b in p) for p in parts),
                 boundary=poly)


def disc(x: float, y: float, radius: float, *, source: str | None = None) -> Shape:
    """A circle of the given radius centred at (x, y) of the body frame: a part of a :func:`union`
    (off its reference point it turns with the object, so it is rotational)."""
    r = positive("radius", radius, source)
    for name, c in (("x", x), ("y", y)):
        if not (isinstance(c, (int, float)) and math.isfinite(c)):
            raise UserError(f"must be a finite number, got {c!r}", source=source, field=name)
    spec = f"disc:x={_fmt(x)},y={_fmt(y)},radius={_fmt(r)}"
    return Shape("disc", spec, discs=((float(x), float(y), r),), rotational=(x, y) != (0, 0))


def union(parts, *, source: str | None = None) -> Shape:
    """The union of shapes (their primitives together, in one body frame), e.g. an L from two
    rectangles' polygons or a polygon with a disc at one end.

    The parts must overlap or touch: one rigid object (a UserError names a part that lies apart).  A
    union of unions is flattened.  Its reference point, the origin the pose grid places, is the body
    frame's origin of the parts' coordinates.
    """
    from cagekit.geometry.decompose import primitive_distance

    flat = []
    for p in parts:
        p = parse_object(p, source=source or "--object")
        flat += list(_union_parts(p))
    if len(flat) < 2:
        raise UserError(f"a union needs at least two parts, got {len(flat)}", source=source)
    discs = tuple(d for p in flat for d in p.discs)
    polys = tuple(q for p in flat for q in p.polys)
    prims = [("d", d) for d in discs] + [("p", np.asarray(q, dtype=float)) for q in polys]
    owner = [k for k, p in enumerate(flat) for _ in p.discs] + [k for k, p in enumerate(flat) for _ in p.polys]
    scale = max(1e-300, max(Shape("union", "", discs=discs, polys=polys).radius, 1e-300))
    seen, todo = {0}, [0]  # connected primitives, from the first
    while todo:
        i = todo.pop()
        for j in range(len(prims)):
            if j not in seen and primitive_distance(prims[i], prims[j]) <= 1e-9 * scale:
                seen.add(j)
                todo.append(j)
    if len(seen) < len(prims):
        k = owner[min(set(range(len(prims))) - seen)]
        raise UserError(f"the parts of a union must overlap or touch (one rigid object); part {k + 1} "
                        f"({flat[k].spec}) lies apart from part 1", source=source)
    rotational = bool(polys) or any((cx, cy) != (0.0, 0.0) for cx, cy, _ in discs)
    spec = "union:" + "|".join(p.spec for p in flat)
    return Shape("union", spec, discs=discs, polys=polys, rotational=rotational)


def _union_parts(shape: Shape):
    """The parts of ``shape`` as a union's parts: a union's own parts (flattened), else itself."""
    if shape.kind != "union":
        return (shape,)
    return tuple(parse_object(t) for t in shape.spec.split(":", 1)[1].split("|"))


_KINDS = {
    "circle": (circle, ("radius",)),
    "square": (square, ("side",)),
    "rect": (rectangle, ("width", "height")),
    "rectangle": (rectangle, ("width", "height")),
    "egg": (egg, ("r1", "r2", "offset")),
    "disc": (disc, ("x", "y", "radius")),
}

_ALLOWED = "circle:radius=R, square:side=S, rect:width=W,height=H, egg:r1=R1,r2=R2,offset=D, " \
           "polygon:vertices=X1 Y1;X2 Y2;X3 Y3 (convex or not), disc:x=X,y=Y,radius=R, union:PART|PART|..."


def parse_object(spec: str | Shape, *, source: str = "--object") -> Shape:
    """Parse a compact object spec such as ``circle:radius=0.15`` or ``rect:width=0.4,height=0.3``.

    ``polygon:vertices=0 0;0.2 0;0.1 0.2`` gives a polygon, convex or not (vertices in boundary order,
    see :func:`polygon`); ``disc:x=0.1,y=0,radius=0.05`` a circle off the reference point;
    ``union:PART|PART|...`` the union of parts given as specs (:func:`union`), e.g.
    ``union:polygon:vertices=0 0;0.3 0;0.3 0.1;0 0.1|disc:x=0.3,y=0.05,radius=0.08``.  Each parameter
    is given once.  Errors name what is allowed.

    Examples
    --------
    >>> disc = parse_object("circle:radius=0.15")
    >>> disc.spec, round(disc.diameter, 6)
    ('circle:radius=0.15', 0.3)
    >>> parse_object("circle:radius=-1")
    Traceback (most recent call last):
    ...
    cagekit.errors.UserError: --object: radius: must be a positive finite number, got -1.0
    """
    if isinstance(spec, Shape):
        return spec
    text = str(spec).strip()
    m = split_spec(text)
    if not m:
        raise UserError(f"cannot read object spec {text!r}; expected one of: {_ALLOWED}", source=source)
    kind, rest = m[0].lower(), m[1]
    if kind == "union":
        parts = [t.strip() for t in rest.split("|")]
        if any(not t for t in parts):
            raise UserError(f"a union is union:PART|PART|... (object specs separated by '|'), got {text!r}",
                            source=source)
        return union(parts, source=source)
    if kind == "polygon":
        m2 = re.fullmatch(r"\s*vertices\s*=\s*(.+)", rest)
        if not m2:
            raise UserError(f"polygon spec needs vertices=X1 Y1;X2 Y2;..., got {text!r}", source=source)
        try:
            verts = [[float(t) for t in pair.replace(",", " ").split()] for pair in m2.group(1).split(";")]
        except ValueError:
            raise UserError(f"polygon vertices must be numbers, got {m2.group(1)!r}", source=source,
                            field="vertices") from None
        if any(len(p) != 2 for p in verts):
            raise UserError("each polygon vertex needs exactly two numbers 'X Y'", source=source, field="vertices")
        return polygon(verts, source=source)
    if kind not in _KINDS:
        raise UserError(f"unknown object kind {kind!r}; expected one of: {_ALLOWED}", source=source)
    fn, names = _KINDS[kind]
    return fn(**spec_params(text, kind, rest, names, source), source=source)
