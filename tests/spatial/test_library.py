"""The built-in spatial hand library (SPEC section 8): names, actuators, DH tables, placements, and the
Allegro checked against its published model (SimLab allegro_hand_description_right.urdf)."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit.errors import UserError
from cagekit.spatial import builtin_spatial_hands, load_spatial_hand
from cagekit.spatial.fk import finger_points
from cagekit.spatial.handfile import spatial_hand_from_dict

PI = math.pi

#: name -> (actuators, per finger the DH rows (type, a, alpha, d, theta)) from SPEC section 8.
TABLE = {
    "t42": 2, "t42f": 4, "model_o": 5, "model_of": 8, "model_q": 6, "model_qf": 10, "h1": 8, "h2": 8,
    "model_b": 11, "allegro": 16,
}
DH = {
    "t42f": [[("R", 0.63, 0, 0, 0), ("R", 0.37, 0, 0, 0)]] * 2,
    "model_of": [[("R", 0.403, PI / 2, 0, 0), ("R", 0.63, 0, 0, 0), ("R", 0.37, 0, 0, 0)]] * 2
    + [[("R", 0.63, 0, 0, 0), ("R", 0.37, 0, 0, 0)]],
    "model_qf": [[("R", 0.6, 0, 0, 0), ("R", 0.4, 0, 0, 0)]] * 2
    + [[("R", 0.25, PI / 2, 0, 0), ("R", 0.6, 0, 0, 0), ("R", 0.4, 0, 0, 0)]] * 2,
    "h1": [[("R", 0, PI / 2, 0, 0), ("P", 0, PI / 2, 0.5, -PI / 2), ("R", 0.5, 0, 0, 0)]] * 2
    + [[("P", 0, PI / 2, 0.5, 0), ("R", 0.5, 0, 0, 0)]],
    "h2": [[("P", 0, PI / 2, 0.5, 0), ("R", 0.5, 0, 0, 0)]] * 4,
    "model_b": [[("P", 0, PI / 2, 0.33, 0), ("R", 0.33, 0, 0, 0), ("R", 0.33, 0, 0, 0)]] * 2
    + [[("R", 0.25, PI / 2, 0, 0), ("R", 0.6, 0, 0, 0), ("R", 0.4, 0, 0, 0)]] * 2,
    "allegro": [[("R", 0, PI / 2, 0, 0), ("R", 0.54, 0, 0, 0), ("R", 0.384, 0, 0, 0), ("R", 0.387, 0, 0, 0)]] * 3
    + [[("R", 0.621, 0, 0, 0), ("R", 0, -PI / 2, 0, 0), ("R", 0.514, 0, 0, 0), ("R", 0.387, 0, 0, 0)]],
}


def test_library_names_and_actuators():
    assert set(builtin_spatial_hands()) == set(TABLE)
    for name, n in TABLE.items():
        assert load_spatial_hand(f"spatial:{name}").n_actuators == n


@pytest.mark.parametrize("name", sorted(DH))
def test_dh_tables_match_the_spec(name):
    h = load_spatial_hand(f"spatial:{name}")
    assert len(h.fingers) == len(DH[name])
    for f, rows in zip(h.fingers, DH[name]):
        got = [(j.type, j.a, j.alpha, j.d, j.theta) for j in f.joints]
        assert [g[0] for g in got] == [r[0] for r in rows]
        assert_allclose(np.array([g[1:] for g in got]), np.array([r[1:] for r in rows]), atol=1e-12)


@pytest.mark.parametrize("name", ["t42", "model_o", "model_q"])
def test_underactuated_variants_couple_each_fingers_flexion_pair(name):
    ua, fa = load_spatial_hand(f"spatial:{name}"), load_spatial_hand(f"spatial:{name}f")
    for fu, ff in zip(ua.fingers, fa.fingers):
        assert fu.coupling is not None and ff.coupling is None
        assert fu.joints == ff.joints and np.allclose(fu.base, ff.base)
        assert fu.n_actuators == fu.n_joints - 1


@pytest.mark.parametrize("name", sorted(TABLE))
def test_flexing_fingers_close_toward_the_palm_centre(name):
    # closing the flexion joints (revolute, axis parallel to the palm at the open configuration; the others
    # held) brings each fingertip nearer the palm's normal axis or lifts it: fingers face across the palm
    from cagekit.spatial.fk import finger_frames

    h = load_spatial_hand(f"spatial:{name}")
    for f in h.fingers:
        lo, hi = f.lo.copy(), f.hi.copy()
        frames = finger_frames(f, lo)
        mid = lo.copy()
        for j, jt in enumerate(f.joints):
            if jt.type == "R" and abs(frames[j, 2, 2]) < 0.5:
                mid[j] = lo[j] + 0.6 * (hi[j] - lo[j])
        p0, p1 = finger_points(f, lo)[-1], finger_points(f, mid)[-1]
        assert np.hypot(p1[0], p1[1]) < np.hypot(p0[0], p0[1]) + 1e-9 or p1[2] > p0[2], (name, f.name)


def test_allegro_against_the_published_urdf():
    """SimLab allegro_hand_description_right.urdf: finger links 0.054, 0.0384 and 0.0267 m plus the 0.012 m
    tip sphere; joint limits; finger base spacing 0.0435 m and the +-5 degree splay; thumb distal link."""
    h = load_spatial_hand("spatial:allegro")
    index, middle, ring, thumb = h.fingers
    urdf_limits = [(-0.47, 0.47), (-0.196, 1.61), (-0.174, 1.709), (-0.227, 1.618)]
    for f in (index, middle, ring):
        assert [j.range for j in f.joints] == urdf_limits
        assert_allclose([j.a for j in f.joints[1:]], [0.54, 0.384, 0.0267 * 10 + 0.12], atol=1e-12)
    assert [j.range for j in thumb.joints] == [(0.263, 1.396), (-0.105, 1.163), (-0.189, 1.644), (-0.162, 1.719)]
    assert_allclose(thumb.joints[2].a, 0.514)  # URDF joint 14 -> 15: 0.0514 m
    assert_allclose(index.base[1, 3] - middle.base[1, 3], -0.435, atol=1e-12)  # 0.0435 m apart, index at -y
    assert_allclose(ring.base[1, 3] - middle.base[1, 3], 0.435, atol=1e-12)
    assert_allclose(math.degrees(math.atan2(index.base[1, 0], index.base[0, 0])), -5.0, atol=1e-9)
    # Documented differences from the URDF (kept as in SPEC's table): the URDF thumb tip is
    # 0.0423 + 0.012 m (here 0.387) and the URDF has 0.0164 m between the abduction and first flexion axes.
    assert thumb.joints[3].a != pytest.approx(0.543)
    assert index.joints[0].a == 0.0 and index.joints[0].d == 0.0
    # straight (all joints 0), a finger is 0.54 + 0.384 + 0.387 long from its base
    tip = finger_points(middle, np.zeros(4))[-1]
    assert_allclose(np.linalg.norm(tip - middle.base[:3, 3]), 1.311, atol=1e-12)


def test_hand_file_errors_name_the_field():
    good = {"kind": "spatial", "name": "x", "fingers": [{"joints": [{"type": "R", "a": 0.5}]}]}
    assert spatial_hand_from_dict(good).n_actuators == 1
    bad = {"kind": "spatial", "fingers": [{"joints": [{"type": "Q", "a": 0.5}]}]}
    with pytest.raises(UserError, match=r"fingers\[0\]\.joints\[0\]\.type"):
        spatial_hand_from_dict(bad)
    bad = {"kind": "spatial", "fingers": [{"base": {"x": [1, 0, 0], "z": [1, 0, 0]}, "joints": [{"type": "R"}]}]}
    with pytest.raises(UserError, match="perpendicular"):
        spatial_hand_from_dict(bad)
    bad = {"kind": "spatial", "fingers": [{"joints": [{"type": "R", "a": "pi/x"}]}]}
    with pytest.raises(UserError, match="expression of pi"):
        spatial_hand_from_dict(bad)
    with pytest.raises(UserError, match="unknown built-in spatial hand"):
        load_spatial_hand("spatial:nope")


def test_hand_file_palm_and_link_lengths():
    finger = {"joints": [{"type": "R", "a": 0.5}]}
    for palm in ([-1, 0], [0.3, 0], [0, 0.2]):
        with pytest.raises(UserError, match="> 0") as exc:
            spatial_hand_from_dict({"kind": "spatial", "palm": palm, "fingers": [finger]}, source="h.yaml")
        assert exc.value.field == "palm" and exc.value.source == "h.yaml"
    flat = {"joints": [{"type": "R", "a": 0, "d": 0}, {"type": "R", "alpha": "pi/2"}]}
    with pytest.raises(UserError, match="zero length") as exc:
        spatial_hand_from_dict({"kind": "spatial", "fingers": [finger, flat]})
    assert exc.value.field == "fingers[1].joints"
    # a single offset d or a prismatic slider is a link
    assert spatial_hand_from_dict({"kind": "spatial", "fingers": [{"joints": [{"type": "R", "d": 0.3}]}]})
    assert spatial_hand_from_dict({"kind": "spatial", "fingers": [{"joints": [{"type": "P", "d": 0.3}]}]})


def test_planar_hand_file_recognised():
    planar = {"name": "p", "palm_width": 0.5, "finger": {"joints": [{"type": "R", "length": 1.0}]}}
    with pytest.raises(UserError, match="planar hand") as exc:
        spatial_hand_from_dict(planar, source="p.yaml")
    assert "kind: spatial" in str(exc.value) and "unknown key" not in str(exc.value)
    explicit = {"name": "p", "fingers": [{"side": "left", "base": [0.2, 0], "joints": [{"type": "R", "length": 1}]}]}
    with pytest.raises(UserError, match="planar hand"):
        spatial_hand_from_dict(explicit)


def test_builtin_spatial_hands_still_load():
    for name in builtin_spatial_hands():
        h = load_spatial_hand(f"spatial:{name}")
        assert all(v > 0 for v in h.palm)
