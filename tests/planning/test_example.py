"""The dissertation's planning setting (#16 item 6): the under-actuated T42 in metres, gradient edges."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cagekit.planning.example import RADII_M, example_hand


def test_the_example_hand_is_the_under_actuated_t42_in_metres():
    hand = example_hand()
    assert hand.name == "t42_mm"
    assert hand.n_actuators == 2  # one tendon per finger: the dissertation's "two actuators"
    assert all(f.coupling is not None for f in hand.fingers)
    assert sum(j.length for j in hand.fingers[0].joints) == pytest.approx(0.1)
    assert abs(hand.fingers[0].base[0] - hand.fingers[1].base[0]) == pytest.approx(0.060)


def test_plan_example_reports_components_and_summed_distances(tmp_path, capsys, monkeypatch):
    """A small run of 'plan example' (3 x 3 inputs, a coarse grid): per object the components, their
    positions, the per-node summed distances inside the largest one and a figure."""
    import cagekit.planning.example as ex
    from cagekit.cli.main import main

    small = ex.example_libraries

    def tiny(n=10, grid=None, progress=False, hand=None):
        return small(n=3, grid=(12, 8), progress=False, hand=hand)

    monkeypatch.setattr(ex, "example_libraries", tiny)
    assert main(["plan", "example", "--out-dir", str(tmp_path), "--goals", "5", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["object"] for r in rows] == [f"circle:radius={r:g}" for r in RADII_M]
    for r in rows:
        assert r["hand"] == "t42_mm" and r["edge_model"] == "gradient"
        sizes = [c["size"] for c in r["components"]]
        assert sizes == sorted(sizes, reverse=True) and sizes[0] == r["largest_scc"][0] >= 1
        il = r["summed_distance"]["in_largest"]
        assert il["nodes"] == sizes[0]
        if il["nodes"] > 1:  # every node of a component reaches the others: at least one edge each
            assert il["min"] >= il["nodes"] - 1 and il["max"] >= il["median"] >= il["min"]
        assert (tmp_path / f"graph_r{round(float(r['object'].split('=')[1]) * 1000)}mm.png").stat().st_size > 0
        assert np.isfinite(r["nodes"]) and r["nodes"] > 0
