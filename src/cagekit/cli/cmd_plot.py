"""``cagekit plot KIND ...``: figures, one subcommand per plot kind.

Plot kind X lives in its own module ``cagekit.cli.plot_X`` providing ``register(subparsers)``,
which adds its parser (with a ``--help``) and sets ``func(args) -> int``, exactly like the
top-level commands of :mod:`cagekit.cli.main`.  To add a kind, write the module and append its name
to :data:`PLOTS`; kinds whose module does not exist yet are skipped.
"""

from __future__ import annotations

import importlib

from cagekit.cli._args import add_command, add_kinds

PLOTS = ["field", "metric", "cage", "design", "sweep", "plan", "graph", "validate", "underactuated", "spatial"]


def register(subparsers) -> None:
    p = add_command(
        subparsers, "plot",
        help="draw figures (PNG): energy fields, metrics, ...",
        description="Draw a figure as an image file (PNG, or any format matplotlib writes, from the --out "
                    "suffix). Choose the kind of figure; 'cagekit plot KIND --help' describes each.")
    kinds = add_kinds(p, "plot_kind", "KIND")
    names = []
    for name in PLOTS:
        try:
            mod = importlib.import_module(f"cagekit.cli.plot_{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"cagekit.cli.plot_{name}":
                continue  # plot kind not built yet
            raise
        mod.register(kinds)
        names.append(name)
    p.epilog = "available kinds: " + (", ".join(names) if names else "(none)")
