"""Flat tables of a sweep store: one CSV row per design, for spreadsheets, pandas or R.

Columns: ``id``, ``score``, then every parameter and every scalar of ``extra`` (the union over the
designs, sorted; a parameter and an extra value of the same name get ``param_`` / ``extra_`` prefixes).
Lists (e.g. the prismatic directions phi) are written as space-separated numbers; a missing or
undefined value (stored as null, never as NaN) is an empty cell.  Floats are written with 17
significant digits (``repr``), so the CSV holds the store's values exactly.
"""

from __future__ import annotations

import csv
from pathlib import Path

from cagekit.design.store import read_store
from cagekit.errors import UserError

__all__ = ["sweep_table", "write_csv"]


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, (list, tuple)):
        return " ".join(_cell(x) for x in v)
    if isinstance(v, float):
        return repr(v)
    return str(v)


def sweep_table(designs: list[dict]) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of :meth:`SweepStore.designs` output (module docstring)."""
    pkeys = sorted({k for d in designs for k in d["params"]})
    ekeys = sorted({k for d in designs for k, v in d["extra"].items() if not isinstance(v, dict)})
    both = set(pkeys) & set(ekeys)
    header = (["id", "score"] + [f"param_{k}" if k in both else k for k in pkeys]
              + [f"extra_{k}" if k in both else k for k in ekeys])
    rows = [[d["id"], _cell(d["score"])] + [_cell(d["params"].get(k)) for k in pkeys]
            + [_cell(d["extra"].get(k)) for k in ekeys] for d in designs]
    return header, rows


def write_csv(store_path: str | Path, out: str | Path, stage: str = "", *, missing_stage_error: bool = False) -> int:
    """Write the designs of a stage of the store at ``store_path`` to the CSV file ``out``; returns the row count.

    ``stage`` "refine" writes the planar sweep's refinement stage (no rows when it was not run, or a
    UserError naming the store when ``missing_stage_error``; nothing is written then).
    """
    meta, designs = read_store(store_path, stage)
    if stage and missing_stage_error and not meta:
        first = read_store(store_path)[0]
        kind = first.get("kind")
        name = {"refine": "refinement", "refine_tol": "refinement-to-a-tolerance"}.get(stage, stage)
        why = (f"a {kind or 'non-planar'} sweep has none" if kind != "planar" else
               "it was not run: it needs the whole screening and refine_top > 0")
        raise UserError(f"holds no {name} stage ({why}); export the sweep itself without --{stage.replace('_', '-')}",
                        source=str(store_path))
    header, rows = sweep_table(designs)
    with open(out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return len(rows)
