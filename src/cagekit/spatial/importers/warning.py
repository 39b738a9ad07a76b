"""The import's warning: :class:`ModelImportWarning`, raised when a rule of :mod:`.tree` falls back to a default."""

from __future__ import annotations

import warnings

from cagekit.errors import CagekitWarning

__all__ = ["ModelImportWarning"]


class ModelImportWarning(CagekitWarning):
    """A rule of the import fell back to a default (the message says which)."""



def _warn(msg: str, source: str) -> None:
    warnings.warn(f"{source}: {msg}", ModelImportWarning, stacklevel=3)
