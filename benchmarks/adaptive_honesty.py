"""Honesty of the refined scores' error estimates (issue 17 item 3) on many designs.  Prints and appends JSON lines.

For each hand: :func:`cagekit.metrics.adaptive.refined_scores` at ``--tol`` (the deciding inputs verified by the
polish, the default) on a reduced pose grid (``--nx`` x ``--ny`` positions of the planar study's grid, 3
orientations for squares, for 3-joint fingers its x window 3..8 and y 1..4; the study's engine sizes), then, at the ``--check`` poses of largest refined radius,
two references:

* ``union``: :func:`cagekit.metrics.adaptive_reference.uniform_radii` of the union of the refined inputs and a fine
  uniform grid far finer than the refinement's start (plain / caging: 2049 / - for 1-joint fingers, 129 / 33 for
  2-joint, 17 / 9 for 3-joint), verified the same way: what a global fine sample finds beyond the refinement;
* ``reference``: the refined pose's deciding inputs re-evaluated with the reference solver (and the verification
  continued with it): the physical model's radii, against the polish.

A hand passes when, summed over its checked poses, |reference - refined| <= the summed estimates (two-sided since
session 17: a refined radius above a reference by more than its estimate fails too) and <= 1% of the reference,
for both radii and both references.  Hands: every planar topology's best design of the 2026-12 sweep
(docs/planar_refine_2026-12.csv), ``--extra`` more drawn at random (seeded) from the study's designs, and the
built-in T42-like hands.

Usage: python benchmarks/adaptive_honesty.py [--out runs/adaptive_honesty.jsonl] [--tol 0.01] [--extra 6]
       [--informative 9] [--only ID ...] [--object SPEC] [--nx 24 --ny 12] [--reference-starts 30]
Resumable: hands already in ``--out`` are skipped.
       python benchmarks/adaptive_honesty.py --summarize docs/adaptive_honesty_2026-12.jsonl ... (judge stored rows)
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import random
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from cagekit.design.planar import PlanarConfig, study_grid  # noqa: E402
from cagekit.geometry.shapes import parse_object  # noqa: E402
from cagekit.kinematics.handfile import load_hand  # noqa: E402
from cagekit.metrics.adaptive import refined_scores  # noqa: E402
from cagekit.metrics.adaptive_hull import nearest_facets  # noqa: E402
from cagekit.metrics.adaptive_reference import uniform_radii  # noqa: E402
from cagekit.metrics.ball import minkowski_ball_radius  # noqa: E402
from cagekit.metrics.radii import gradient_dims  # noqa: E402

FINE = {1: (2049, 0), 2: (129, 33), 3: (17, 9)}
ROOT = Path(__file__).resolve().parents[1]


def hands(extra: int, seed: int = 7, informative: int = 0):
    cfg = PlanarConfig()
    designs = {d.id: d for d in cfg.designs()}
    best = {}
    with open(ROOT / "docs" / "planar_refine_2026-12.csv") as fh:
        for row in csv.DictReader(fh):
            t = row["topology"]
            if t not in best or float(row["score"]) > float(best[t]["score"]):
                best[t] = row
    out = [(row["id"], designs[row["id"]].hand()) for row in best.values()]
    rng = random.Random(seed)
    pool = sorted(set(designs) - {i for i, _ in out})
    out += [(i, designs[i].hand()) for i in rng.sample(pool, extra)]
    if informative:  # more designs, drawn among those with a positive screening M_avg, over the joint counts in turn
        with open(ROOT / "docs" / "planar_sweep_2026-12.csv") as fh:
            positive = sorted(row["id"] for row in csv.DictReader(fh) if float(row["M_avg"] or 0) > 0)
        taken = {i for i, _ in out}
        by_joints = {}
        for i in positive:
            if i not in taken:
                by_joints.setdefault(len(designs[i].params()["topology"]), []).append(i)
        rng2 = random.Random(seed + 4)
        for v in by_joints.values():
            rng2.shuffle(v)
        k = 0
        while k < informative and any(by_joints.values()):
            for n in sorted(by_joints):
                if by_joints[n] and k < informative:
                    i = by_joints[n].pop()
                    out.append((i, designs[i].hand()))
                    k += 1
    out += [(f"builtin:{n}", load_hand(f"builtin:{n}")) for n in ("t42f", "t42")]
    return out, cfg


def check_hand(name, hand, shape, cfg, args):
    n = max(f.n_joints for f in hand.fingers)
    sizes = [tuple(cfg.engine_sizes[str(f.n_joints)]) for f in hand.fingers] if name.startswith(("R", "P")) else None
    grid = study_grid(shape, args.nx, args.ny, 3)
    if n == 3:  # as tests/metrics/test_adaptive.py: an x window of the grid (3-joint fingers cost ~10x)
        from cagekit.energy.field import PoseGrid

        grid = PoseGrid(grid.x[3:9], grid.y[:4], grid.beta)
    refs = []
    t0 = time.perf_counter()
    res = refined_scores(hand, shape, grid, tol=args.tol, sizes=sizes, keep_refiners=refs)
    t_ref = time.perf_counter() - t0
    d = gradient_dims(shape, grid)
    n_plain, n_cage = FINE[n]
    check = sorted((p for p in refs if p.r[-1] > 0), key=lambda p: -p.r[-1])[:args.check]
    rows = []
    for pr in check:
        got = (pr.r[-1], pr.rc[-1])
        err = (float(res.radius_err[pr.pose]), float(res.cage_radius_err[pr.pose]))
        r_u, rc_u, _ = uniform_radii(pr.field, pr.pose, n_plain, d=d, sizes=sizes, cage=n_cage == 0, union=pr,
                                     verify=res.verify, band=args.tol)
        if n_cage:
            rc_u = uniform_radii(pr.field, pr.pose, n_cage, d=d, sizes=sizes, union=pr, verify=res.verify,
                                 band=args.tol)[1]
        for s in pr.sets:  # the reference solver from scratch on the deciding inputs
            s.exact[:] = False
        pr.drop = 0.0
        pr.opts = dict(pr.opts, verify="reference")
        pr.verify()
        r_s = minkowski_ball_radius([s.forces for s in pr.sets])
        rc_s = nearest_facets(pr.cage_pts, 1)[0] if pr.cage_pts is not None and len(pr.cage_pts) > d else 0.0
        rows.append({"pose": list(pr.pose), "r": got[0], "rc": got[1], "r_err": err[0], "rc_err": err[1],
                     "union_r": r_u, "union_rc": rc_u, "reference_r": r_s, "reference_rc": rc_s})
    verdict = judge(rows)
    return {"hand": name, "object": shape.spec if hasattr(shape, "spec") else str(shape), "joints": n,
            "H_O": res.H_O, "H_O_err": res.H_O_err, "mean_radius": res.mean_radius,
            "mean_radius_err": res.mean_radius_err, "converged": res.converged, "seconds_refined": round(t_ref, 1),
            "seconds_total": round(time.perf_counter() - t0, 1), "poses_checked": len(rows), "rows": rows,
            "verdict": verdict,
            "passed": passed(verdict)}


def judge(rows: list[dict]) -> dict:
    """Verdicts of both references on both radii, summed over the checked poses' rows."""
    verdict = {}
    for ref in ("union", "reference"):
        for key, e in (("r", "r_err"), ("rc", "rc_err")):
            R = sum(row[f"{ref}_{key}"] for row in rows)
            G = sum(row[key] for row in rows)
            E = sum(row[e] for row in rows)
            verdict[f"{ref}_{key}"] = verdict_of(R, G, E)
    return verdict


