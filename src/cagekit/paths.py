"""Output-path checks shared by the library's writers (sweep stores) and the commands."""

from __future__ import annotations

from pathlib import Path

from cagekit.errors import UserError

__all__ = ["check_output_path"]


def check_output_path(path, option: str = "--out", *, directory: bool = False) -> None:
    """UserError (naming ``option``) unless ``path`` can be created: its parent folder must exist.

    Checked before any work, so that a typo in ``--out`` fails at once instead of after a long
    computation.  ``directory=True``: ``path`` is an output folder, created later if missing (its parent
    must exist).
    """
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise UserError(f"the folder {str(parent)!r} does not exist (create it first, or choose another path)",
                        source=option)
    if not directory and p.is_dir():
        raise UserError(f"{str(p)!r} is a folder; give a file path", source=option)
    if directory and p.exists() and not p.is_dir():
        raise UserError(f"{str(p)!r} exists and is not a folder", source=option)
