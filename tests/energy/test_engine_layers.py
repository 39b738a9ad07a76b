"""The engines' layering (issue #20): kinematics and energy import nothing from the layers above them, and
the moved names stay importable from their old modules as the same objects."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "cagekit"
ENGINE_MODULES = ["energy/engine.py", "energy/hooks.py", "energy/jointgrids.py", "energy/moves.py",
                  "energy/closing.py", "energy/coupled.py", "energy/coupled_search.py", "energy/planar.py",
                  "energy/tendon.py", "energy/tendon_search.py", "energy/fast.py", "energy/cspace.py",
                  "kinematics/model.py", "kinematics/fk.py", "kinematics/tendon.py"]


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


@pytest.mark.parametrize("rel", ENGINE_MODULES)
def test_no_upward_imports(rel):
    mods = _imports(SRC / rel)
    upward = ("cagekit.underactuated", "cagekit.spatial", "cagekit.metrics", "cagekit.caging", "cagekit.design",
              "cagekit.planning", "cagekit.plotting", "cagekit.sim", "cagekit.cli")
    assert not [m for m in mods if m.startswith(upward)], rel
    if rel.startswith("kinematics/"):
        assert not [m for m in mods if m.startswith("cagekit.energy")], rel


@pytest.mark.parametrize("rel", ENGINE_MODULES)
def test_module_size(rel):
    assert len((SRC / rel).read_text().splitlines()) <= 400, rel


def test_reexports_are_the_same_objects():
    import cagekit.energy.tendon as et
    import cagekit.kinematics.tendon as kt
    import cagekit.spatial.engine as se
    import cagekit.spatial.tendon as st
    import cagekit.underactuated.energy as ue
    import cagekit.underactuated.tendon as ut

    for name in ("unobstructed", "tendon_range", "motor_weight", "default_tension", "free_swing_config"):
        assert getattr(ut, name) is getattr(kt, name)
    for name in ("finger_energy", "tendon_energy", "rest_energy", "FAST_TOL"):
        assert getattr(ue, name) is getattr(et, name)
    assert st.finger_energy is se.tendon_energy and st.tendon_rest is se.tendon_rest
