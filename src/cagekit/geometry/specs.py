"""Object spec strings (``KIND:NAME=VALUE,...``), shared by planar shapes and spatial solids.

:func:`cagekit.geometry.shapes.parse_object` (``circle:radius=0.15``) and
:func:`cagekit.spatial.objects.parse_solid` (``cube:side=0.3``) read their specs here; each error is a
:class:`~cagekit.errors.UserError` naming what is allowed.
"""

from __future__ import annotations

import math
import re

from cagekit.errors import UserError

__all__ = ["fmt_number", "positive", "split_spec", "spec_params"]


def fmt_number(v: float) -> str:
    """A spec's number: 12 significant digits (the canonical spec identifies the object)."""
    return f"{v:.12g}"


def positive(name: str, value, source: str | None, *, bools: bool = True) -> float:
    """``value`` as a float, refused unless a positive finite number (``bools``: True and False count as 1, 0)."""
    if (not bools and isinstance(value, bool)) or not (
            isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise UserError(f"must be a positive finite number, got {value!r}", source=source, field=name)
    return float(value)


def split_spec(text: str):
    """``(kind, rest)`` of ``KIND:REST`` (kind as written), or None."""
    m = re.fullmatch(r"([A-Za-z]+)\s*:\s*(.*)", text)
    return None if m is None else (m.group(1), m.group(2))


def spec_params(text: str, kind: str, rest: str, names, source: str, *, unknown_field: bool = True,
                finite: bool = True) -> dict[str, float]:
    """The parameters ``NAME=VALUE,...`` of ``rest`` (from the spec ``text`` of a ``kind``), each of ``names`` once.

    ``unknown_field``: an unknown parameter's error names it as the field; ``finite``: NaN and inf are refused
    here (else by the constructor).
    """
    params: dict[str, float] = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        if "=" not in item:
            raise UserError(f"expected NAME=VALUE in {text!r}, got {item!r}", source=source)
        k, v = (s.strip() for s in item.split("=", 1))
        if k not in names:
            raise UserError(f"{kind} takes {', '.join(names)}; got unknown parameter {k!r}", source=source,
                            field=k if unknown_field else None)
        if k in params:
            raise UserError(f"parameter {k!r} is given twice in {text!r}; give each of {', '.join(names)} once",
                            source=source, field=k)
        try:
            params[k] = float(v)
        except ValueError:
            raise UserError(f"must be a number, got {v!r}", source=source, field=k) from None
        if finite and not math.isfinite(params[k]):
            raise UserError(f"must be a finite number (no NaN or inf), got {v!r}", source=source, field=k)
    missing = [n for n in names if n not in params]
    if missing:
        raise UserError(f"{kind} needs {', '.join(names)}; missing {', '.join(missing)}", source=source)
    return params
