"""The grasp-polygon cage test in free-swing configuration space, the case study and the figures."""

from __future__ import annotations

import math

import numpy as np
from numpy.testing import assert_allclose

from cagekit.caging import cage_geometry
from cagekit.geometry import circle
from cagekit.underactuated.cagespace import caging_configurations, contact_space, free_swing_points
from cagekit.underactuated.passive import PassiveGrid, passive_design_space

PI = math.pi
DESIGN = passive_design_space()[12345]  # l_p 0.689, p_w 0.411, r_d 0.1, k_d 0.0147
ARGS = (DESIGN.l_p, DESIGN.l_d, DESIGN.r_p, DESIGN.r_d, DESIGN.k_p, DESIGN.k_d, DESIGN.p_w)


def test_caging_configurations_is_the_caging_test():
    cc = caging_configurations(*ARGS, radius=0.2, n=31)
    assert cc.caged.shape == (31, 31) and 0 < cc.caged.mean() < 1
    assert not cc.caged[0, 0] and not cc.caged[-1, -1]  # open hand; both fully closed (flat on the palm)
    # Symmetric design: caging is symmetric in (theta_R, theta_L).
    assert (cc.caged == cc.caged.T).all()
    i, j = np.argwhere(cc.caged)[len(np.argwhere(cc.caged)) // 2]
    A = free_swing_points(*ARGS, theta_p=cc.theta[i], side="right")
    B = free_swing_points(*ARGS, theta_p=cc.theta[j], side="left")
    g = cage_geometry(A, B)
    assert g.l_open < 0.4 <= g.l_obj
    assert_allclose([cc.l_open[i, j], cc.l_obj[i, j]], [g.l_open, g.l_obj], atol=1e-12)


def test_caged_object_contact_space():
    r = 0.2
    cs = contact_space(*ARGS, radius=r, grid=PassiveGrid(spacing=0.05, nx=20, ny=20))
    assert cs.caged.any() and (cs.both_touch[cs.caged]).all()
    half = len(cs.centre) // 2
    assert_allclose(cs.centre[half:], cs.centre[:half] * [-1, 1])
    assert_allclose(cs.theta[half:], cs.theta[:half, ::-1])
    # At each caged contact the circle touches both fingers without penetrating them.
    sel = np.flatnonzero(cs.caged)
    A = free_swing_points(*ARGS, theta_p=cs.theta[sel, 0], side="right")
    B = free_swing_points(*ARGS, theta_p=cs.theta[sel, 1], side="left")
    from cagekit.geometry import segment_distance

    for P in (A, B):
        seg = np.concatenate([P[:, :-1], P[:, 1:]], axis=-1)
        pose = np.concatenate([cs.centre[sel], np.zeros((len(sel), 1))], -1)[:, None]
        d = segment_distance(circle(r), pose, seg).min(axis=-1)
        assert_allclose(d, 0.0, atol=1e-8)
    # The closed hand cannot let the circle through, and nearly always it fits inside the polygon.
    g = cage_geometry(A, B)
    assert (g.l_open <= 2 * r + 1e-12).all()
    assert (g.l_obj >= 2 * r - 1e-9).mean() > 0.9


def test_case_study_moves_the_low_energy_region_to_the_thumb():
    from cagekit.underactuated.casestudy import closing_study

    st = closing_study(tendon_inputs=(0.2, 0.6, 1.0), nx=21, ny=13)
    assert st.inputs.shape == (3,)
    assert_allclose(st.field.inputs[st.inputs], [[0.2, PI / 2], [0.6, PI / 2], [1.0, PI / 2]])
    assert not st.settled_held[0]  # barely closed: the hand holds the circle nowhere
    assert st.settled_held[1] and st.settled_held[2]
    # Closing squeezes the circle toward the thumb (x = -0.25) and the palm.
    assert st.centroid[2, 0] < st.centroid[1, 0] and st.centroid[2, 1] < st.centroid[1, 1]
    assert st.low[2].sum() < st.low[1].sum()
    assert st.settled[2, 0] < 0.0 and st.settled[2, 1] < 0.3


def test_figures(tmp_path):
    from cagekit.plotting.underactuated import plot_cage_space, plot_closing_study, plot_free_swing
    from cagekit.underactuated.casestudy import closing_study

    plot_free_swing("builtin:t42", path=tmp_path / "free.png")
    plot_free_swing(DESIGN, n_poses=5, path=tmp_path / "free_design.png")
    plot_cage_space(DESIGN, 0.2, n=31, grid=PassiveGrid(spacing=0.1, nx=10, ny=10), path=tmp_path / "cage.png")
    plot_closing_study(closing_study(tendon_inputs=(0.4, 1.0), nx=15, ny=9), path=tmp_path / "study.png")
    for name in ("free", "free_design", "cage", "study"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10000
