"""The engine's model registry and hooks: what a finger model binds to be solved by :mod:`cagekit.energy.engine`.

A model is a ``namedtuple`` class of arrays (the finger) with a scene tuple (the object);
:func:`register_model` binds the class to compiled (Numba) functions, and the hook stubs below
(:func:`pose_context`, :func:`config_free`, :func:`free_grid`, :func:`out_of_reach`, :func:`cell_gaps`,
:func:`gap_from`; contracts in :mod:`cagekit.energy.engine`) resolve to them per model class at compile
time (``numba.extending.overload``).  :func:`borrow` drops reference counting from arrays held for a call.
"""

from __future__ import annotations

import sys
from collections import namedtuple

from numba.core import cgutils, types
from numba.extending import intrinsic, overload

__all__ = ["register_model", "model_record", "registered_models", "check_registered", "pose_context", "config_free", "free_grid",
           "out_of_reach", "cell_gaps", "gap_from", "link_gaps", "register_link_gaps", "borrow"]

_IMPLS: dict[type, dict] = {}


def register_model(model_cls: type, *, pose_context, config_free, free_grid, out_of_reach, gap_grid,
                   gap_from, link_gaps=None) -> None:
    """Bind a model (its ``namedtuple`` class) to its compiled functions (see the module docstring);
    ``link_gaps``, needed only by the local solver (:mod:`cagekit.energy.local_sqp`), may be bound later
    (:func:`register_link_gaps`)."""
    _IMPLS[model_cls] = {"pose_context": pose_context, "config_free": config_free, "free_grid": free_grid,
                         "out_of_reach": out_of_reach, "gap_grid": gap_grid, "gap_from": gap_from,
                         "link_gaps": link_gaps}


def register_link_gaps(model_cls: type, link_gaps) -> None:
    """Bind a registered model's :func:`link_gaps` hook (its per-coordinate signed gaps)."""
    if model_cls not in _IMPLS:
        raise TypeError(f"no engine model registered for {model_cls.__name__}")
    _IMPLS[model_cls]["link_gaps"] = link_gaps


def model_record(name: str, fields: str, summary: str, attributes: str) -> type:
    """A model's record type: a ``namedtuple`` of its kernel arrays, ``types`` first, documented by ``summary``
    and the numpydoc ``attributes`` entries of the other fields (the ``types`` entry is common to every model)."""
    if fields.split()[0] != "types":
        raise ValueError("a model record starts with its joint types")
    # The class must live in the calling module (where it is bound to ``name``): Numba's on-disk cache pickles
    # the argument types by reference, and a class it cannot find again means a recompile in every process.
    cls = namedtuple(name, fields, module=sys._getframe(1).f_globals["__name__"])
    cls.__doc__ = (f"{summary}\n\nAttributes\n----------\ntypes : (n,) int64\n"
                   f"    Joint types, 0 = revolute, 1 = prismatic.\n{attributes}")
    return cls


def registered_models() -> tuple[type, ...]:
    """The model classes registered with :func:`register_model` (e.g. the planar and spatial chains),
    in registration order."""
    return tuple(_IMPLS)


def check_registered(model) -> None:
    """Raise TypeError unless ``model``'s class is registered (the Python fronts' check)."""
    if type(model) not in _IMPLS:
        raise TypeError(f"no engine model registered for {type(model).__name__}")


def _impl(model_type, name):
    cls = getattr(model_type, "instance_class", None)
    if cls not in _IMPLS:
        raise TypeError(f"no engine model registered for {model_type} (see cagekit.energy.engine.register_model)")
    return _IMPLS[cls][name]


# --- the four model hooks: Python stubs, resolved per model class at compile time ---------------------------
def pose_context(model, scene, pose_row):  # pragma: no cover - compiled only
    """Precomputes what the tests need for one object pose (cosines, a rotation matrix ...); returns ``ctx``."""
    raise NotImplementedError("compiled hook")


def config_free(alpha, model, scene, ctx):  # pragma: no cover - compiled only
    """True when no link of configuration ``alpha`` overlaps the object (touching allowed)."""
    raise NotImplementedError("compiled hook")


def free_grid(G, sizes, model, scene, ctx, free):  # pragma: no cover - compiled only
    """Fills ``free`` with the collision-free mask over the joint grid ``G`` (C order)."""
    raise NotImplementedError("compiled hook")


