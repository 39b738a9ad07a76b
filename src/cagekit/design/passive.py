"""The passive-caging design study (docs: The model, Under-actuated fingers and passive caging) on the shared sweep framework.

Designs and scores come from :mod:`cagekit.underactuated.passive`; this module only adapts them
to :func:`cagekit.design.sweep.run_sweep` (ids, batches, stored rows).
"""

from __future__ import annotations

import math

from cagekit.design.store import DesignResult

__all__ = ["passive_sweep_designs", "passive_sweep_config", "score_passive_batch", "passive_summary"]


_TABLE_KEYS = ("r_p", "r_d", "k_p", "k_d", "l_p", "p_w")


def load_passive_config(path: str | None) -> dict:
    """The study configuration, with optional YAML overrides of the design table (keys r_p, r_d,
    k_p, k_d, l_p, p_w: lists of values) and of ``radii`` (object radii)."""
    import math

    from cagekit.design.config import read_settings
    from cagekit.errors import UserError
    from cagekit.underactuated.passive_space import DEFAULT_RADII, PALM_READINGS, PASSIVE_TABLE, passive_config

    data = read_settings(path, set(_TABLE_KEYS) | {"radii", "palm"})
    palm = data.pop("palm", "half") if data else "half"
    if palm not in PALM_READINGS:
        raise UserError(f"must be one of {', '.join(PALM_READINGS)} (half: p_w is the palm centre to each finger "
                        f"base; full: p_w is the whole palm), got {palm!r}", source=str(path), field="palm")
    if data:
        for k, v in data.items():
            if not isinstance(v, list) or not v or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0 for x in v):
                raise UserError(f"must be a non-empty list of positive finite numbers, got {v!r}", source=str(path),
                                field=k)
            if len(set(v)) != len(v):
                raise UserError(f"values must be distinct, got {v!r}", source=str(path), field=k)
        if any(x >= 1 for x in data.get("l_p", [])):
            raise UserError(f"proximal link lengths must be < 1 (l_d = 1 - l_p > 0), got {data['l_p']!r}",
                            source=str(path), field="l_p")
    table = {k: [float(x) for x in data.get(k, PASSIVE_TABLE[k])] for k in _TABLE_KEYS}
    cfg = passive_config(radii=data.get("radii", DEFAULT_RADII), palm=palm)
    cfg["table"] = table
    return cfg


def passive_sweep_designs(config: dict):
    """``(id, params)`` pairs of the passive design table ``config["table"]`` (lists of r_p, r_d, k_p,
    k_d, l_p, p_w values; every combination), for :func:`cagekit.design.sweep.run_sweep`."""
    from cagekit.underactuated.passive_space import passive_designs

    return passive_designs({k: tuple(v) for k, v in config["table"].items()})


def passive_sweep_config() -> dict:
    """The default study configuration (:func:`load_passive_config` without overrides): the default
    object radii, grid and scoring rule, plus the default design table under ``"table"``."""
    return load_passive_config(None)


def score_passive_batch(batch, config: dict) -> list[DesignResult]:
    """Top-level (picklable) batch scorer: c_T per design, per-radius parts kept as extra data."""
    from cagekit.underactuated.passive import score_passive_many

    cfg = {k: v for k, v in config.items() if k != "table"}
    scores = score_passive_many([p for _, p in batch], cfg)
    # c_T from the per-radius parts with an exactly rounded sum, so a design's score does not depend
    # on which batch (and so which vectorised reduction) it was computed in.
    return [DesignResult(did, params, math.fsum(s["parts"]) / len(s["parts"]), {}, {"parts": s["parts"], "counts": s["counts"],
                                                     "caged_points": s["caged_points"]})
            for (did, params), s in zip(batch, scores)]


def passive_summary(rows: list[dict], elapsed: float, palm: str | None = None) -> dict:
    """JSON summary of a passive sweep: ``{"designs", "elapsed_s", "best"}``.

    ``rows`` are the stored designs (:meth:`SweepStore.designs`), ``elapsed`` the wall time (s).
    ``best`` is the highest-scoring design's parameters (r_p, r_d, k_p, k_d, l_p, l_d, p_w), its
    ``c_T`` and ``id`` (None when there are no rows; unscored designs rank last), and with ``palm`` (the
    store's reading of p_w) the whole palm width ``palm_width``.
    """
    best = max(rows, key=lambda r: (r["score"] if r["score"] is not None else -1.0), default=None)
    out = {"designs": len(rows), "elapsed_s": round(elapsed, 3), "best": None}
    if best is not None:
        p = best["params"]
        out["best"] = {k: p[k] for k in ("r_p", "r_d", "k_p", "k_d", "l_p", "l_d", "p_w")}
        if palm is not None:  # the whole palm, finger base to finger base
            from cagekit.underactuated.passive_space import palm_width

            out["best"]["palm_width"] = palm_width(p["p_w"], {"palm": palm})
        out["best"]["c_T"] = best["score"]
        out["best"]["id"] = best["id"]
    return out
