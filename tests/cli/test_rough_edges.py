"""The command-line and input rough edges of issue 19, item 6 (each test failed before its fix)."""

from __future__ import annotations

import pytest

from cagekit.errors import UserError
from tests.cli.helpers import CIRCLE, T42F, run_cli


# --- messages -------------------------------------------------------------------------------------
@pytest.mark.parametrize("spec,field,words", [
    ("circle:radius=inf", "radius", "must be a finite number"),
    ("circle:radius=x", "radius", "must be a number"),
    ("egg:r1=0.1,r2=0.1,offset=-1", "offset", "must be a finite number >= 0"),
])
def test_object_parameter_messages_name_the_parameter_once(spec, field, words):
    from cagekit.geometry.shapes import parse_object

    with pytest.raises(UserError) as exc:
        parse_object(spec)
    msg = str(exc.value)
    assert exc.value.field == field and words in msg
    assert msg.count(field) == 1, msg  # was "radius: radius must be finite"


@pytest.mark.parametrize("spec,field", [("cube:side=x", "side"), ("cube:side=-1", "side")])
def test_solid_parameter_messages_name_the_parameter_once(spec, field):
    from cagekit.spatial.objects import parse_solid

    with pytest.raises(UserError) as exc:
        parse_solid(spec, source="--object")
    assert str(exc.value).count(field) == 1, str(exc.value)


def test_a_directory_given_as_the_hand_says_so(capsys, tmp_path):
    rc, _, err = run_cli(capsys, "energy", str(tmp_path), "--object", CIRCLE, "--pose=0,0.5",
                         "--setpoint=1,0.5,1,0.5")
    assert rc == 2
    assert "is a directory" in err and "not found" not in err
    assert len(err.strip().splitlines()) == 1


def test_rank_spatial_with_a_planar_builtin_names_the_spatial_hands(capsys):
    rc, _, err = run_cli(capsys, "rank", "spatial", "--hands", T42F, "--preset", "test")
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "builtin:t42f is a planar hand" in err and "spatial:builtin" not in err
    from cagekit.spatial.handfile import builtin_spatial_hands

    assert all(n in err for n in builtin_spatial_hands()) and "spatial:t42f is the spatial model" in err
