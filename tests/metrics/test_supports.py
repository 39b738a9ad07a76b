"""top_supporters against a full sort of the supports (ties to the lower index)."""

from __future__ import annotations

import numpy as np

from cagekit.metrics.supports import top_supporters


def _by_sort(F, normals, m):
    live = np.flatnonzero(np.any(F != 0.0, axis=1))
    out = set()
    for n in np.atleast_2d(normals):
        s = np.array([sum(F[i, j] * n[j] for j in range(F.shape[1])) for i in live])  # the kernel's summation order
        order = np.lexsort((live, -s))  # largest support first, then the lower index
        out.update(live[order[:m]].tolist())
    return np.array(sorted(out), dtype=np.int64)


def test_top_supporters_equals_a_full_sort_with_ties_to_the_lower_index():
    rng = np.random.default_rng(17)
    ties = 0
    for trial in range(300):
        N, k, m, d = int(rng.integers(1, 400)), int(rng.integers(1, 12)), int(rng.integers(1, 9)), int(rng.integers(2, 7))
        if trial % 2:  # continuous supports
            F, normals = rng.normal(size=(N, d)), rng.normal(size=(k, d))
            F[rng.random(N) < 0.3] = 0.0
        else:  # small integers: many equal supports
            F, normals = rng.integers(-2, 3, size=(N, d)).astype(float), rng.integers(-1, 2, size=(k, d)).astype(float)
            ties += 1
        assert np.array_equal(top_supporters(F, normals, m), _by_sort(F, normals, m))
    assert ties == 150


def test_top_supporters_skips_zero_rows_and_empty_inputs():
    F = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [-1.0, 0.0]])
    assert top_supporters(F, np.array([[1.0, 0.0]]), 3).tolist() == [1, 3]  # fewer non-zero rows than m: all
    assert top_supporters(F, np.array([[1.0, 0.0]]), 1).tolist() == [1]
    assert top_supporters(F, np.array([[-1.0, 0.0]]), 1).tolist() == [3]
    assert top_supporters(np.zeros((0, 2)), np.array([[1.0, 0.0]]), 2).tolist() == []
    assert top_supporters(F, np.zeros((0, 2)), 2).tolist() == []
    assert top_supporters(np.zeros((4, 2)), np.array([[1.0, 0.0]]), 2).tolist() == []
