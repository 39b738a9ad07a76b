"""The compile check of a written MuJoCo model, shared by the planar and spatial ``cagekit export mjcf``."""

from __future__ import annotations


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
