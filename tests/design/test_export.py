"""The CSV export of a sweep store holds the store's values exactly."""

import csv
import json
import subprocess
import sys

from cagekit.design.export import write_csv
from cagekit.design.store import DesignResult, SweepStore


def _store(path):
    st = SweepStore.create(path, "planar", {"per_joint": 4})
    st.write([
        DesignResult("RP-a", {"topology": "RP", "p": 0.25, "phi": [0.1, 1 / 3]}, 1 / 7, {"o": {"Q": 3}},
                     {"H_free": 0.2, "U_max": float("nan"), "nested": {"x": 1}}),
        DesignResult("RR-b", {"topology": "RR", "p": 0.5}, 0.0, {}, {"H_free": 0.0, "p": 9.0}),
    ])
    st.close()


def test_rows_columns_and_exact_values(tmp_path):
    _store(tmp_path / "s.sqlite")
    assert write_csv(tmp_path / "s.sqlite", tmp_path / "s.csv") == 2
    rows = list(csv.DictReader(open(tmp_path / "s.csv", newline="")))
    # a name used by a parameter and an extra value gets prefixes; dict-valued extras are left out
    assert list(rows[0]) == ["id", "score", "param_p", "phi", "topology", "H_free", "U_max", "extra_p"]
    a, b = rows
    assert a["id"] == "RP-a" and float(a["score"]) == 1 / 7          # 17 digits: the same double
    assert [float(x) for x in a["phi"].split()] == [0.1, 1 / 3]
    assert a["U_max"] == ""                                          # NaN was stored as null: empty, not "nan"
    assert b["phi"] == "" and float(b["extra_p"]) == 9.0 and float(b["param_p"]) == 0.5


def test_cli_json_and_missing_store(tmp_path):
    _store(tmp_path / "s.sqlite")
    r = subprocess.run([sys.executable, "-m", "cagekit", "sweep", "export", str(tmp_path / "s.sqlite"),
                        "--out", str(tmp_path / "o.csv"), "--json"], capture_output=True, text=True)
    assert r.returncode == 0 and json.loads(r.stdout) == {"rows": 2, "out": str(tmp_path / "o.csv")}
    r = subprocess.run([sys.executable, "-m", "cagekit", "sweep", "export", str(tmp_path / "none.sqlite"),
                        "--out", str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert r.returncode == 2 and "not found" in r.stderr and "Traceback" not in r.stderr
