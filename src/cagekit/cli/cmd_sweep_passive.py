"""``cagekit sweep passive``: the 40,000-design passive-caging sweep (registered by cmd_sweep)."""

from __future__ import annotations

import json

from cagekit.cli._args import add_command
from cagekit.cli._sweep_options import add_run_options, check_run_args


def register(sub) -> None:
    p = add_command(sub, "passive", help="under-actuated passive-caging sweep (40,000 tendon-hand designs)",
                    description="Score every design of the dissertation's passive-caging table (docs: The model, Under-actuated fingers and passive caging) by its total cage score c_T: how many "
                                "starting positions simply closing the hand cages each of 10 circles, and "
                                "how tightly.", raw=False)
    p.add_argument("--config", default=None, help="YAML overriding the design table (r_p, r_d, k_p, k_d, l_p, "
                                                  "p_w: lists), the object radii (radii: list) or the reading "
                                                  "of p_w (palm: half, the default: the palm centre to each "
                                                  "finger base, bases at +-p_w; full: the whole palm, bases at "
                                                  "+-p_w / 2, the definition before 2026-12)")
    add_run_options(p)
    p.set_defaults(func=run, batch_size=250)


def run(args) -> int:
    import time

    from cagekit.design.passive import load_passive_config, passive_summary, passive_sweep_designs, \
        score_passive_batch
    from cagekit.design.store import read_store
    from cagekit.design.sweep import run_sweep

    check_run_args(args)
    t0 = time.perf_counter()
    cfg = load_passive_config(args.config)
    run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, args.out, cfg,
              workers=args.workers, scheduler=args.scheduler, resume=args.resume, batch_size=args.batch_size,
              progress=not args.no_progress, limit=args.limit)
    _, rows = read_store(args.out)
    summary = passive_summary(rows, time.perf_counter() - t0, cfg["palm"])
    if args.json:
        print(json.dumps(summary))
    else:
        b = summary["best"]
        print(f"{summary['designs']} designs in {args.out} ({summary['elapsed_s']:.1f} s)")
        if b:
            print("best: " + ", ".join(f"{k}={v:.4g}" for k, v in b.items() if k != "id"))
    return 0
