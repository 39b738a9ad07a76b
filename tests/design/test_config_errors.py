"""Sweep configuration and store errors: every planar and passive config field is checked for type and
range before any work (file and field named), and a file that is not a sweep store is a user error."""

from __future__ import annotations

import math

import pytest

from cagekit.design.planar import PlanarConfig, load_planar_config
from cagekit.design.store import SweepStore
from cagekit.errors import UserError

from tests.cli.helpers import TINY_PLANAR_YAML, run_cli

BASE = TINY_PLANAR_YAML


def _config(tmp_path, **fields) -> str:
    """BASE with ``fields`` (YAML text per key) replacing or adding keys."""
    lines = [ln for ln in BASE.splitlines() if ln.split(":")[0] not in fields]
    lines += [f"{k}: {v}" for k, v in fields.items()]
    p = tmp_path / "base.yaml"
    p.write_text("\n".join(lines) + "\n")
    return str(p)


PLANAR_BAD = [
    # 7. design parameter ranges
    ({"p_values": "[2.0]"}, "p_values", ["[0, 0.5]", "2.0"]),
    ({"p_values": "[-1.0]"}, "p_values", ["[0, 0.5]"]),
    ({"d_values": "[-0.1]"}, "d_values", ["> 0"]),
    ({"d_values": "[0.0]"}, "d_values", ["> 0"]),
    ({"phi_values": "[100.0]"}, "phi_values", ["[0, pi/2]"]),
    ({"phi_values": "[-0.1]"}, "phi_values", ["[0, pi/2]"]),
    ({"topologies": "[R, RR]", "d_values": "[0.9]"}, "d_values", ["p + d must be < 1", "l = 1 - p - d", "-0.15"]),
    ({"p_values": "[true]"}, "p_values", ["finite numbers"]),
    ({"p_values": "[0.25, 0.2501]"}, "p_values", ["distinct"]),
    ({"p_values": "0.25"}, "p_values", ["non-empty list"]),
    # 8. engine_sizes
    ({"engine_sizes": "{'1': [0], '2': [0, 0]}"}, "engine_sizes", ["integer(s) >= 2", "1-joint"]),
    ({"engine_sizes": "abc"}, "engine_sizes", ["mapping"]),
    ({"engine_sizes": "{'1': [257], '2': [49], '3': [25, 13, 13]}"}, "engine_sizes", ["2-joint"]),
    ({"engine_sizes": "{'1': [257], '2': [49, 25]}"}, "engine_sizes", ["3-joint"]),
    ({"engine_sizes": "{'1': [257], '2': [49, 25], '3': [25, 13, 13], '4': [2, 2, 2, 2]}"}, "engine_sizes",
     ["unknown joint count"]),
    ({"engine_sizes": "{'1': [2.5], '2': [49, 25], '3': [25, 13, 13]}"}, "engine_sizes", ["integer"]),
    # 9. types and ranges of the other fields
    ({"asymmetric": "yes_please"}, "asymmetric", ["true or false"]),
    ({"asymmetric": "1"}, "asymmetric", ["true or false"]),
    ({"nx": "1"}, "nx", ["integer >= 2"]),
    ({"ny": "1"}, "ny", ["integer >= 2"]),
    ({"nbeta": "0"}, "nbeta", ["integer >= 1"]),
    ({"per_joint": "1"}, "per_joint", ["integer >= 2"]),
    ({"nx": "4.0"}, "nx", ["integer"]),
    ({"refine_top": "-1"}, "refine_top", [">= 0"]),
    ({"refine_levels": "{'1': 1, '2': 5, '3': 4}"}, "refine_levels", [">= 2"]),
    ({"objects": "[3]"}, "objects", ["spec string"]),
    ({"objects": "['blob:radius=1']"}, "objects", ["blob"]),
    ({"topologies": "[RR, XX]"}, "topologies", ["unknown topology 'XX'"]),
    ({"topologies": "[RR, RR]"}, "topologies", ["once"]),
]


@pytest.mark.parametrize("fields, field, words", PLANAR_BAD, ids=[str(c[0]) for c in PLANAR_BAD])
def test_planar_config_errors(capsys, tmp_path, fields, field, words):
    cfg = _config(tmp_path, **fields)
    out = tmp_path / "x.sqlite"
    rc, _, err = run_cli(capsys, "sweep", "planar", "--config", cfg, "--out", str(out), "--workers", "1",
                         "--no-progress")
    assert rc == 2 and "Traceback" not in err, err
    assert f"base.yaml: {field}" in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