def summarize(paths: list[str]) -> list[dict]:
    """The last row of each hand over ``paths`` (JSON lines, in order), judged again by the current rule: one
    dict per hand with its object, joints, window, reference starts, whether any checked radius is positive
    (``informative``), ``passed`` now and ``passed_as_recorded``."""
    last = {}
    for p in paths:
        for line in Path(p).read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                last[row["hand"]] = row
    out = []
    for name, row in last.items():
        verdict = judge(row["rows"])
        out.append({"hand": name, "object": row["object"], "joints": row["joints"], "window": row.get("window", 3),
                    "reference_starts": row.get("reference_starts", 6),
                    "informative": any(r["r"] > 0 or r["rc"] > 0 for r in row["rows"]),
                    "passed": passed(verdict), "passed_as_recorded": row["passed"],
                    "failed_checks": sorted(k for k, v in verdict.items() if not _holds(v))})
    return out


def verdict_of(reference: float, refined: float, estimate: float) -> dict:
    """One reference's verdict on a summed radius: the miss (reference - refined), whether the estimate covers
    it from below only (``within_estimate``, the rule until session 17) and from both sides
    (``within_estimate_two_sided``: a refined radius above a reference by more than its estimate is not honest
    either), and whether it is within 1% of the reference."""
    miss = reference - refined
    return {"reference": reference, "refined": refined, "estimate": estimate, "miss": miss,
            "within_estimate": bool(miss <= estimate + 1e-12),
            "within_estimate_two_sided": bool(abs(miss) <= estimate + 1e-12),
            "within_1pct": bool(abs(miss) <= 0.01 * reference + 1e-12)}


