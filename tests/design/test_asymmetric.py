"""Asymmetric planar designs (issue 5, item 5): the pairs, their hands, and the sweep through the CLI."""

import itertools
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from cagekit.design.asymmetric import AsymmetricDesign, asymmetric_designs
from cagekit.design.planar import PlanarConfig, score_hand, score_planar_design
from cagekit.design.topologies import PlanarDesign

SMALL = dict(topologies=("R", "RR", "RP"), p_values=(0.125, 0.375), d_values=(0.2,), objects=("circle:radius=0.1",),
             nx=6, ny=3, nbeta=1, per_joint=3)


def test_pairs_are_every_two_different_topologies_at_each_p_and_d():
    cfg = PlanarConfig(**SMALL)
    pairs = asymmetric_designs(cfg)
    assert len(pairs) == math.comb(3, 2) * 2 * 1
    assert {(a.right.topology, a.left.topology) for a in pairs} == set(itertools.combinations(SMALL["topologies"], 2))
    for a in pairs:
        assert a.right.p == a.left.p and a.right.topology != a.left.topology
        assert all(phi == pytest.approx(math.pi / 4) for phi in a.right.phi + a.left.phi)
    assert len(asymmetric_designs(PlanarConfig())) == 91 * 25  # the default study (module docstring)


def test_a_pair_of_equal_fingers_is_the_symmetric_hand():
    """Built through the asymmetric path, a pair of identical designs scores exactly as the symmetric design."""
    conf = PlanarConfig(**SMALL).to_dict()
    d = PlanarDesign("RP", 0.375, 0.2, (1.0,))
    pair = AsymmetricDesign(d, d)
    sym, asym = d.hand(), pair.hand()
    assert asym.palm_width == pytest.approx(sym.palm_width)
    for f, g in zip(sym.fingers, asym.fingers):
        assert np.allclose(f.base, g.base) and f.joints == g.joints
    assert score_hand(pair.id, pair.params(), asym, conf).score == pytest.approx(
        score_planar_design(d, conf).score, rel=1e-12)


def test_asymmetric_sweep_through_the_cli(tmp_path):
    cfg = tmp_path / "a.yaml"
    cfg.write_text("topologies: [R, RR, RP]\np_values: [0.125, 0.375]\nd_values: [0.2]\nphi_values: [0.0]\n"
                   'objects: ["circle:radius=0.1"]\nnx: 6\nny: 3\nnbeta: 1\nper_joint: 3\n')
    r = subprocess.run([sys.executable, "-m", "cagekit", "sweep", "planar", "--asymmetric", "--config", str(cfg),
                        "--out", str(tmp_path / "a.sqlite"), "--workers", "1", "--json", "--no-progress"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["designs"] == 6 and "refine" not in s  # the refinement stage is for symmetric sweeps
    assert set(s["by_topology"]) == {"R|RR", "R|RP", "RR|RP"}
    assert s["best"]["H"] == max(v["best_H"] for v in s["by_topology"].values())
