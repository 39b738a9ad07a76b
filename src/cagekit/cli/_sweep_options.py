"""Options shared by the sweep commands (``cagekit sweep planar|passive``) and their checks."""

from __future__ import annotations

import argparse


def add_run_options(p: argparse.ArgumentParser) -> None:
    """The run options of ``sweep planar`` and ``sweep passive``: --out, --workers, --scheduler, --resume, --limit,
    --batch-size, --json, --no-progress."""
    p.add_argument("--out", required=True, help="SQLite results file (written as designs complete)")
    p.add_argument("--workers", type=int, default=None, help="local worker processes (default: CPU count)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask distributed cluster at ADDRESS (e.g. tcp://10.0.0.5:8786); a worker lost "
                        "mid-sweep only costs time (Dask runs its tasks again, the results are the same)")
    p.add_argument("--resume", action="store_true", help="continue the sweep stored in --out, skipping done designs")
    p.add_argument("--limit", type=int, default=None, help="stop after this many new designs")
    p.add_argument("--batch-size", type=int, help="designs per task")
    p.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def check_run_args(args) -> None:
    """UserError for run options that cannot work (checked before any work): --out, --workers, --batch-size,
    --limit."""
    from cagekit.cli._args import check_output_path, positive_int

    check_output_path(args.out, "--out")
    if args.workers is not None:
        positive_int("--workers", args.workers, 1)
    if args.batch_size is not None:
        positive_int("--batch-size", args.batch_size, 1)
    if args.limit is not None:
        positive_int("--limit", args.limit, 0)
