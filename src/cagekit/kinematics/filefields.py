"""Shared reading and validation helpers of the YAML hand files.

Used by :mod:`cagekit.kinematics.handfile` (planar hands) and :mod:`cagekit.spatial.handfile`
(spatial hands).  Every failure is a :class:`~cagekit.errors.UserError` naming the file, the field,
what is wrong and what is allowed.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path
from typing import Any, Callable

import yaml

from cagekit.errors import UserError

__all__ = ["HandFileLoader", "load_yaml", "parse_yaml", "read_hand_yaml", "check_keys", "joint_range", "joint_type",
           "hand_name", "flag", "nonnegative", "coupling_of", "COUPLING_KEYS"]

#: The keys of a finger's ``coupling`` section (tendon-driven fingers), planar and spatial alike.
COUPLING_KEYS = {"pulley_radii", "stiffness", "tension"}

#: YAML 1.2 floats: PyYAML follows YAML 1.1, whose float pattern needs a decimal point and a signed
#: exponent, so ``1e-3``, ``1E5`` or ``2.5e3`` would load as *strings*.  This pattern (the usual fix,
#: see the PyYAML issue tracker, #173) also accepts an exponent without a point or without a sign.
_FLOAT_RE = re.compile(r"""^(?:
     [-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X)
_FLOAT_TAG = "tag:yaml.org,2002:float"


class HandFileLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that reads YAML 1.2-style floats (``1e-3``, ``1E5``, ``-2e+4``) as numbers.

    Everything else is resolved as by ``yaml.safe_load``: strings stay strings (``pi/2``, ``R``,
    ``1e``), integers stay integers.
    """


HandFileLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != _FLOAT_TAG]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
HandFileLoader.add_implicit_resolver(_FLOAT_TAG, _FLOAT_RE, list("-+0123456789."))


def load_yaml(text: str) -> Any:
    """``yaml.load(text, HandFileLoader)``: safe loading with YAML 1.2 floats (may raise ``yaml.YAMLError``)."""
    return yaml.load(text, Loader=HandFileLoader)  # noqa: S506 - a SafeLoader subclass


def parse_yaml(text: str, source: str) -> Any:
    """:func:`load_yaml` of ``text``; a syntax error becomes a UserError with its line and column."""
    try:
        return load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise UserError(f"invalid YAML{where}: {getattr(exc, 'problem', exc)}", source=source) from None


def read_hand_yaml(ref: str, prefix: str, package: str, builtins: Callable[[], list[str]], what: str) -> Any:
    """Parse the hand file ``ref``: a built-in ``PREFIX:NAME`` (``package``/hands/NAME.yaml) or a path.

    ``builtins`` lists the built-in names; ``what`` names the kind of hand in the messages
    (``hand``, ``spatial hand``).
    """
    if ref.startswith(f"{prefix}:"):
        name = ref.split(":", 1)[1]
        if name not in builtins():
            raise UserError(f"unknown built-in {what} {name!r}; available: {', '.join(builtins())}", source=ref)
        text = (resources.files(package) / "hands" / f"{name}.yaml").read_text()
        return parse_yaml(text, ref)
    path = Path(ref)
    if path.is_dir():
        raise UserError(f"is a directory, not a {what} file (give a YAML file or {prefix}:NAME; built-ins: "
                        f"{', '.join(builtins())})", source=ref)
    if not path.is_file():
        raise UserError(f"{what} file not found (give a YAML path or {prefix}:NAME; built-ins: "
                        f"{', '.join(builtins())})", source=ref)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read hand file: {exc}", source=ref) from None
    return parse_yaml(text, ref)


def check_keys(d: Any, allowed: set[str], source: str, field: str) -> dict:
    """``d`` itself, after checking that it is a mapping with no keys outside ``allowed``."""
    if not isinstance(d, dict):
        raise UserError(f"must be a mapping, got {type(d).__name__}", source=source, field=field or "(top level)")
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise UserError(f"unknown key(s) {', '.join(map(str, unknown))}; allowed: {', '.join(sorted(allowed))}",
                        source=source, field=field or "(top level)")
    return d


def joint_range(rng: Any, prismatic: bool, number: Callable[[Any, str, str], float], source: str,
                field: str) -> tuple[float, float]:
    """A joint's ``range`` ``[lo, hi]`` (``field`` is the joint's), each end read by ``number``."""
    if not isinstance(rng, (list, tuple)) or len(rng) != 2:
        raise UserError(f"must be [lo, hi], got {rng!r}", source=source, field=f"{field}.range")
    lo = number(rng[0], source, f"{field}.range[0]")
    hi = number(rng[1], source, f"{field}.range[1]")
    if not lo < hi:
        raise UserError(f"needs lo < hi, got [{lo}, {hi}]", source=source, field=f"{field}.range")
    if not prismatic and hi - lo > 2 * math.pi + 1e-9:
        raise UserError(f"a revolute joint's range can span at most 2*pi (one turn, {2 * math.pi:.6g} rad), got "
                        f"[{lo:.6g}, {hi:.6g}] (span {hi - lo:.6g} rad)", source=source, field=f"{field}.range")
    if prismatic and lo < 0:
        raise UserError(f"a prismatic extension cannot be negative, got lo = {lo}", source=source,
                        field=f"{field}.range")
    return lo, hi


def joint_type(d: dict, source: str, field: str) -> str:
    """A joint's ``type``: ``R`` or ``P`` (``field`` is the joint's)."""
    jt = d.get("type")
    if jt not in ("R", "P"):
        raise UserError(f"must be 'R' (revolute) or 'P' (prismatic), got {jt!r}", source=source, field=f"{field}.type")
    return jt


def hand_name(d: dict, source: str) -> str:
    """A hand file's ``name``: a non-empty string, by default the file's stem."""
    name = d.get("name", Path(source).stem if source else "hand")
    if not isinstance(name, str) or not name:
        raise UserError(f"must be a non-empty string, got {name!r}", source=source, field="name")
    return name


def flag(d: dict, key: str, default: bool, source: str, field: str) -> bool:
    """The boolean ``d[key]`` (``default`` when absent) of the mapping at ``field``."""
    v = d.get(key, default)
    if not isinstance(v, bool):
        raise UserError(f"must be true or false, got {v!r}", source=source, field=f"{field}.{key}")
    return v


def nonnegative(value: Any, number: Callable[[Any, str, str], float], source: str, field: str) -> float:
    """``number(value)``, refused when negative (a capsule radius)."""
    v = number(value, source, field)
    if v < 0:
        raise UserError(f"must be >= 0, got {v}", source=source, field=field)
    return v


def coupling_of(d: dict, radii: tuple, stiffness: tuple, spans: tuple, positive: Callable[[Any, str, str], float],
                source: str, field: str):
    """The :class:`~cagekit.kinematics.model.Coupling` of a checked ``coupling`` section whose pulley radii and
    stiffnesses are read: its ``tension`` (read by ``positive``), or the default for the joints' ``spans``
    (:func:`cagekit.kinematics.tendon.default_tension`)."""
    from cagekit.kinematics.model import Coupling
    from cagekit.kinematics.tendon import default_tension

    if "tension" in d:
        tension = positive(d["tension"], source, f"{field}.tension")
    else:
        tension = default_tension(radii, stiffness, spans)
    return Coupling(radii, stiffness, float(tension))
