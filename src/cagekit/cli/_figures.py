"""Figure output shared by the ``plot`` commands and ``report``: the ``--dpi`` bound and saving.

A figure of W x H inches at D dots per inch is rasterised into a (W D) x (H D)-pixel buffer before it
is written (4 bytes a pixel), so a huge ``--dpi`` asks for tens of gigabytes and ends in a
``MemoryError`` (or Agg's own 2^16-pixels-a-side limit).  :func:`check_dpi` estimates the pixels from
the figure size and the resolution *before* anything is computed or drawn and refuses (a
:class:`~cagekit.errors.UserError`: one line, exit 2) above :data:`MAX_PIXELS` or :data:`MAX_SIDE`,
saying which resolutions that figure allows.  :func:`save_figure` checks again with the figure's
actual size (some figures grow with their data) and writes it.
"""

from __future__ import annotations

import math

from cagekit.errors import UserError

__all__ = ["MIN_DPI", "MAX_PIXELS", "MAX_SIDE", "check_dpi", "max_dpi", "save_figure"]

#: The lowest resolution accepted (below it text is unreadable).
MIN_DPI = 10
#: The largest image, in pixels (100 megapixels: a 400 MB RGBA buffer while it is drawn).
MAX_PIXELS = 100_000_000
#: The longest side in pixels (matplotlib's Agg renderer refuses 2^16 and more).
MAX_SIDE = 65_535


def max_dpi(figsize) -> int:
    """The largest resolution :func:`check_dpi` accepts for a figure of ``figsize`` (width, height) inches."""
    w, h = (float(v) for v in figsize)
    return int(min(math.sqrt(MAX_PIXELS / (w * h)), MAX_SIDE / max(w, h)))


def check_dpi(dpi, figsize, option: str = "--dpi") -> int:
    """``dpi`` unless it is below :data:`MIN_DPI` or makes a figure of ``figsize`` inches larger than
    :data:`MAX_PIXELS` pixels or :data:`MAX_SIDE` pixels a side (UserError naming ``option``)."""
    if not (isinstance(dpi, (int, float)) and math.isfinite(dpi)) or dpi < MIN_DPI:
        raise UserError(f"must be at least {MIN_DPI}, got {dpi}", source=option)
    w, h = (float(v) for v in figsize)
    pw, ph = round(w * dpi), round(h * dpi)
    if pw * ph > MAX_PIXELS or max(pw, ph) > MAX_SIDE:
        raise UserError(f"{dpi:g} dpi would draw this {w:.3g} x {h:.3g}-inch figure as {pw} x {ph} pixels "
                        f"({pw * ph / 1e6:.4g} megapixels, {4 * pw * ph / 1e9:.3g} GB to draw); allowed: "
                        f"{MIN_DPI} to {max_dpi((w, h))} dpi for it (at most {MAX_PIXELS // 1_000_000} megapixels "
                        f"and {MAX_SIDE} pixels a side)", source=option)
    return int(dpi) if float(dpi).is_integer() else dpi


def save_figure(fig, path, dpi=None, option: str = "--dpi", **kw) -> str:
    """Write ``fig`` to ``path`` at ``dpi`` (default the figure's own) after :func:`check_dpi` with its
    actual size; an unwritable path is a UserError naming it.  Extra keywords go to ``savefig``
    (default ``bbox_inches="tight", pad_inches=0.12``).  Returns ``path`` as a string."""
    dpi = fig.dpi if dpi is None else dpi
    check_dpi(dpi, fig.get_size_inches(), option)
    kw.setdefault("bbox_inches", "tight")
    kw.setdefault("pad_inches", 0.12)
    try:
        fig.savefig(path, dpi=dpi, **kw)
    except OSError as exc:
        raise UserError(f"cannot write the figure: {exc.strerror or exc}", source=str(path)) from None
    return str(path)
