"""Entry point of the ``cagekit`` command.

Each command lives in ``cagekit.cli.cmd_<name>`` and provides ``register(subparsers)``, which adds
its parser and sets ``func`` (taking the parsed ``args``, returning an exit code).  Heavy imports
happen inside ``func`` so that ``--help`` stays fast.

User errors (:class:`cagekit.errors.UserError`) print one line to stderr and exit with code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS = ["energy", "field", "demo", "metric", "sweep", "plan", "export", "validate", "rank", "report", "plot",
            "import"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse usage errors are user errors too: exit 2, one line
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    from cagekit import __version__

    parser = _Parser(prog="cagekit", description="Whole-hand caging manipulation: energy fields, caging "
                     "metrics, design search and planning for back-drivable robot hands.")
    parser.add_argument("--version", action="version", version=f"cagekit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"cagekit.cli.cmd_{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"cagekit.cli.cmd_{name}":
                continue  # command not built yet
            raise
        mod.register(sub)
    return parser


class _warnings_as_lines:
    """Within a command, :class:`cagekit.errors.CagekitWarning` prints as one ``cagekit: warning: ...`` line
    on stderr (each distinct warning once), instead of Python's two-line warning with a source line."""

    def __enter__(self):
        import warnings

        from cagekit.errors import CagekitWarning

        self._ctx = warnings.catch_warnings()
        self._ctx.__enter__()
        warnings.simplefilter("default", CagekitWarning)
        previous = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            if issubclass(category, CagekitWarning):
                print(f"cagekit: warning: {message}", file=sys.stderr)
            else:
                previous(message, category, filename, lineno, file, line)

        warnings.showwarning = show
        return self

    def __exit__(self, *exc):
        return self._ctx.__exit__(*exc)


def main(argv: list[str] | None = None) -> int:
    from cagekit.errors import UserError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with _warnings_as_lines():
            return int(args.func(args) or 0)
    except UserError as exc:
        print(f"cagekit: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cagekit: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `cagekit ... | head`: the reader left, nothing more to say
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
