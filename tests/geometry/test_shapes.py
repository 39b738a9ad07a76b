"""Object construction, the compact spec strings and their errors, and the egg as a convex hull."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.spatial import ConvexHull

from cagekit.errors import UserError
from cagekit.geometry import egg, parse_object, polygon, rectangle, segment_distance, segment_gap, square


# --- spec strings -----------------------------------------------------------------------------
def test_parse_circle():
    s = parse_object("circle:radius=0.15")
    assert s.kind == "circle" and s.spec == "circle:radius=0.15"
    assert_allclose(np.array(s.discs, dtype=float), [[0.0, 0.0, 0.15]], atol=0)
    assert not s.rotational and s.period == math.inf
    assert_allclose(s.radius, 0.15, atol=1e-15)
    assert_allclose(s.diameter, 0.3, rtol=1e-4)  # from a 720-point outline: chord error < 1e-5


def test_parse_square():
    s = parse_object("square:side=0.3")
    assert s.kind == "square" and s == square(0.3)
    verts = np.array(s.polys[0])
    assert_allclose(np.sort(np.abs(verts), axis=None), np.full(8, 0.15), atol=1e-15)  # corners at (+-0.15, +-0.15)
    assert_allclose(s.period, math.pi / 2, atol=0)
    assert_allclose(s.radius, 0.15 * math.sqrt(2), atol=1e-15)  # half diagonal


def test_parse_rect_and_alias():
    s = parse_object("rect:width=0.4,height=0.3")
    assert s == rectangle(0.4, 0.3) == parse_object("rectangle: width = 0.4 , height = 0.3")
    verts = np.array(s.polys[0])
    assert_allclose(verts.max(axis=0), [0.2, 0.15], atol=1e-15)
    assert_allclose(verts.min(axis=0), [-0.2, -0.15], atol=1e-15)
    assert_allclose(s.period, math.pi, atol=0)
    assert_allclose(s.min_width, 0.3, atol=1e-12)  # narrowest caliper = height


def test_parse_egg():
    s = parse_object("egg:r1=0.1,r2=0.18,offset=0.2")
    assert s == egg(0.1, 0.18, 0.2)
    # Small disc at (-offset/2, 0), large at (+offset/2, 0), reference point at their midpoint.
    assert_allclose(np.array(s.discs, dtype=float), [[-0.1, 0.0, 0.1], [0.1, 0.0, 0.18]], atol=1e-15)
    assert s.rotational
    assert_allclose(s.diameter, 0.1 + 0.2 + 0.18, rtol=1e-4)  # r1 + offset + r2 along the axis


def test_parse_egg_contained_circle_is_the_larger_disc():
    # offset <= |r2 - r1|: the small circle lies inside the large one, the hull is the large disc.
    s = parse_object("egg:r1=0.125,r2=0.225,offset=0.1")
    assert_allclose(np.array(s.discs, dtype=float), [[0.05, 0.0, 0.225]], atol=1e-15)
    assert s.polys == ()


def test_parse_polygon():
    s = parse_object("polygon:vertices=0 0;0.2 0;0.1 0.2")
    assert s.kind == "polygon"
    v = np.array(s.polys[0])
    assert len(v) == 3
    # Counter-clockwise: positive shoelace area = 0.2 * 0.2 / 2.
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    assert_allclose(area, 0.02, atol=1e-15)
    # Any vertex order gives the same (canonical) shape.
    assert parse_object("polygon:vertices=0.1 0.2;0.2 0;0 0") == s


@pytest.mark.parametrize("spec,field,allowed", [
    ("circle:radius=-0.1", "radius", "positive"),
    ("circle:radius=0", "radius", "positive"),
    ("circle:radius=abc", "radius", "number"),
    ("circle:radius=nan", "radius", "finite"),
    ("circle:diameter=0.3", "diameter", "circle takes radius"),
    ("square:side=inf", "side", "finite"),
    ("rect:width=0.4,height=-1", "height", "positive"),
    ("egg:r1=0.1,r2=0.2,offset=-0.1", "offset", ">= 0"),
    ("polygon:vertices=0 0;1 0", "vertices", "at least 3"),
    ("polygon:vertices=0 0;1 0;2 0", "vertices", "collinear"),
    ("polygon:vertices=0 0;1 x;2 0", "vertices", "numbers"),
    ("polygon:vertices=0 0 1;1 0;2 1", "vertices", "two numbers"),
])
def test_parse_object_field_errors(spec, field, allowed):
    with pytest.raises(UserError) as exc:
        parse_object(spec)
    err = exc.value
    assert err.field == field
    assert err.source == "--object"
    msg = str(err)
    assert field in msg and allowed in msg and "--object" in msg


@pytest.mark.parametrize("spec,missing", [
    ("rect:width=0.4", "height"),
    ("egg:r1=0.1,r2=0.2", "offset"),
    ("circle:", "radius"),
])
def test_parse_object_missing_parameter(spec, missing):
    with pytest.raises(UserError, match=f"missing {missing}"):
        parse_object(spec)


@pytest.mark.parametrize("spec", ["blob:size=1", "circle", "0.15", "", "polygon:0 0;1 0;0 1"])
def test_parse_object_unknown_kind_lists_what_is_allowed(spec):
    with pytest.raises(UserError) as exc:
        parse_object(spec)
    msg = str(exc.value)
    assert "--object" in msg
    if not spec.startswith("polygon"):
        # The message lists every allowed form.
        for form in ("circle:radius=", "square:side=", "rect:width=", "egg:r1=", "polygon:vertices="):
            assert form in msg
    else:
        assert "vertices=" in msg


def test_non_convex_polygon_is_a_union_of_convex_parts():
    # An arrow head: (0.5, 0.2) is a reflex vertex, inside the hull of the others (refused before
    # issue 19; now split into convex parts, tests/geometry/test_nonconvex.py).
    s = polygon([(0, 0), (1, 0), (1, 1), (0.5, 0.2), (0, 1)])
    assert s.kind == "polygon" and len(s.polys) == 3 and not s.convex  # diagonals from the reflex vertex
    assert parse_object("polygon:vertices=0 0;1 0;1 1;0.5 0.2;0 1") == s


def test_constructor_errors_name_the_field():
    with pytest.raises(UserError) as exc:
        square(float("nan"))
    assert exc.value.field == "side"
    with pytest.raises(UserError) as exc:
        polygon([(0, 0), (1, float("inf")), (0, 1)])
    assert exc.value.field == "vertices"


# --- the egg is the convex hull of its two circles ------------------------------------------------
N_HULL = 2000  # points per circle; the inscribed polygon is within r (1 - cos(pi / N)) < 3e-7 of the circle


def _hull_distance(hull_pts: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Brute-force distance between segment ab and the convex polygon hull_pts (CCW), in NumPy."""
    P = hull_pts
    Q = np.roll(P, -1, axis=0)

    def inside(p):
        cross = (Q[:, 0] - P[:, 0]) * (p[1] - P[:, 1]) - (Q[:, 1] - P[:, 1]) * (p[0] - P[:, 0])
        return bool(np.all(cross >= 0))

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    if inside(a) or inside(b):
        return 0.0
    d1, d2 = orient(P, Q, a), orient(P, Q, b)
    d3, d4 = orient(a, b, P), orient(a, b, Q)
    if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
        return 0.0

    def pt_seg(p, s0, s1):  # p (m, 2) to segments s0 -> s1 (m, 2) or a single segment
        e = s1 - s0
        den = np.maximum((e * e).sum(-1), 1e-300)
        t = np.clip(((p - s0) * e).sum(-1) / den, 0.0, 1.0)
        return np.linalg.norm(p - (s0 + t[..., None] * e), axis=-1)

    return float(min(pt_seg(a[None], P, Q).min(), pt_seg(b[None], P, Q).min(), pt_seg(P, a[None], b[None]).min()))


