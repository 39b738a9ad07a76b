"""Non-convex polygons (as unions of convex parts) and unions of shapes (issue 19, item 6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.path import Path

from cagekit.errors import UserError
from cagekit.geometry import segment_distance
from cagekit.geometry.decompose import convex_parts, is_convex, signed_area, union_outline
from cagekit.geometry.shapes import parse_object, polygon

L_RING = [(0, 0), (0.3, 0), (0.3, 0.1), (0.1, 0.1), (0.1, 0.3), (0, 0.3)]
STAR = [(math.cos(t) * (0.3 if i % 2 == 0 else 0.12), math.sin(t) * (0.3 if i % 2 == 0 else 0.12))
        for i, t in enumerate(np.linspace(0, 2 * np.pi, 10, endpoint=False))]
COMB = [(0, 0), (0.5, 0), (0.5, 0.3), (0.4, 0.3), (0.4, 0.1), (0.3, 0.1), (0.3, 0.3), (0.2, 0.3), (0.2, 0.1),
        (0.1, 0.1), (0.1, 0.3), (0, 0.3)]


def _spec(ring):
    return "polygon:vertices=" + ";".join(f"{x:.12g} {y:.12g}" for x, y in ring)


@pytest.mark.parametrize("ring", [L_RING, STAR, COMB, L_RING[::-1]], ids=["L", "star", "comb", "L-clockwise"])
def test_convex_parts_tile_the_polygon(ring):
    s = polygon(ring)
    v = np.array(ring, dtype=float)
    assert not s.convex and len(s.polys) >= 2
    parts = [np.array(p) for p in s.polys]
    assert all(is_convex(p) for p in parts)  # each part strictly convex, counter-clockwise
    assert sum(signed_area(p) for p in parts) == pytest.approx(abs(signed_area(v)), rel=1e-12)
    # points inside the polygon are inside exactly the parts' union
    rng = np.random.default_rng(0)
    lo, hi = v.min(axis=0), v.max(axis=0)
    pts = lo + (hi - lo) * rng.random((4000, 2))
    inside = Path(v).contains_points(pts)
    in_parts = np.any([Path(p).contains_points(pts) for p in parts], axis=0)
    assert inside.sum() > 500 and np.array_equal(inside, in_parts)


def test_hertel_mehlhorn_merges_the_triangles():
    # an L needs two convex parts; the comb (4 reflex vertices) at most 4 * optimal (5) parts
    assert len(convex_parts(np.array(L_RING, dtype=float))) == 2
    assert len(polygon(COMB).polys) <= 5 * 2


def _brute_distance(ring, pose, seg):
    """Distance from segment seg to the filled polygon ring at pose, by brute force over its edges."""
    x, y, b = pose
    c, s = math.cos(b), math.sin(b)
    v = np.array(ring, dtype=float) @ np.array([[c, -s], [s, c]]).T + [x, y]
    a, e = np.array(seg[:2]), np.array(seg[2:])
    if Path(v).contains_point(a) or Path(v).contains_point(e):
        return 0.0

    def pt_seg(p, q0, q1):
        d = q1 - q0
        t = np.clip(np.dot(p - q0, d) / np.dot(d, d), 0, 1)
        return float(np.hypot(*(q0 + t * d - p)))

    def cross(u, w):
        return float(u[0] * w[1] - u[1] * w[0])

    best = math.inf
    for i in range(len(v)):
        q0, q1 = v[i], v[(i + 1) % len(v)]
        d1 = cross(e - a, q0 - a)
        d2 = cross(e - a, q1 - a)
        d3 = cross(q1 - q0, a - q0)
        d4 = cross(q1 - q0, e - q0)
        if d1 * d2 < 0 and d3 * d4 < 0:
            return 0.0
        best = min(best, pt_seg(a, q0, q1), pt_seg(e, q0, q1), pt_seg(q0, a, e), pt_seg(q1, a, e))
    return best


@pytest.mark.parametrize("ring", [L_RING, STAR, COMB], ids=["L", "star", "comb"])
def test_segment_distance_to_a_non_convex_polygon_is_exact(ring):
    shape = polygon(ring)
    rng = np.random.default_rng(1)
    for _ in range(200):
        pose = (rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-math.pi, math.pi))
        seg = rng.uniform(-0.5, 0.5, 4)
        assert float(segment_distance(shape, pose, seg)) == pytest.approx(_brute_distance(ring, pose, seg),
                                                                           abs=1e-9)


def test_spec_round_trip_and_canonical_form():
    s = parse_object(_spec(L_RING[2:] + L_RING[:2]))  # any start, either orientation
    assert s == parse_object(_spec(L_RING[::-1])) == polygon(L_RING)
    assert s.spec == "polygon:vertices=0 0;0.3 0;0.3 0.1;0.1 0.1;0.1 0.3;0 0.3"
    again = parse_object(s.spec)
    assert again.polys == s.polys and again.boundary == s.boundary
    assert np.allclose(s.outline(), L_RING)  # figures draw the polygon, not its hull
    # a vertex on a straight edge is dropped; the rest stays a convex square
    sq = parse_object("polygon:vertices=0 0;0.1 0;0.2 0;0.2 0.2;0 0.2")
    assert sq.convex and sq.spec == "polygon:vertices=0 0;0.2 0;0.2 0.2;0 0.2"


@pytest.mark.parametrize("spec", ["polygon:vertices=0 0;1 1;1 0;0 1",  # a bow tie
                                  "polygon:vertices=0 0;1 0;1 1;0.5 -0.5;0 1",  # an edge crosses another
                                  "polygon:vertices=0 0;0.3 0;0.3 0.1;0.1 0.1;0.1 0.3;0 0.3;0.2 0.3"])
def test_self_intersecting_polygons_are_still_refused(spec):
    with pytest.raises(UserError, match="self-intersecting") as exc:
        parse_object(spec)
    assert exc.value.field == "vertices"


# --- unions -----------------------------------------------------------------------------------------------
L_UNION = "union:polygon:vertices=0 0;0.3 0;0.3 0.1;0 0.1|polygon:vertices=0 0;0.1 0;0.1 0.3;0 0.3"


def test_a_union_of_two_rectangles_is_the_l_polygon():
    u, p = parse_object(L_UNION), polygon(L_RING)
    assert u.kind == "union" and u.rotational and len(u.polys) == 2
    assert parse_object(u.spec) == u and u.spec == L_UNION
    rng = np.random.default_rng(2)
    for _ in range(100):
        pose = (rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-math.pi, math.pi))
        seg = rng.uniform(-0.5, 0.5, 4)
        assert float(segment_distance(u, pose, seg)) == pytest.approx(float(segment_distance(p, pose, seg)),
                                                                       abs=1e-12)
    assert u.diameter == pytest.approx(p.diameter) and u.min_width == pytest.approx(p.min_width)
    ring = u.outline()
    assert signed_area(ring) == pytest.approx(signed_area(np.array(L_RING, float)))
    assert {tuple(np.round(q, 9)) for q in L_RING} <= {tuple(np.round(q, 9)) for q in ring}


def test_union_with_discs_outline_and_symmetry():
    u = parse_object("union:circle:radius=0.1|disc:x=0.15,y=0,radius=0.08|disc:x=-0.15,y=0,radius=0.08")
    assert u.rotational and u.mirror_symmetric and len(u.discs) == 3
    out = u.outline(90)
    assert np.max(out[:, 0]) == pytest.approx(0.23, abs=1e-9) and np.max(out[:, 1]) == pytest.approx(0.1, abs=1e-3)
    # the waist between the discs is traced (the hull would bridge it at y = 0.1)
    waist = out[np.abs(out[:, 0] - 0.09) < 0.01]
    assert len(waist) and np.max(waist[:, 1]) < 0.08
    assert u.diameter == pytest.approx(0.46)
    assert not parse_object("union:circle:radius=0.1|circle:radius=0.05").rotational  # concentric discs
    ring = union_outline([], [((0, 0), (2, 0), (2, 1), (0, 1)), ((0, 0), (1, 0), (1, 2), (0, 2))])
    assert signed_area(ring) == pytest.approx(3.0)


@pytest.mark.parametrize("spec,words", [
    ("union:circle:radius=0.1|disc:x=1,y=0,radius=0.1", "part 2 (disc:x=1,y=0,radius=0.1) lies apart"),
    ("union:circle:radius=0.1", "at least two parts"),
    ("union:circle:radius=0.1||square:side=0.1", "separated by '|'"),
    ("union:circle:radius=0.1|blob:r=1", "unknown object kind"),
    ("disc:x=0,y=inf,radius=0.1", "y: must be a finite number"),
])
def test_union_errors(spec, words):
    with pytest.raises(UserError) as exc:
        parse_object(spec)
    assert words in str(exc.value) and str(exc.value).startswith("--object")


def test_nested_unions_are_flattened():
    inner = "union:square:side=0.2|disc:x=0.1,y=0,radius=0.05"
    u = parse_object(f"union:{inner.split(':', 1)[1]}|disc:x=-0.1,y=0,radius=0.05")
    assert u == parse_object(f"union:{inner}|disc:x=-0.1,y=0,radius=0.05".replace("union:union:", "union:"))
    assert u.spec.count("union:") == 1 and len(u.discs) == 2
