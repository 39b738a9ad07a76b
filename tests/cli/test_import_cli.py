"""``cagekit import mjcf|urdf``: the file written reads back as the same hand; bad files exit 2, one line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cagekit.cli.main import main

HANDS = (Path(__file__).resolve().parents[2] / ".." / "shared" / "hands").resolve()
ALLEGRO_XML = HANDS / "wonik_allegro" / "right_hand.xml"
ROBOTIQ = HANDS / "robotiq_2f85" / "2f85.xml"
needs_models = pytest.mark.skipif(not ALLEGRO_XML.is_file(), reason=f"public hand models not found in {HANDS}")
pytest.importorskip("mujoco")


def _one_line_error(capsys, argv):
    rc = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("cagekit: error:") and "Traceback" not in err[0], err
    return err[0]


@needs_models
def test_import_writes_the_hand(tmp_path, capsys):
    from cagekit.spatial.handfile import load_spatial_hand
    from cagekit.spatial.importers import load_model_ref

    out = tmp_path / "allegro.yaml"
    assert main(["import", "mjcf", str(ALLEGRO_XML), "--out", str(out), "--normalise"]) == 0
    cap = capsys.readouterr()
    assert "16 actuators" in cap.out and "no actuator force / effort limit" in cap.err
    a, b = load_spatial_hand(str(out)), load_model_ref(f"mjcf:{ALLEGRO_XML}")
    assert a.n_actuators == b.n_actuators == 16
    for fa, fb in zip(a.fingers, b.fingers):
        assert fa == fb


@needs_models
def test_bad_model_files_exit_2(tmp_path, capsys):
    assert "closed kinematic loop" in _one_line_error(capsys, ["import", "mjcf", str(ROBOTIQ), "--out",
                                                               str(tmp_path / "r.yaml")])
    assert "no body/link named 'nope'" in _one_line_error(capsys, ["import", "mjcf", str(ALLEGRO_XML), "--palm",
                                                                   "nope", "--out", str(tmp_path / "a.yaml")])


def test_missing_malformed_no_joints_exit_2(tmp_path, capsys):
    out = str(tmp_path / "h.yaml")
    assert "not found" in _one_line_error(capsys, ["import", "mjcf", str(tmp_path / "none.xml"), "--out", out])
    assert "not found" in _one_line_error(capsys, ["import", "urdf", str(tmp_path / "none.urdf"), "--out", out])
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody>")
    assert "not a valid MJCF" in _one_line_error(capsys, ["import", "mjcf", str(bad), "--out", out])
    bad_u = tmp_path / "bad.urdf"
    bad_u.write_text("<robot name='x'><link name='a'/>")
    assert "not a valid URDF" in _one_line_error(capsys, ["import", "urdf", str(bad_u), "--out", out])
    nj = tmp_path / "nj.urdf"
    nj.write_text("<robot name='x'><link name='palm'/><link name='b'/><joint name='f' type='fixed'>"
                  "<parent link='palm'/><child link='b'/></joint></robot>")
    assert "no revolute or prismatic joints" in _one_line_error(capsys, ["import", "urdf", str(nj), "--out", out])


def test_urdf_mimic_shared(tmp_path, capsys):
    """A URDF mimic joint (multiplier 1) of another finger becomes a shared input."""
    parts = ["<robot name='m'><link name='palm'><collision><geometry><box size='0.1 0.1 0.02'/></geometry>"
             "</collision></link>"]
    for n, x in (("a", 0.03), ("b", -0.03)):
        parts.append(f"<link name='{n}'><collision><origin xyz='0 0 0.03'/><geometry><cylinder radius='0.01' "
                     f"length='0.06'/></geometry></collision></link><joint name='{n}j' type='revolute'>"
                     f"<parent link='palm'/><child link='{n}'/><origin xyz='{x} 0 0.01'/><axis xyz='0 1 0'/>"
                     "<limit lower='0' upper='1' effort='2' velocity='1'/>"
                     + ("<mimic joint='aj'/>" if n == "b" else "") + "</joint>")
    parts.append("</robot>")
    p = tmp_path / "m.urdf"
    p.write_text("".join(parts))
    out = tmp_path / "m.yaml"
    assert main(["import", "urdf", str(p), "--out", str(out)]) == 0
    from cagekit.spatial.handfile import load_spatial_hand

    h = load_spatial_hand(str(out))
    assert h.n_actuators == 1 and h.shared_inputs == (((0, 0), (1, 0)),)
    assert [j.torque for f in h.fingers for j in f.joints] == [2.0, 2.0]
    np.testing.assert_allclose(h.fingers[0].tip, (0, 0, 0.06), atol=1e-12)
    np.testing.assert_allclose([f.joints[0].radius for f in h.fingers], 0.01)


def test_rank_takes_model_references():
    from cagekit.cli.cmd_rank import _hand_refs

    assert _hand_refs(["allegro", "mjcf:a.xml", "urdf:b.urdf"]) == ["spatial:allegro", "mjcf:a.xml", "urdf:b.urdf"]
