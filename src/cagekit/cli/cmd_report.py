"""``cagekit report``: one folder (Markdown, a self-contained HTML page, figures, JSON) from finished studies."""

from __future__ import annotations

import json
from pathlib import Path

from cagekit.cli._args import add_command


def register(sub) -> None:
    p = add_command(sub, "report", help="collect sweep results into a Markdown and HTML report with figures",
                    description="Write DIR/report.md with the design-space figures and summaries of the "
                                "given sweep databases, DIR/report.html (the same report as one self-contained "
                                "page: figures embedded, tables, and the run's configuration) and "
                                "DIR/summary.json for scripts.", raw=False)
    p.add_argument("--planar", default=None, metavar="DB", help="SQLite results of `cagekit sweep planar`")
    p.add_argument("--passive", default=None, metavar="DB", help="SQLite results of `cagekit sweep passive`")
    p.add_argument("--spatial", default=None, metavar="RANK.json",
                   help="the JSON of `cagekit rank spatial --json`: the ranking chart, and a 3-D view and energy "
                        "slices of the top hand with a cube")
    p.add_argument("--out", default="cagekit-report", help="output folder (default cagekit-report)")
    p.add_argument("--json", action="store_true", help="print the summary JSON on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    from cagekit.cli.cmd_sweep import planar_summary
    from cagekit.design.passive import passive_summary
    from cagekit.design.store import read_store
    from cagekit.errors import UserError
    from cagekit.plotting.sweep import passive_definition, passive_design_space, planar_definition, planar_design_space

    from cagekit.cli._args import check_output_path

    if not (args.planar or args.passive or args.spatial):
        raise UserError("give at least one of --planar DB, --passive DB, --spatial RANK.json", source="report")
    check_output_path(args.out, "--out", directory=True)
    # Read (and check) the stores before writing anything.
    planar = _sweep(args.planar, "planar", "--planar") if args.planar else None
    passive = _sweep(args.passive, "passive", "--passive") if args.passive else None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# cagekit report", ""]
    summary: dict = {}
    config: dict = {"inputs": {k: v for k, v in (("--planar", args.planar), ("--passive", args.passive),
                                                 ("--spatial", args.spatial), ("--out", args.out)) if v}}
    if args.planar:
        meta, rows = planar
        rmeta, refined = read_store(args.planar, "refine_tol")  # the stage refined to a tolerance, when run
        if not refined:
            rmeta, refined = read_store(args.planar, "refine")
        s = planar_summary(rows, 0.0, refined, rmeta.get("config"))
        s.pop("elapsed_s")
        summary["planar"] = s
        planar_design_space(rows, meta["config"], out / "planar_design_space.png")
        config["planar sweep"] = _store_config(meta)
        if refined:
            config["planar refinement stage"] = _store_config(rmeta)
        lines += ["## Planar design space", "", f"{s['designs']} designs from `{args.planar}`; "
                  f"{planar_definition(meta['config'])}.", "",
                  "![planar design space](planar_design_space.png)", ""]
        if refined and "tol" in s["refine"]:
            lines += [f"Refinement stage, refined to a tolerance: {s['refine']['rule']} ({s['refine']['designs']} "
                      "scored so far); the best H below is the refined one with its error (the figure shows the "
                      "screening).", ""]
        elif refined:
            from cagekit.design.refine import describe_levels

            lines += [f"Refinement stage: the {s['refine']['top']} best screened designs of each topology re-scored "
                      f"with {describe_levels(s['refine']['per_joint'])}; the best H below is the refined one (the "
                      "figure shows the screening).", ""]
        lines += ["| topology | designs | best H | best design |", "| --- | --- | --- | --- |"]
        order = sorted(s["by_topology"].items(), key=lambda kv: -(kv[1]["best_H"] or 0.0))
        for t, v in order:
            H = "n/a" if v["best_H"] is None else f"{v['best_H']:.5g}"
            if v.get("best_H_err") is not None:
                H += f" +- {v['best_H_err']:.2g}" + (f" (tied: {len(v['tied'])})" if v.get("tied") else "")
            lines.append(f"| {t} | {v['designs']} | {H} | `{v['best_id']}` |")
        lines.append("")
    if args.passive:
        meta, rows = passive
        s = passive_summary(rows, 0.0, meta["config"].get("palm", "full"))
        s.pop("elapsed_s")
        summary["passive"] = s
        passive_design_space(rows, meta["config"], out / "passive_design_space.png")
        config["passive sweep"] = _store_config(meta)
        b = s["best"]
        lines += ["## Passive caging design space", "", f"{s['designs']} designs from `{args.passive}`; best c_T = "
                  f"{b['c_T']:.5g} at " + ", ".join(f"{k} = {b[k]:.4g}" for k in ("r_p", "r_d", "k_p", "k_d", "l_p",
                                                                              "l_d", "p_w"))
                  + f" ({passive_definition(meta['config'])}).", "",
                  "![passive design space](passive_design_space.png)", ""]
    if args.spatial:
        summary["spatial"], more = _spatial(args.spatial, out)
        lines += more
        config["spatial ranking"] = {"preset": summary["spatial"]["preset"] or "not recorded",
                                     "hands": len(summary["spatial"]["hands"]), "top": summary["spatial"]["top"]}
    (out / "report.md").write_text("\n".join(lines))
    from cagekit.report_html import write_report_html

    write_report_html(out / "report.html", lines, out, configuration=config)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"wrote {out / 'report.md'} and {out / 'report.html'}")
    return 0


