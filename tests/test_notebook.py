"""The example notebook runs from top to bottom (nbclient, a fresh kernel) and draws its figures."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "design_your_own_hand.ipynb"


def test_design_your_own_hand_notebook_runs(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    t0 = time.perf_counter()
    # Raises CellExecutionError, naming the cell, if any cell fails.
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    elapsed = time.perf_counter() - t0
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    figures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(figures) >= 2, "the notebook should draw the energy map and the design comparison"
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "H = " in text and "valid poses:" in text
    # Its run time (about 10-15 s with compiled kernels) is reported, not asserted: a cold kernel cache on a
    # loaded machine takes minutes, and speed is the benchmarks' business.
    print(f"notebook: {elapsed:.0f} s")