def test_planar_config_defaults_and_edges_pass(tmp_path):
    default = load_planar_config(None)
    assert default == PlanarConfig() and len(default.designs()) == 6330
    # the range ends are allowed; p + d may reach 0.9 (SPEC: p up to 0.5, d up to 0.4)
    cfg = load_planar_config(_config(tmp_path, p_values="[0.0, 0.5]", d_values="[0.0625, 0.4]",
                                     phi_values=f"[0.0, {math.pi / 2!r}]", asymmetric="false",
                                     engine_sizes="{1: [257], 2: [49, 25], 3: [25, 13, 13]}"))
    assert cfg.p_values == (0.0, 0.5) and cfg.engine_sizes == {"1": [257], "2": [49, 25], "3": [25, 13, 13]}
    assert all(ln > 0 for d in cfg.designs() for ln in d.link_lengths())
    # p + d >= 1 only matters for fingers with more than one joint (single-joint fingers ignore d)
    assert load_planar_config(_config(tmp_path, topologies="[R]", d_values="[0.9]")).d_values == (0.9,)


def test_override_errors_name_the_option(tmp_path):
    cfg = _config(tmp_path)
    with pytest.raises(UserError) as e:
        load_planar_config(cfg, topologies=("RR", "XX"))
    assert e.value.source == "--topologies" and "base.yaml" not in str(e.value)
    with pytest.raises(UserError) as e:
        load_planar_config(cfg, per_joint=0)
    assert e.value.source == "--per-joint"
    with pytest.raises(UserError) as e:  # the same value from the file names the file and the field
        load_planar_config(_config(tmp_path, per_joint="0"))
    assert e.value.source.endswith("base.yaml") and e.value.field == "per_joint"


PASSIVE_BAD = [
    ("l_p: [0.5, 1.2]", "l_p", ["< 1"]),
    ("r_d: 0.1", "r_d", ["non-empty list"]),
    ("k_d: [yes]", "k_d", ["positive finite"]),
    ("k_d: ['0.05']", "k_d", ["positive finite"]),
    ("p_w: [0.0]", "p_w", ["positive"]),
    ("radii: [0.2, 0.2]", "radii", ["distinct"]),
    ("radii: [.nan]", "radii", ["finite"]),
]


@pytest.mark.parametrize("line, field, words", PASSIVE_BAD, ids=[c[0] for c in PASSIVE_BAD])
def test_passive_config_errors(capsys, tmp_path, line, field, words):
    p = tmp_path / "pas.yaml"
    p.write_text(line + "\n")
    out = tmp_path / "x.sqlite"
    rc, _, err = run_cli(capsys, "sweep", "passive", "--config", str(p), "--out", str(out), "--workers", "1",
                         "--no-progress")
    assert rc == 2 and "Traceback" not in err and f"pas.yaml: {field}" in err, err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


# 2. the store's create and open say when a file is not a sweep store (for every caller)
@pytest.mark.parametrize("resume", [True, False])
def test_store_create_rejects_non_database(tmp_path, resume):
    bad = tmp_path / "notdb.sqlite"
    bad.write_text("hello\n")
    with pytest.raises(UserError, match="not a cagekit sweep database"):
        SweepStore.create(bad, "planar", {}, resume=resume)
    with pytest.raises(UserError, match="not a cagekit sweep database"):
        SweepStore.open(bad)


def test_store_create_rejects_other_sqlite_and_bad_paths(tmp_path):
    import sqlite3

    other = tmp_path / "other.sqlite"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE x(a)")
    con.commit()
    con.close()
    with pytest.raises(UserError, match="not a cagekit sweep database"):
        SweepStore.create(other, "planar", {}, resume=True)
    with pytest.raises(UserError, match="not a cagekit sweep database"):
        SweepStore.open(other)
    with pytest.raises(UserError, match="is a folder"):
        SweepStore.create(tmp_path, "planar", {})
    with pytest.raises(UserError, match="does not exist"):
        SweepStore.create(tmp_path / "nope" / "x.sqlite", "planar", {})
