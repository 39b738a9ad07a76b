"""The design space of the passive-caging study (:mod:`cagekit.underactuated.passive`): the sweep table,
the grid of starting positions, the object radii and the configuration a score depends on."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

__all__ = ["PASSIVE_TABLE", "PALM_READINGS", "DEFAULT_RADII", "N_TABLE", "PassiveGrid", "PassiveDesign",
           "passive_design_space", "passive_designs", "passive_config", "palm_width"]

#: The design sweep of the documentation (The model, Under-actuated fingers and passive caging) (normalised to unit finger length; l_d = 1 - l_p).
PASSIVE_TABLE = {
    "r_p": (0.10,),
    "r_d": tuple(float(v) for v in np.linspace(0.075, 0.15, 10)),
    "k_p": (0.025,),
    "k_d": tuple(float(v) for v in np.linspace(0.01, 0.10, 20)),
    "l_p": tuple(float(v) for v in np.linspace(0.10, 0.90, 20)),
    "p_w": tuple(float(v) for v in np.linspace(0.05, 0.70, 10)),
}
#: Readings of the study's palm parameter p_w: the factor that turns it into the whole palm width the
#: kernels take (finger bases at +-p_w * factor / 2).  "half" is the default (:mod:`cagekit.underactuated.passive`).
PALM_READINGS = {"half": 2.0, "full": 1.0}
#: Object radii r_o of the study: 10 circles from 0.15 to 0.30.
DEFAULT_RADII = tuple(float(v) for v in np.linspace(0.15, 0.30, 10))
#: theta_p steps of the tabulated free-swing path (:mod:`cagekit.underactuated.passive_contact`).
N_TABLE = 2048


@dataclass(frozen=True)
class PassiveGrid:
    """Starting positions of the passive study: the staggered right half-grid (:mod:`cagekit.underactuated.passive`).

    ``x = (i + 1/2) spacing``, i < nx; ``y = (j + 1/2) spacing``, j < ny; each point also stands
    for its mirror image (-x, y).
    """

    spacing: float = 0.05
    nx: int = 20
    ny: int = 20

    @property
    def x(self) -> np.ndarray:
        return (np.arange(self.nx) + 0.5) * self.spacing

    @property
    def y(self) -> np.ndarray:
        return (np.arange(self.ny) + 0.5) * self.spacing

    def to_dict(self) -> dict:
        return {"spacing": self.spacing, "nx": self.nx, "ny": self.ny}


@dataclass(frozen=True)
class PassiveDesign:
    """One design of the passive sweep, with its stable id (see :func:`passive_design_space`)."""

    id: str
    index: int
    r_p: float
    r_d: float
    k_p: float
    k_d: float
    l_p: float
    l_d: float
    p_w: float

    def params(self) -> dict:
        """The design parameters as plain data (JSON-serialisable)."""
        return {"r_p": self.r_p, "r_d": self.r_d, "k_p": self.k_p, "k_d": self.k_d, "l_p": self.l_p,
                "l_d": self.l_d, "p_w": self.p_w}

    @property
    def values(self) -> tuple[float, ...]:
        """(r_p, r_d, k_p, k_d, l_p, l_d, p_w), the argument order of :func:`passive_cage_score`."""
        return (self.r_p, self.r_d, self.k_p, self.k_d, self.l_p, self.l_d, self.p_w)


def passive_design_space(table: dict | None = None) -> list[PassiveDesign]:
    """The 40,000 designs of the dissertation's table (docs: The model, Under-actuated fingers and passive caging), in a stable order with stable ids.

    Order: nested loops in the table's order, the last fastest: r_p, r_d, k_p, k_d, l_p, p_w (so
    index = ((i_rd * 20 + i_kd) * 20 + i_lp) * 10 + i_pw for the default table).  The id spells
    the indices: ``rp0-rd3-kp0-kd12-lp7-pw9``; it does not depend on floating-point formatting.
    l_d = 1 - l_p.
    """
    t = PASSIVE_TABLE if table is None else table
    keys = ("r_p", "r_d", "k_p", "k_d", "l_p", "p_w")
    tags = ("rp", "rd", "kp", "kd", "lp", "pw")
    out = []
    ranges = [range(len(t[k])) for k in keys]
    for n, idx in enumerate(itertools.product(*ranges)):
        v = {k: float(t[k][i]) for k, i in zip(keys, idx)}
        did = "-".join(f"{tag}{i}" for tag, i in zip(tags, idx))
        out.append(PassiveDesign(did, n, v["r_p"], v["r_d"], v["k_p"], v["k_d"], v["l_p"], 1.0 - v["l_p"], v["p_w"]))
    return out


def passive_designs(table: dict | None = None) -> list[tuple[str, dict]]:
    """``(id, params)`` pairs of :func:`passive_design_space`, the form the sweep framework takes."""
    return [(d.id, d.params()) for d in passive_design_space(table)]


def passive_config(radii=DEFAULT_RADII, grid: PassiveGrid | None = None, require_contact: bool = True,
                   palm: str = "half") -> dict:
    """Everything besides the design that the score depends on (plain data, for the sweep store)."""
    if palm not in PALM_READINGS:
        raise ValueError(f"palm must be one of {', '.join(PALM_READINGS)}, got {palm!r}")
    g = PassiveGrid() if grid is None else grid
    return {"radii": [float(r) for r in radii], "grid": g.to_dict(), "require_contact": bool(require_contact),
            "table_steps": N_TABLE, "palm": palm,
            "rule": "both fingers touch, c_q = L_open / (2 r) <= 1, centre inside the cage region"}


def palm_width(p_w: float, config: dict | None = None) -> float:
    """The whole palm width of a study design with palm parameter ``p_w`` under ``config["palm"]``
    (stores written before 2026-12 have no key: the "full" reading)."""
    palm = "half" if config is None else config.get("palm", "full")
    return float(p_w) * PALM_READINGS[palm]
