"""Which reading of the passive study's palm width p_w does the dissertation's text support?  (#16 item 4.)

SPEC section 5: the text says there is a palm size that is "just right": "when the palm grows too large,
fixed length fingers can no longer reach objects on the far ends of the grid".  Two readings of p_w:

* ``full``: p_w is the whole palm, the finger bases at x = +-p_w / 2 (cagekit before 2026-12);
* ``half``: p_w is the distance from the palm centre to each finger base (chapter 7's "palm width p,
  one half of the palm is considered to be part of each finger"), the bases at x = +-p_w.

For each reading, a tenth of the 40,000-design table (every third r_d, every fourth k_d, all l_p and
p_w; ``--full`` for all of it) is scored on the same fixed grid of starting positions (the right half
(0, 1) x (0, 1), spacing 0.05) and the best c_T per palm value is printed, as JSON on stdout: ``{"readings": {name: {"p_w": [...], "best_c_T": [...], "argmax_p_w": v,
"interior_optimum": bool}}, "seconds": s}``.

    python benchmarks/passive_palm_readings.py > docs/passive_palm_readings.json
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from cagekit.underactuated.passive import PASSIVE_TABLE, passive_cage_scores, passive_design_space


def main() -> None:
    table = dict(PASSIVE_TABLE)
    if "--full" not in sys.argv:
        table["r_d"] = table["r_d"][::3]
        table["k_d"] = table["k_d"][::4]
    designs = passive_design_space(table)
    rows = np.array([d.values for d in designs])
    pw = rows[:, 6].copy()
    out, t0 = {}, time.perf_counter()
    for name, factor in (("full", 1.0), ("half", 2.0)):
        P = rows.copy()
        P[:, 6] = factor * pw  # the kernels place the bases at +-P[:, 6] / 2
        c_T, _, _ = passive_cage_scores(P)
        vals = list(PASSIVE_TABLE["p_w"])
        best = [float(c_T[np.isclose(pw, v)].max()) for v in vals]
        k = int(np.argmax(best))
        i = int(np.argmax(c_T))
        out[name] = {"p_w": vals, "best_c_T": best, "argmax_p_w": vals[k],
                     "interior_optimum": 0 < k < len(vals) - 1,
                     "best_design": designs[i].params(), "best_design_c_T": float(c_T[i])}
    print(json.dumps({"designs_per_reading": len(designs), "readings": out,
                      "seconds": round(time.perf_counter() - t0, 1)}, indent=1))


if __name__ == "__main__":
    main()