def _egg_hull(r1, r2, d):
    t = np.linspace(0.0, 2 * np.pi, N_HULL, endpoint=False)
    ring = np.stack([np.cos(t), np.sin(t)], axis=-1)
    pts = np.concatenate([np.array([-d / 2, 0.0]) + r1 * ring, np.array([d / 2, 0.0]) + r2 * ring])
    return pts[ConvexHull(pts).vertices]  # CCW in 2-D


@settings(max_examples=60, deadline=None)
@given(
    r1=st.floats(0.05, 0.3), r2=st.floats(0.05, 0.3), d=st.floats(0.0, 0.5),
    ends=st.lists(st.floats(-0.9, 0.9), min_size=4, max_size=4),
    pose=st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-math.pi, math.pi)),
)
def test_egg_distance_equals_distance_to_hull_of_two_circles(r1, r2, d, ends, pose):
    e = egg(r1, r2, d)
    hull = _egg_hull(r1, r2, d)
    # Move the segment into the egg's body frame to compare with the body-frame hull.
    x, y, b = pose
    c, s = math.cos(b), math.sin(b)
    a = np.array(ends[:2])
    q = np.array(ends[2:])
    to_body = lambda p: np.array([c * (p[0] - x) + s * (p[1] - y), -s * (p[0] - x) + c * (p[1] - y)])  # noqa: E731
    expected = _hull_distance(hull, to_body(a), to_body(q))
    got = float(segment_distance(e, pose, np.concatenate([a, q])))
    # Tolerance: the sampled hull is inscribed in the true one, at most max(r) (1 - cos(pi/N)) inside.
    assert_allclose(got, expected, atol=1e-6)
    g = float(segment_gap(e, pose, np.concatenate([a, q])))
    if expected > 1e-6:
        assert g > 0.0
    elif expected == 0.0 and got == 0.0:
        assert g <= 1e-9


