"""Writing an exported MuJoCo model and its compile check, shared by the planar and spatial ``cagekit export
mjcf``."""

from __future__ import annotations

import json
from typing import Callable

from cagekit.errors import UserError


def write_model(xml: str, out, as_json: bool, describe: Callable[[], str], rejected_is_bug: bool = False) -> int:
    """Write ``xml`` to ``out``, compile it when MuJoCo is installed (:func:`mujoco_summary`) and print the
    summary as JSON, or the line ``wrote OUT: <describe()>; <compilation>``; returns the exit code 0.

    ``rejected_is_bug``: a model MuJoCo rejects raises RuntimeError (a bug in the writer) instead of MuJoCo's
    ValueError.
    """
    try:
        with open(out, "w") as fh:
            fh.write(xml)
    except OSError as exc:
        raise UserError(f"cannot write the model: {exc.strerror or exc}", source=str(out)) from None
    try:
        summary = mujoco_summary(xml, out)
    except ValueError as exc:
        if not rejected_is_bug:
            raise
        raise RuntimeError(f"MuJoCo rejected the exported model: {exc}") from exc
    if as_json:
        print(json.dumps(summary))
    else:
        print(f"wrote {out}: {describe()}; {compiled_note(summary)}")
    return 0


def mujoco_summary(xml: str, out) -> dict:
    """``{out, compiled}`` of a written model, and its ``bodies``, ``joints``, ``actuators`` and ``geoms`` when
    MuJoCo is installed to compile it (its ValueError, a rejected model, propagates)."""
    summary = {"out": str(out), "compiled": False}
    try:
        import mujoco
    except ImportError:
        mujoco = None
    if mujoco is not None:
        model = mujoco.MjModel.from_xml_string(xml)
        summary.update({"compiled": True, "bodies": int(model.nbody), "joints": int(model.njnt),
                        "actuators": int(model.nu), "geoms": int(model.ngeom)})
    return summary


def compiled_note(summary: dict) -> str:
    """What the text output says of the compilation in :func:`mujoco_summary`'s ``summary``."""
    return (f"{summary['bodies']} bodies, {summary['joints']} joints, {summary['actuators']} actuators "
            "(compiled with MuJoCo)") if summary["compiled"] else "not compiled: MuJoCo is not installed"
