"""The notebook-facing API of energy fields: nbeta = 2 refused, string arguments, compact reprs."""

import numpy as np
import pytest

from cagekit.energy.field import PoseGrid, check_nbeta, compute_field, setpoint_grid
from cagekit.errors import UserError
from cagekit.geometry import circle, square
from cagekit.kinematics import load_hand


def test_two_orientations_of_a_rotational_object_are_refused():
    hand = load_hand("builtin:t42f")
    with pytest.raises(UserError, match="nbeta must be 1 or at least 3") as exc:
        PoseGrid.default(hand, square(0.3), 8, 6, 2)
    assert exc.value.source == "nbeta"
    with pytest.raises(UserError):
        check_nbeta(square(0.3), 2)
    for nb in (1, 3, 4):
        assert PoseGrid.default(hand, square(0.3), 4, 3, nb).shape == (4, 3, nb)
    # circles do not rotate: any nbeta gives one orientation
    assert PoseGrid.default(hand, circle(0.15), 4, 3, 2).shape == (4, 3, 1)


def test_compute_field_takes_hand_and_object_strings():
    hand = load_hand("builtin:t42f")
    disc = circle(0.15)
    g = PoseGrid.default(hand, disc, 4, 3, 1)
    sps = setpoint_grid(hand, 2)
    a = compute_field(hand, disc, g, finger_setpoints=sps)
    b = compute_field("builtin:t42f", "circle:radius=0.15", g, finger_setpoints=sps)
    assert b.hand.name == "t42f" and b.shape.spec == disc.spec
    np.testing.assert_array_equal(a.energy(), b.energy())
    with pytest.raises(UserError):
        compute_field(hand, "circle:radius=-1", g, finger_setpoints=sps)


def test_field_and_grid_reprs_are_one_line_and_short():
    hand = load_hand("builtin:t42f")
    disc = circle(0.15)
    g = PoseGrid.default(hand, disc, 24, 12, 1)
    f = compute_field(hand, disc, PoseGrid.default(hand, disc, 5, 4, 1), finger_setpoints=setpoint_grid(hand, 3))
    for obj in (g, f):
        r = repr(obj)
        assert len(r) < 300 and "\n" not in r, r
    assert "t42f" in repr(f) and disc.spec in repr(f) and "(5, 4, 1)" in repr(f) and "81" in repr(f)
    assert "(24, 12, 1)" in repr(g)


def test_gradient_docstring_states_sign_shape_and_nan():
    from cagekit.energy.field import EnergyField

    doc = EnergyField.gradient.__doc__
    assert "-grad_q U" in doc and "(n, nx, ny, nb, 3)" in doc and "NaN" in doc
    assert "NaN" in EnergyField.energy.__doc__
    assert "not an array shape" in EnergyField.__doc__


def test_polish_engine_field_is_the_reference_solvers_within_1e_8_u_max():
    """``compute_field(..., engine="polish")``: the fast engine's answers polished; against the reference solver's
    field of the same hand, object, grid and set points (an independent solve of every pair), within 1e-8 of a
    finger's U_max, never above the fast engine's, NaN where the reference's is."""
    from cagekit.design.planar import PlanarConfig
    from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
    from cagekit.geometry.shapes import parse_object

    hand = {d.id: d for d in PlanarConfig().designs()}["RRP-p0.250-d0.400-phi1.571"].hand()
    shape = parse_object("circle:radius=0.275")
    grid = PoseGrid(np.linspace(-0.6, 0.6, 4), np.linspace(0.3, 0.8, 3), np.array([0.0]))
    sps = setpoint_grid(hand, 2)
    fields = {e: compute_field(hand, shape, grid, finger_setpoints=sps, engine=e, sizes=[(25, 13, 13)] * 2)
              for e in ("fast", "polish", "reference")}
    assert fields["polish"].engine == "polish" and fields["polish"].meta == {"independent": True}
    contact, engine_off = 0, 0.0
    for k, f in enumerate(hand.fingers):
        fast, pol, ref = (fields[e].finger_energy[k] for e in ("fast", "polish", "reference"))
        assert np.array_equal(np.isnan(pol), np.isnan(ref))
        ok = np.isfinite(ref)
        assert np.all(np.abs(pol[ok] - ref[ok]) <= 1e-8 * f.u_max)
        assert np.all(pol[ok] <= fast[ok] + 1e-12)
        contact += int(np.count_nonzero(ref[ok] > 0))
        engine_off = max(engine_off, float(np.max(np.abs(fast[ok] - ref[ok]))) / f.u_max)
    print(f"contact pairs {contact}, fast engine vs reference up to {engine_off:.3g} U_max")
    assert contact >= 20 and engine_off > 1e-6  # the comparison is not vacuous: the polish had errors to remove