def _store_config(meta: dict) -> dict:
    """The configuration of a sweep store's stage for the HTML report: its stored config, kind and version."""
    cfg = meta.get("config")
    cfg = dict(cfg) if isinstance(cfg, dict) else {}
    cfg.update({k: meta[k] for k in ("kind", "version", "config_hash") if k in meta})
    return cfg


def _sweep(path: str, kind: str, option: str) -> tuple[dict, list[dict]]:
    """(meta, designs) of the store at ``path``; UserError unless it is a sweep of ``kind`` with designs."""
    from cagekit.design.store import read_store
    from cagekit.errors import UserError

    meta, rows = read_store(path)
    got = meta.get("kind")
    if got != kind:
        other = {"planar": "--planar", "passive": "--passive"}.get(got)
        hint = f"; give it as {other}" if other and other != option else ""
        raise UserError(f"is not a {kind} sweep: the store holds a {got or 'unknown'} sweep ({option} takes the "
                        f"results of 'cagekit sweep {kind}'){hint}", source=path)
    if not rows:
        raise UserError("holds no finished designs yet", source=path)
    return meta, rows


def _spatial(rank_json: str, out: Path) -> tuple[dict, list[str]]:
    """The spatial section: the ranking chart, and the top hand's 3-D view and energy slices (docs: The model, Spatial hands)."""
    from cagekit.cli.plot_spatial import Stages, _hand, _inputs, energy_slices, hand_view, ranking_from_json, \
        slice_stages
    from cagekit.errors import UserError
    from cagekit.plotting.spatial import save
    from cagekit.spatial.objects import parse_solid

    fig, rows, preset = ranking_from_json(rank_json)
    save(fig, out / "spatial_ranking.png")
    top = max(rows, key=lambda r: (r["M_avg"], r["name"]))
    hand = _hand(top["name"])
    solid = parse_solid("cube:side=0.3")
    u = _inputs(hand, None)
    fig = None
    # The energies of the top hand take a minute or two (a progress bar on stderr, stage by stage).
    with Stages(f"report --spatial ({hand.name})", 2 + slice_stages(hand)) as st:
        st.doing("the pose where the hand stores the most energy")
        pose = _pushing_pose(hand, solid, u)
        st.done("3-D view")
        try:
            fig = hand_view(hand, solid, u, pose)
        except UserError:
            pass
        st.done()
        slices = energy_slices(hand, solid, u, stages=st)
    res = (f"at the '{preset}' resolution preset" if preset else
           "preset not recorded in the JSON (written by an older cagekit: 'rank spatial --json' now "
           "records it always; the default is 'standard')")
    lines = ["## Spatial hands", "", f"Ranking by the 6-D manipulability M_avg, from `{rank_json}`, {res}.", "",
             "![ranking](spatial_ranking.png)", "", "| hand | actuators | M_avg |", "| --- | --- | --- |"]
    lines += [f"| {r['name']} | {r['actuators']} | {r['M_avg']:.4g} |"
              for r in sorted(rows, key=lambda r: (-r["M_avg"], r["name"]))]
    lines.append("")
    if fig is not None:
        save(fig, out / "spatial_hand.png")
        lines += [f"The top hand, {hand.name}, with the 0.3 cube where its fingers store the most energy (each actuator "
                  "at 70% of its range):", "",
                  "![hand](spatial_hand.png)", ""]
    save(slices, out / "spatial_slices.png")
    lines += ["Energy slices through its 6-D field for that input:", "", "![slices](spatial_slices.png)", ""]
    return {"hands": rows, "top": top["name"], "preset": preset}, lines


def _pushing_pose(hand, solid, u):
    """The pose of a coarse grid over the palm where the hand input ``u`` stores the most energy (touching)."""
    import numpy as np

    from cagekit.spatial.engine import finger_energy

    g = np.linspace(-0.3, 0.3, 7)
    X, Y, Z = np.meshgrid(g, g, 0.5 * solid.side + np.array([0.05, 0.15, 0.3]), indexing="ij")
    poses = np.column_stack([X.ravel(), Y.ravel(), Z.ravel(), np.zeros((X.size, 3))])
    total = np.zeros(len(poses))
    for f, uf in zip(hand.fingers, hand.split(u)):
        total += finger_energy(f, solid, poses, uf[None])[0][0]
    total = np.where(np.isfinite(total), total, -np.inf)
    return poses[int(np.argmax(total))]