def passed(verdict: dict) -> bool:
    """A hand passes when every reference's miss is within the estimate from both sides and within 1%."""
    return all(_holds(v) for v in verdict.values())


def _holds(v: dict) -> bool:
    return v["within_estimate_two_sided"] and v["within_1pct"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "runs" / "adaptive_honesty.jsonl"))
    ap.add_argument("--tol", type=float, default=0.01)
    ap.add_argument("--extra", type=int, default=6)
    ap.add_argument("--informative", type=int, default=0,
                    help="also this many designs drawn (seeded) among those with a positive M_avg in the 2026-12 "
                         "screening (docs/planar_sweep_2026-12.csv), 1-, 2- and 3-joint in turn: designs the check "
                         "is not vacuous on")
    ap.add_argument("--reference-starts", type=int, default=6,
                    help="SLSQP starts of the reference solver in the reference check (its default 6 can miss the "
                         "optimum at set points on a joint limit; cagekit.metrics.adaptive_stencil.REFERENCE_STARTS)")
    ap.add_argument("--check", type=int, default=3, help="poses checked per hand (largest refined radii)")
    ap.add_argument("--nx", type=int, default=12)
    ap.add_argument("--ny", type=int, default=6)
    ap.add_argument("--only", nargs="*", default=None,
                    help="hand names to run (default all): the listed hands or any design id of the study")
    ap.add_argument("--object", default=None,
                    help="object spec for every hand run (default: circle and square in turn, as below)")
    ap.add_argument("--square-max-joints", type=int, default=3,
                    help="hands with fingers of more joints get the circle instead of the square (3-joint squares "
                         "cost minutes each)")
    ap.add_argument("--summarize", nargs="+", metavar="JSONL", default=None,
                    help="run nothing: judge the last row of each hand in these files (later files win) by the "
                         "current rule and print one JSON line per hand, then the counts")
    args = ap.parse_args()
    if args.summarize:
        hands_ = summarize(args.summarize)
        for h in hands_:
            print(json.dumps(h))
        info = [h for h in hands_ if h["informative"]]
        print(json.dumps({"hands": len(hands_), "informative": len(info), "passed": sum(h["passed"] for h in info),
                          "failed": [h["hand"] for h in info if not h["passed"]]}))
        return
    from cagekit.metrics import adaptive_stencil

    adaptive_stencil.REFERENCE_STARTS = args.reference_starts
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    done = set()
    if out.exists():
        done = {json.loads(line)["hand"] for line in out.read_text().splitlines() if line.strip()}
    hs, cfg = hands(args.extra, informative=args.informative)
    if args.only:  # any study design may be named, not only those the list above draws
        listed = {name for name, _ in hs}
        designs = {d.id: d for d in cfg.designs()}
        unknown = sorted(set(args.only) - listed - set(designs))
        if unknown:
            ap.error(f"--only: not a study design or listed hand: {', '.join(unknown)}")
        hs += [(name, designs[name].hand()) for name in args.only if name not in listed]
    njoints = {name: max(f.n_joints for f in hand.fingers) for name, hand in hs}
    order = sorted(range(len(hs)), key=lambda k: njoints[hs[k][0]])  # the cheap ones first
    for k in order:
        name, hand = hs[k]
        if name in done or (args.only and name not in args.only):  # a hand is checked with one object only
            continue
        square = k % 2 == 1 and njoints[name] <= args.square_max_joints
        spec = args.object or ("square:side=0.55" if square else "circle:radius=0.275")
        row = check_hand(name, hand, parse_object(spec), cfg, args)
        row["object"] = spec
        row["tol"] = args.tol
        row["reference_starts"] = args.reference_starts
        row["grid"] = [args.nx, args.ny]
        with out.open("a") as fh:
            fh.write(json.dumps(row) + "\n")
        print(json.dumps({k: row[k] for k in ("hand", "object", "H_O", "H_O_err", "converged", "seconds_total",
                                                "passed")}), flush=True)
    rows = [json.loads(line) for line in out.read_text().splitlines() if line.strip()]
    print(json.dumps({"hands": len(rows), "passed": sum(r["passed"] for r in rows),
                      "failed": [r["hand"] for r in rows if not r["passed"]]}))


if __name__ == "__main__":
    main()
