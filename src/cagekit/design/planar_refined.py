"""A planar design scored with refined inputs and error estimates (a sweep's ``tol``; issue 17).

:func:`score_refined` is :func:`cagekit.design.planar.score_hand` with each object's scores from
:func:`cagekit.metrics.adaptive.refined_scores` at the configuration's ``tol`` (the deciding inputs verified, the
default) instead of a uniform grid: the stored result has the same keys, plus ``H_err`` (the mean of the
objects' ``H_O_err``, as H is the mean of their H_O), ``M_avg_err``, ``converged`` and ``tol``, and each object
its ``H_O_err``, ``mean_radius_err``, ``converged`` and refinement rounds.
"""

from __future__ import annotations

import numpy as np

__all__ = ["score_refined"]


def score_refined(design_id: str, params: dict, hand, objs, grids, sizes, config: dict):
    """The stored result of ``hand`` over the objects ``objs`` on their pose ``grids`` (the study's), refined to
    ``config["tol"]`` with the per-finger engine ``sizes`` (module docstring: the keys)."""
    from cagekit.design.store import DesignResult
    from cagekit.metrics.adaptive import refined_scores
    from cagekit.metrics.results import normalised_sum

    tol = float(config["tol"])
    containment = bool(config.get("containment", True))
    norm = config.get("normalisation", "per_valid_pose")
    U = float(hand.u_max)
    items, per = {}, []
    for o, g in zip(objs, grids):
        r = refined_scores(hand, o, g, tol=tol, sizes=sizes, containment=containment, normalisation="workspace")
        pv = (lambda v, r=r: normalised_sum(v * r.Q, r.Q_valid))  # workspace mean -> per valid pose
        ws = {"H": r.H_O, "H_err": r.H_O_err, "M": r.mean_radius, "M_err": r.mean_radius_err}
        pvs = {"H": pv(r.H_O), "H_err": pv(r.H_O_err), "M": pv(r.mean_radius), "M_err": pv(r.mean_radius_err)}
        main = ws if norm == "workspace" else pvs
        items[o.spec] = {"H_O": main["H"], "H_O_err": main["H_err"], "Q": r.Q_workspace, "Q_valid": r.Q_valid,
                         "H_O_workspace": ws["H"], "H_O_per_valid": pvs["H"], "mean_radius": r.mean_radius,
                         "mean_radius_err": r.mean_radius_err, "mean_cage_radius": r.mean_cage_radius,
                         "converged": bool(r.converged), "n_unconverged": int(r.n_unconverged),
                         "rounds_max": int(np.max(r.rounds)) if r.rounds is not None and r.rounds.size else 0}
        per.append((ws, pvs))

    def mean(key: str, which: int) -> float:
        return float(np.mean([p[which][key] for p in per]))

    w, o = (0, 1) if norm == "workspace" else (1, 0)
    suffix = "_per_valid" if norm == "workspace" else "_workspace"
    extras = {"M_avg": mean("M", w), "M_avg_err": mean("M_err", w), "H_free": mean("M", w) / U, "U_max": U,
              "normalisation": norm, "H_err": mean("H_err", w), "tol": tol,
              "converged": all(v["converged"] for v in items.values()),
              "H" + suffix: mean("H", o), "M_avg" + suffix: mean("M", o), "H_free" + suffix: mean("M", o) / U}
    return DesignResult(design_id, params, mean("H", w), items, extras)
