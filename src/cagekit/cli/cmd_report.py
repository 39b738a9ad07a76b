"""``cagekit report``: one folder (Markdown + figures + JSON) from finished studies."""

from __future__ import annotations

import json
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("report", help="collect sweep results into a Markdown report with figures",
                       description="Write DIR/report.md with the design-space figures and summaries of the "
                                   "given sweep databases (and DIR/summary.json for scripts).")
    p.add_argument("--planar", default=None, metavar="DB", help="SQLite results of `cagekit sweep planar`")
    p.add_argument("--passive", default=None, metavar="DB", help="SQLite results of `cagekit sweep passive`")
    p.add_argument("--out", default="cagekit-report", help="output folder (default cagekit-report)")
    p.add_argument("--json", action="store_true", help="print the summary JSON on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    from cagekit.cli.cmd_sweep import planar_summary
    from cagekit.design.passive import passive_summary
    from cagekit.design.store import read_store
    from cagekit.errors import UserError
    from cagekit.plotting.sweep import passive_design_space, planar_design_space

    if not (args.planar or args.passive):
        raise UserError("give at least one of --planar DB, --passive DB", source="report")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# cagekit report", ""]
    summary: dict = {}
    if args.planar:
        meta, rows = read_store(args.planar)
        rmeta, refined = read_store(args.planar, "refine")
        s = planar_summary(rows, 0.0, refined, rmeta.get("config"))
        s.pop("elapsed_s")
        summary["planar"] = s
        planar_design_space(rows, meta["config"], out / "planar_design_space.png")
        lines += ["## Planar design space", "", f"{s['designs']} designs from `{args.planar}`.", "",
                  "![planar design space](planar_design_space.png)", ""]
        if refined:
            from cagekit.design.refine import describe_levels

            lines += [f"Refinement stage: the {s['refine']['top']} best screened designs of each topology re-scored "
                      f"with {describe_levels(s['refine']['per_joint'])}; the best H below is the refined one (the "
                      "figure shows the screening).", ""]
        lines += ["| topology | designs | best H | best design |", "| --- | --- | --- | --- |"]
        order = sorted(s["by_topology"].items(), key=lambda kv: -(kv[1]["best_H"] or 0.0))
        for t, v in order:
            H = "n/a" if v["best_H"] is None else f"{v['best_H']:.5g}"
            lines.append(f"| {t} | {v['designs']} | {H} | `{v['best_id']}` |")
        lines.append("")
    if args.passive:
        meta, rows = read_store(args.passive)
        s = passive_summary(rows, 0.0)
        s.pop("elapsed_s")
        summary["passive"] = s
        passive_design_space(rows, meta["config"], out / "passive_design_space.png")
        b = s["best"]
        lines += ["## Passive caging design space", "", f"{s['designs']} designs from `{args.passive}`; best c_T = "
                  f"{b['c_T']:.5g} at " + ", ".join(f"{k} = {b[k]:.4g}" for k in ("r_p", "r_d", "k_p", "k_d", "l_p",
                                                                              "l_d", "p_w")) + ".", "",
                  "![passive design space](passive_design_space.png)", ""]
    (out / "report.md").write_text("\n".join(lines))
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if args.json:
        print(json.dumps(summary))
    else:
        print(out / "report.md")
    return 0