@pytest.mark.parametrize("beta", [0.0, 0.4, 2.0])
def test_support_and_min_y_match_dense_outline(any_shape, beta):
    # Brute force: the lowest point and the support in 8 directions from a 4096-point outline (chord
    # error r (1 - cos(pi / 4096)) < 1e-7 for discs; polygon vertices are exact).
    from cagekit.geometry import shape_min_y

    pose = (0.3, 0.7, beta)
    pts = any_shape.outline(4096, pose)
    assert_allclose(shape_min_y(any_shape, pose), pts[:, 1].min(), atol=1e-7)
    ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    body = any_shape.outline(4096)
    assert_allclose(any_shape.support(u), (u @ body.T).max(axis=1), atol=1e-7)


def test_self_intersecting_polygon_rejected():
    # The hull of these five points is a convex pentagon, but in this order the edges
    # (0.1, 0.1)-(0, 0.1) and (0.05, 0.2)-(0, 0) cross: not the hull's boundary.
    with pytest.raises(UserError, match="self-intersecting") as exc:
        parse_object("polygon:vertices=0 0;0.1 0;0.1 0.1;0 0.1;0.05 0.2")
    assert exc.value.field == "vertices"
    # The same vertices in boundary order, either way round, from any start, are accepted.
    ccw = parse_object("polygon:vertices=0 0;0.1 0;0.1 0.1;0.05 0.2;0 0.1")
    assert parse_object("polygon:vertices=0.05 0.2;0.1 0.1;0.1 0;0 0;0 0.1") == ccw
    assert parse_object("polygon:vertices=0 0;0.1 0;0.1 0.1;0.05 0.2;0 0.1;0 0") == ccw  # closed ring
    with pytest.raises(UserError, match="repeated"):
        parse_object("polygon:vertices=0 0;0.1 0;0.1 0;0 0.1")


@pytest.mark.parametrize("spec,key", [("circle:radius=0.1,radius=0.2", "radius"),
                                      ("rect:width=0.1,height=0.2,width=0.3", "width")])
def test_duplicate_object_parameters_rejected(spec, key):
    with pytest.raises(UserError, match="twice") as exc:
        parse_object(spec)
    assert exc.value.field == key and key in str(exc.value)
