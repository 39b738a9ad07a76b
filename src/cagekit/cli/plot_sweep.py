"""``cagekit plot sweep RESULTS.sqlite``: design-space figures of a planar or passive sweep."""

from __future__ import annotations

from cagekit.cli._args import add_command


def register(sub) -> None:
    p = add_command(sub, "sweep", help="design-space panels of a sweep's SQLite results",
                    description="Planar sweeps: per topology, H over (p, d) with phi sub-cells, the "
                                "no-caging analogue beside it and the best hand drawn. Passive sweeps: the "
                                "dissertation's grid of panels (rows palm width, columns pulley ratio, each "
                                "panel proximal length against stiffness ratio). A refined planar sweep (--tol) or "
                                "refinement stage (--refine-tol) also gets OUT_ranking.png: each topology's best H "
                                "with its error bar, tied bars grey.",
                    raw=False)
    p.add_argument("results", help="SQLite file written by cagekit sweep")
    p.add_argument("--out", default="sweep.png", help="output image (default sweep.png)")
    p.set_defaults(func=run)


def run(args) -> int:
    from cagekit.cli._args import check_output_path
    from cagekit.design.store import read_store
    from cagekit.errors import UserError

    check_output_path(args.out, "--out")
    meta, rows = read_store(args.results)
    if not rows:
        raise UserError("holds no finished designs yet", source=args.results)
    kind = meta.get("kind")
    if kind == "planar":
        from cagekit.plotting.sweep import planar_design_space

        planar_design_space(rows, meta["config"], args.out)
        ranked = rows if any("H_err" in r.get("extra", {}) for r in rows) else _refined_stage(args.results)
        if ranked:  # a refined sweep or refinement stage (--tol, --refine-tol): its ranking with error bars
            import os

            from cagekit.plotting.ranking import topology_ranking

            root, ext = os.path.splitext(args.out)
            topology_ranking(ranked, root + "_ranking" + (ext or ".png"))
            print(f"wrote {root}_ranking{ext or '.png'}")
    elif kind == "passive":
        from cagekit.plotting.sweep import passive_design_space

        passive_design_space(rows, meta["config"], args.out)
    else:
        raise UserError(f"cannot plot sweeps of kind {kind!r} (planar and passive are supported)",
                        source=args.results)
    print(f"wrote {args.out}")
    return 0


def _refined_stage(path) -> list[dict]:
    """The rows of the store's refinement stage when it was refined to a tolerance (``--refine-tol``), else []."""
    from cagekit.design.store import read_store

    _, rows = read_store(path, "refine_tol")  # ({}, []) when the store has no such stage
    return rows if any("H_err" in r.get("extra", {}) for r in rows) else []
