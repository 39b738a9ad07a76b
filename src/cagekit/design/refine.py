"""The refinement stage of a planar sweep: each topology's best screened designs, re-scored with finer inputs.

H rises with the actuation-input resolution, roughly first order in the input spacing and at a
different rate for each topology (docs/design.md, "Convergence"): the screening resolution (4 set
points per joint, which keeps the full sweep within its time budget) finds the good designs of each
topology, but the middle of the topology ranking moves under refinement.  The refinement stage
therefore re-scores the ``top`` best screened designs of every topology with more set points per
joint, chosen by the number of joints per finger (:data:`DEFAULT_LEVELS`), and ranks the topologies
and picks the best design from those scores.  docs/design.md refines the levels once more: the top
three and bottom eight topologies and 13 of the 14 topology bests hold; three topologies within 3.5%
of each other reorder, and the best design ties (0.15%) with another RRP design, so the order of
near-ties is resolution-dependent.
"""

from __future__ import annotations

from collections.abc import Mapping

from cagekit.errors import UserError

__all__ = ["DEFAULT_LEVELS", "DEFAULT_TOP", "candidates", "check_levels", "describe_levels", "per_joint_for",
           "refine_config"]

#: Set points per joint of the refinement stage, by joints per finger.
DEFAULT_LEVELS = {"1": 25, "2": 13, "3": 7}
#: Designs per topology carried from the screening into the refinement stage.
DEFAULT_TOP = 3


def candidates(rows: list[dict], top: int, *, ties: bool = False) -> list[tuple[str, dict]]:
    """The ``top`` best screened designs of each topology, as (id, params), in a stable order: topologies by
    joints per finger, then by name (the cheaper first, so an interrupted stage has scored whole joint counts).

    ``rows`` are stored designs (:func:`cagekit.design.store.read_store`); a design without a score
    ranks last; ties go by id.  With ``ties``, every design whose screening score equals the ``top``-th's is kept
    too (the refinement to a tolerance: the screening cannot order them, so the cut must not either).
    """
    by: dict[str, list[dict]] = {}
    for r in rows:
        by.setdefault(r["params"]["topology"], []).append(r)
    out = []
    for t in sorted(by, key=lambda t: (len(t), t)):
        ranked = sorted(by[t], key=lambda r: (r["score"] is None, -(r["score"] or 0.0), r["id"]))
        k = min(top, len(ranked))
        if ties and 0 < k < len(ranked):
            cut = ranked[k - 1]["score"]
            while k < len(ranked) and ranked[k]["score"] == cut:
                k += 1
        out.extend((r["id"], r["params"]) for r in ranked[:k])
    return out


def cut_score(rows: list[dict], topology: str, top: int):
    """The screening score of the last design :func:`candidates` keeps of ``topology`` (``ties=True``), and
    whether any design of it is pruned: (score, pruned)."""
    mine = [r for r in rows if r["params"]["topology"] == topology]
    kept = candidates(mine, top, ties=True)
    last = {r["id"]: r for r in mine}[kept[-1][0]] if kept else None
    return (None if last is None else last["score"]), len(kept) < len(mine)


def check_levels(levels, source: str = "--config", field: str = "refine_levels") -> dict:
    """``levels`` as {"1": int, "2": int, "3": int} (set points per joint by joints per finger)."""
    if not isinstance(levels, Mapping):
        raise UserError(f"must be a mapping of joints per finger to set points per joint, e.g. {DEFAULT_LEVELS}",
                        source=source, field=field)
    out = {}
    for k in ("1", "2", "3"):
        v = levels.get(k, levels.get(int(k)))
        if not isinstance(v, int) or isinstance(v, bool) or v < 2:
            raise UserError(f"needs an integer >= 2 for {k}-joint fingers, got {v!r}", source=source, field=field)
        out[k] = v
    extra = sorted(str(k) for k in levels if str(k) not in out)
    if extra:
        raise UserError(f"unknown joint count(s) {', '.join(extra)}; allowed: 1, 2, 3", source=source, field=field)
    return out


def per_joint_for(per_joint, hand) -> int:
    """Set points per joint of ``hand``: ``per_joint`` itself, or its entry for the hand's joints per finger."""
    if not isinstance(per_joint, Mapping):
        return int(per_joint)
    counts = {f.n_joints for f in hand.fingers}
    if len(counts) != 1:
        raise UserError(f"set points by joint count need fingers of one joint count; {hand.name!r} has "
                        f"{sorted(counts)}")
    return int(per_joint[str(counts.pop())])


def describe_levels(levels: Mapping) -> str:
    """``levels`` in words, e.g. "25 / 13 / 7 set points per joint for fingers of 1 / 2 / 3 joints"."""
    keys = sorted(levels, key=int)
    return (" / ".join(str(levels[k]) for k in keys) + " set points per joint for fingers of "
            + " / ".join(keys) + " joints")


def refine_config(config: dict, levels: Mapping, top: int) -> dict:
    """The configuration of the refinement stage of the screening ``config`` (hashed into its store)."""
    return {**config, "per_joint": dict(levels), "refine_top": int(top)}