def out_of_reach(model, scene, ctx, G, sizes):  # pragma: no cover - compiled only
    """True only when no configuration in the joint ranges can touch the object (a cheap bound)."""
    raise NotImplementedError("compiled hook")


def cell_gaps(G, sizes, model, scene, ctx, gap):  # pragma: no cover - compiled only
    """Fills ``gap`` with a lower bound of each grid cell's smallest link gap (free iff gap >= -TOL_CONTACT)."""
    raise NotImplementedError("compiled hook")


def gap_from(alpha, j0, model, scene, ctx):  # pragma: no cover - compiled only
    """A lower bound of the gap of links j0..n-1 (those that move with joint j0) at ``alpha``."""
    raise NotImplementedError("compiled hook")


def link_gaps(alpha, model, scene, ctx, out):  # pragma: no cover - compiled only
    """Fills ``out`` (n,) with the signed gap of the links each coordinate of ``alpha`` places (the least of them;
    negative: overlap), exact where the gap is small; the local solver's constraints."""
    raise NotImplementedError("compiled hook")


@overload(link_gaps, inline="always")
def _ov_link_gaps(alpha, model, scene, ctx, out):
    impl = _impl(model, "link_gaps")
    if impl is None:
        raise TypeError(f"no link_gaps hook registered for {model} (see cagekit.energy.hooks.register_link_gaps)")
    return lambda alpha, model, scene, ctx, out: impl(alpha, model, scene, ctx, out)


@overload(gap_from, inline="always")
def _ov_gap_from(alpha, j0, model, scene, ctx):
    impl = _impl(model, "gap_from")
    return lambda alpha, j0, model, scene, ctx: impl(alpha, j0, model, scene, ctx)


@overload(cell_gaps, inline="always")
def _ov_cell_gaps(G, sizes, model, scene, ctx, gap):
    impl = _impl(model, "gap_grid")
    return lambda G, sizes, model, scene, ctx, gap: impl(G, sizes, model, scene, ctx, gap)


@overload(pose_context, inline="always")
def _ov_pose_context(model, scene, pose_row):
    impl = _impl(model, "pose_context")
    return lambda model, scene, pose_row: impl(model, scene, pose_row)


@overload(config_free, inline="always")
def _ov_config_free(alpha, model, scene, ctx):
    impl = _impl(model, "config_free")
    return lambda alpha, model, scene, ctx: impl(alpha, model, scene, ctx)


@overload(free_grid, inline="always")
def _ov_free_grid(G, sizes, model, scene, ctx, free):
    impl = _impl(model, "free_grid")
    return lambda G, sizes, model, scene, ctx, free: impl(G, sizes, model, scene, ctx, free)


@overload(out_of_reach, inline="always")
def _ov_out_of_reach(model, scene, ctx, G, sizes):
    impl = _impl(model, "out_of_reach")
    return lambda model, scene, ctx, G, sizes: impl(model, scene, ctx, G, sizes)


# --- borrowed arrays ----------------------------------------------------------------------------------------
def _strip(context, builder, ty, val):
    if isinstance(ty, types.Array):
        ary = context.make_array(ty)(context, builder, value=val)
        ary.meminfo = cgutils.get_null_value(ary.meminfo.type)
        ary.parent = cgutils.get_null_value(ary.parent.type)
        return ary._getvalue()
    if isinstance(ty, types.BaseTuple):
        out = val
        for i, t in enumerate(ty.types):
            out = builder.insert_value(out, _strip(context, builder, t, builder.extract_value(val, i)), i)
        return out
    return val


@intrinsic
def borrow(typingctx, obj):
    """The same arrays (or tuple of arrays, nested) without their reference-count handles.

    Numba reference-counts every array it extracts from a tuple or passes on, with an atomic update
    per array per call; the hot loop (one collision test per bisection step) spent about half its time
    there.  The engine's kernels hold the caller's arrays for the whole call, so inside them the arrays
    can be used borrowed: same data, shape and strides, with a null meminfo (reference counting a null
    meminfo is a no-op).  Never return a borrowed array to Python or keep it beyond the call.
    """
    def codegen(context, builder, sig, args):
        return _strip(context, builder, sig.args[0], args[0])

    return obj(obj), codegen
