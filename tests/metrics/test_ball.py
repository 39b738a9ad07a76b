"""The inscribed-ball radius against analytic polytopes and an independent facet enumeration.

Reference values: analytic inradii (hypercube 1 for [-1, 1]^d; cross-polytope 1/sqrt(d); regular
simplex R/d for circumradius R; regular n-gon R cos(pi/n)), and a brute-force H-representation that
does not use qhull: every d-subset of the points spans a hyperplane; it is a facet plane when all
points lie on one side; the radius is the smallest such plane distance with the origin inside.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit.metrics import (inscribed_ball_radius, inscribed_ball_radius_batch, minkowski_ball_radius,
                             minkowski_ball_radius_batch)
from cagekit.metrics.ball import full_sum, hull_vertices


def hypercube(d: int) -> np.ndarray:
    return np.array(list(itertools.product((-1.0, 1.0), repeat=d)))


def cross_polytope(d: int) -> np.ndarray:
    return np.concatenate([np.eye(d), -np.eye(d)])


def regular_simplex(d: int, R: float = 1.0) -> np.ndarray:
    """d + 1 points at distance R from the origin with equal pairwise distances (centred)."""
    E = np.eye(d + 1) - 1.0 / (d + 1)
    # Orthonormal basis of the sum-zero hyperplane of R^(d+1).
    U, _, _ = np.linalg.svd(E)
    P = E @ U[:, :d]
    return R * P / np.linalg.norm(P, axis=1, keepdims=True)


def brute_radius(P: np.ndarray) -> float:
    """Smallest facet-plane distance with the origin strictly inside, by enumerating d-subsets."""
    d = P.shape[1]
    scale = np.abs(P).max()
    best = math.inf
    found = False
    for idx in itertools.combinations(range(len(P)), d):
        Q = P[list(idx)]
        A = Q[1:] - Q[0]
        # Normal: the null vector of A (d - 1 rows).
        _, sv, vt = np.linalg.svd(A)
        if len(sv) < d - 1 or sv[-1] < 1e-9 * scale:
            continue
        n = vt[-1]
        b = n @ Q[0]
        side = P @ n - b
        if np.all(side <= 1e-9 * scale):
            pass
        elif np.all(side >= -1e-9 * scale):
            n, b = -n, -b
        else:
            continue
        found = True
        best = min(best, b)  # signed distance from the origin to the plane: > 0 when inside
    if not found or best <= 1e-12 * scale:
        return 0.0
    return best


@pytest.mark.parametrize("d", [2, 3, 4, 5, 6])
def test_hypercube_cross_polytope_and_simplex(d):
    assert_allclose(inscribed_ball_radius(hypercube(d)), 1.0, atol=1e-12)
    assert_allclose(inscribed_ball_radius(cross_polytope(d)), 1 / math.sqrt(d), atol=1e-12)
    assert_allclose(inscribed_ball_radius(regular_simplex(d, 2.0)), 2.0 / d, atol=1e-12)
    for pts in (hypercube(d), cross_polytope(d), regular_simplex(d, 2.0)):
        assert_allclose(inscribed_ball_radius_batch(pts[None])[0], inscribed_ball_radius(pts), atol=1e-12)


def test_cube_of_the_issue():
    cube = hypercube(3)
    assert inscribed_ball_radius(cube) == pytest.approx(1.0, abs=1e-12)
    assert inscribed_ball_radius_batch(cube[None], method="compiled")[0] == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("n", [3, 4, 5, 7, 12, 40])
def test_regular_polygon_gives_its_apothem(n):
    t = 0.4 + 2 * math.pi * np.arange(n) / n
    P = 1.5 * np.stack([np.cos(t), np.sin(t)], axis=-1)
    for r in (inscribed_ball_radius(P), inscribed_ball_radius_batch(P[None], method="compiled")[0]):
        assert r == pytest.approx(1.5 * math.cos(math.pi / n), abs=1e-12)


def test_off_centre_origin_gives_the_nearest_facet():
    sq = hypercube(2) - np.array([0.3, -0.2])
    assert_allclose(inscribed_ball_radius(sq), 0.7, atol=1e-12)
    cube = hypercube(3) + np.array([0.1, 0.25, -0.5])
    assert_allclose(inscribed_ball_radius(cube), 0.5, atol=1e-12)
    assert_allclose(inscribed_ball_radius_batch(cube[None], method="compiled"), [0.5], atol=1e-12)


@pytest.mark.parametrize("d", [2, 3, 4, 5, 6])
def test_random_clouds_match_the_brute_force_facets(d):
    rng = np.random.default_rng(d)
    n = {2: 12, 3: 12, 4: 10, 5: 10, 6: 10}[d]
    for _ in range(6):
        P = rng.normal(size=(n, d)) + rng.normal(scale=0.3, size=d)
        assert_allclose(inscribed_ball_radius(P), brute_radius(P), atol=1e-9)


@pytest.mark.parametrize("d", [2, 3])
def test_compiled_matches_qhull_on_many_clouds(d):
    rng = np.random.default_rng(100 + d)
    # Mixed: Gaussian clouds, shifted ones (origin often outside), sets with many zeros and copies.
    P = rng.normal(size=(300, 60, d)) + rng.normal(scale=0.6, size=(300, 1, d))
    P[:60] += rng.normal(scale=2.5, size=(60, 1, d))
    P[100:200] *= rng.uniform(0, 1, size=(100, 60, 1)) * (rng.uniform(size=(100, 60, 1)) < 0.5)
    P[200:] = np.round(P[200:] * 2) / 2
    fast = inscribed_ball_radius_batch(P, method="compiled")
    ref = np.array([inscribed_ball_radius(p) for p in P])
    assert_allclose(fast, ref, atol=1e-10)
    assert (ref > 0).sum() > 50 and (ref == 0).sum() > 10  # both regimes exercised


def test_batch_equals_unbatched_and_ignores_nan_rows():
    rng = np.random.default_rng(5)
    for d in (2, 3, 4):
        P = rng.normal(size=(20, 15, d))
        batch = inscribed_ball_radius_batch(P)
        assert_allclose(batch, [inscribed_ball_radius(p) for p in P], atol=1e-12)
        Pn = np.concatenate([P, np.full((20, 3, d), np.nan)], axis=1)
        assert_allclose(inscribed_ball_radius_batch(Pn), batch, atol=1e-12)


@pytest.mark.parametrize("d", [2, 3, 4, 6])
def test_degenerate_sets_give_zero_without_error(d):
    rng = np.random.default_rng(d)
    cube = hypercube(d)
    cases = {
        "translated away": cube + 3.0,
        "origin on a facet": cube + np.eye(d)[0],
        "flat": np.concatenate([rng.normal(size=(30, d - 1)), np.zeros((30, 1))], axis=1),
        "duplicated": np.repeat(rng.normal(size=(d, d)), 5, axis=0),  # d distinct points: < d + 1
        "too few": rng.normal(size=(d, d)),
        "one point": np.zeros((7, d)),
        "empty": np.zeros((0, d)),
        "all nan": np.full((5, d), np.nan),
    }
    for name, P in cases.items():
        assert inscribed_ball_radius(P) == 0.0, name
        if len(P):
            assert inscribed_ball_radius_batch(P[None])[0] == 0.0, name


def test_minkowski_shortcut_equals_the_full_combination():
    rng = np.random.default_rng(9)
    for d in (2, 3, 4):
        for _ in range(8):
            A = rng.normal(size=(int(rng.integers(1, 25)), d))
            B = rng.normal(size=(int(rng.integers(1, 25)), d)) + rng.normal(scale=0.5, size=d)
            full = inscribed_ball_radius(full_sum([A, B]))
            assert_allclose(minkowski_ball_radius([A, B], method="qhull"), full, atol=1e-10)
            assert_allclose(minkowski_ball_radius([A, B]), full, atol=1e-10)
    # Flat summands (collinear, a single point) and three sets.
    A = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.5, 0.5, 0.0]])
    B = np.array([[-0.4, -0.7, 0.0], [0.2, -0.3, 0.0]])
    C = np.array([[0.0, 0.0, -0.5], [0.0, 0.3, 0.6], [-0.6, 0.1, 0.0]])
    full = inscribed_ball_radius(full_sum([A, B, C]))
    assert full > 0
    for method in ("qhull", "compiled"):
        assert_allclose(minkowski_ball_radius([A, B, C], method=method), full, atol=1e-12)


def test_minkowski_batch_equals_unbatched():
    rng = np.random.default_rng(2)
    A = rng.normal(size=(30, 12, 3))
    B = rng.normal(size=(30, 9, 3)) + 0.4
    batch = minkowski_ball_radius_batch([A, B])
    assert_allclose(batch, [inscribed_ball_radius(full_sum([a, b])) for a, b in zip(A, B)], atol=1e-10)
    assert_allclose(minkowski_ball_radius_batch([A, B], method="qhull"), batch, atol=1e-10)


def test_hull_vertices_keep_the_hull():
    rng = np.random.default_rng(4)
    for d in (2, 3):
        P = rng.normal(size=(200, d))
        V = hull_vertices(P)
        assert len(V) < len(P)
        assert_allclose(inscribed_ball_radius(V), inscribed_ball_radius(P), atol=1e-12)
    flat = np.concatenate([rng.normal(size=(50, 2)), np.zeros((50, 1))], axis=1)
    Vf = hull_vertices(flat)
    assert len(Vf) < 50 and np.all(Vf[:, 2] == 0)
    line = np.outer(np.linspace(-1, 1, 9), [1.0, 2.0, 3.0])
    assert_allclose(sorted(hull_vertices(line)[:, 0]), [-1.0, 1.0])


def test_hull_vertices_of_a_structured_five_dimensional_force_set():
    """A spatial Allegro finger's refined force set (993 distinct 6-D forces of rank 5, test pose 31 with the 0.8
    cube; qhull's default merging ran for minutes and 4 GB on it): reduced by joggled qhull to its hull vertices,
    which keep every support of the full set along 500 random directions to 1e-9 of its scale."""
    from pathlib import Path

    from cagekit.metrics.ball import hull_vertices

    P = np.load(Path(__file__).parent / "data" / "allegro_force_set_5d.npz")["points"]
    V = hull_vertices(P)
    assert 50 <= len(V) < 0.5 * len(P)
    n = np.random.default_rng(5).standard_normal((500, 6))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose((V @ n.T).max(axis=0), (P @ n.T).max(axis=0), atol=1e-9 * np.abs(P).max())
