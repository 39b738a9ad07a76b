"""Argument helpers shared by the commands: parser building (sub-commands, the hand and object arguments),
strict number lists, hand and object loading."""

from __future__ import annotations

import argparse
import math

from cagekit.errors import UserError
from cagekit.paths import check_output_path  # noqa: F401  (re-exported for the commands)

__all__ = ["parse_floats", "parse_pose", "load_hand_arg", "load_object_arg", "positive_int", "check_output_path",
           "add_command", "add_kinds", "add_hand_object", "add_thickness", "add_quiet"]


def _numbers(text: str, option: str, what: str, finite: bool) -> list[float]:
    """The comma-separated numbers of ``text``, checked left to right (UserError naming ``option``; ``what``:
    the expected items, for the message; ``finite``: refuse NaN and inf)."""
    items = [t.strip() for t in str(text).split(",")]
    if not text or any(t == "" for t in items):
        raise UserError(f"expected comma-separated numbers, got {text!r}", source=option)
    values = []
    for t in items:
        try:
            v = float(t)
        except ValueError:
            raise UserError(f"{t!r} is not a number (expected comma-separated {what})", source=option) from None
        if finite and not math.isfinite(v):
            raise UserError(f"values must be finite numbers (no NaN or inf), got {t!r}", source=option)
        values.append(v)
    return values


def parse_floats(text: str, option: str, counts: tuple[int, ...] | None = None) -> list[float]:
    """Comma-separated numbers, all finite; ``counts`` restricts how many (UserError naming ``option``)."""
    values = _numbers(text, option, "numbers", finite=True)
    if counts is not None and len(values) not in counts:
        want = " or ".join(str(c) for c in counts)
        raise UserError(f"expected {want} numbers, got {len(values)} in {text!r}", source=option)
    return values


def parse_pose(text: str, option: str = "--pose") -> tuple[float, float, float]:
    """``X,Y`` or ``X,Y,BETA`` (beta in rad, default 0)."""
    v = parse_floats(text, option, counts=(2, 3))
    return (v[0], v[1], v[2] if len(v) == 3 else 0.0)


def parse_setpoint_text(text: str, option: str = "--setpoint") -> list[float]:
    """Comma-separated set points; NaN and inf are kept so that :func:`check_setpoints` names them."""
    return _numbers(text, option, "set points", finite=False)


def load_hand_arg(ref: str):
    from cagekit.kinematics.handfile import load_hand

    return load_hand(ref)


def load_object_arg(spec: str):
    from cagekit.geometry.shapes import parse_object

    return parse_object(spec, source="--object")


def positive_int(option: str, value: int, minimum: int = 1) -> int:
    if value < minimum:
        raise UserError(f"must be an integer >= {minimum}, got {value}", source=option)
    return value


def check_nbeta(option: str, value: int) -> int:
    """``--nbeta``: 1 or at least 3 (with 2 orientations the rotation derivative is degenerate)."""
    from cagekit.constants import NBETA_MESSAGE

    positive_int(option, value, 1)
    if value == 2:
        raise UserError(NBETA_MESSAGE, source=option)
    return value


HAND_HELP = "the hand: a YAML hand file or a built-in hand builtin:NAME (e.g. builtin:t42f)"
OBJECT_HELP = ("the object, as a spec string: circle:radius=R, square:side=S, rect:width=W,height=H, "
               "egg:r1=R1,r2=R2,offset=D, 'polygon:vertices=X1 Y1;X2 Y2;...' (vertices in order around the "
               "boundary; a non-convex polygon is split into convex parts), disc:x=X,y=Y,radius=R (a circle off "
               "the reference point, for unions) or 'union:PART|PART|...' (parts that overlap or touch, e.g. "
               "'union:rect:width=0.4,height=0.1|disc:x=0.2,y=0,radius=0.08'); lengths in the hand's unit, "
               "the body origin (0, 0) is the point the pose grid places")
SETPOINT_HELP = ("commanded set points T1,T2,..., finger by finger, joint by joint (rad for revolute joints, "
                 "extension for prismatic ones); write --setpoint=... when the first value is negative")
THICKNESS_HELP = "link diameter as a fraction of the finger length (default 0.02)"


def add_command(subparsers, name: str, help: str, description: str, epilog: str | None = None,
                raw: bool = True) -> argparse.ArgumentParser:
    """The parser of sub-command ``name``; ``raw``: the description and epilog keep their own line breaks
    (:class:`argparse.RawDescriptionHelpFormatter`), else argparse re-wraps them."""
    formatter = argparse.RawDescriptionHelpFormatter if raw else argparse.HelpFormatter
    return subparsers.add_parser(name, help=help, description=description, epilog=epilog, formatter_class=formatter)


def add_kinds(parser: argparse.ArgumentParser, dest: str, metavar: str):
    """The sub-parsers of ``parser`` (stored in ``args.<dest>``); without one, the command prints its help and
    exits with 2."""

    def _no_kind(args) -> int:
        parser.print_help()
        return 2

    parser.set_defaults(func=_no_kind)
    return parser.add_subparsers(dest=dest, metavar=metavar, parser_class=type(parser))


def add_hand_object(parser: argparse.ArgumentParser, object_help: str = OBJECT_HELP) -> None:
    """The positional ``HAND`` and the required ``--object SPEC``."""
    parser.add_argument("hand", metavar="HAND", help=HAND_HELP)
    parser.add_argument("--object", required=True, metavar="SPEC", help=object_help)


def add_thickness(parser: argparse.ArgumentParser) -> None:
    """``--thickness T`` of the MuJoCo models (link diameter in finger lengths)."""
    parser.add_argument("--thickness", type=float, default=0.02, metavar="T", help=THICKNESS_HELP)


def add_quiet(parser: argparse.ArgumentParser, help: str = "no progress bar") -> None:
    """``--quiet``: no progress output on stderr."""
    parser.add_argument("--quiet", action="store_true", help=help)
