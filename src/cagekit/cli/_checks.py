"""Checks the commands run before their work: output paths, input archives, memory estimates.

Each raises :class:`cagekit.errors.UserError` naming the option or file, so that a bad value fails at
once (exit 2) instead of after a long computation or with a library's traceback.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

from cagekit.cli._args import check_output_path
from cagekit.errors import UserError

__all__ = ["available_memory_bytes", "estimate_field_bytes", "check_field_memory", "memory_error", "check_out",
           "check_npz", "library_finger_sizes", "estimate_library_bytes", "check_library_memory"]


def available_memory_bytes() -> int | None:
    """Memory the machine can give this process now (bytes), or None when unknown
    (:func:`cagekit.metrics.memory.available_bytes`: ``MemAvailable``, the cgroup limit when there is one)."""
    from cagekit.metrics.memory import available_bytes

    return available_bytes()


def _gib(n: float) -> str:
    return f"{n / 2 ** 30:.3g} GiB" if n >= 2 ** 27 else f"{n / 2 ** 20:.3g} MiB"


def estimate_field_bytes(hand, shape, nx: int, ny: int, nbeta: int, per_joint: int, *, metric: bool = False,
                         copies: int = 1, extra_inputs: int = 0) -> int:
    """Bytes of the main arrays of an energy field (and, ``metric=True``, of its caging scores).

    Computed from the sizes alone, before anything is allocated: P = nx * ny * (nbeta, or 1 for a
    non-rotational object) poses; for each finger S = per_joint ** (its actuators) + ``extra_inputs``
    set points, each with an energy (S, P) and a displaced configuration (S, P, joints), float64;
    ``metric`` adds the finger's gradient vectors (S, P, 3) and link points (S, P, joints + 1, 2);
    ``copies`` counts whole extra copies (the row-by-row field of ``cagekit field`` is concatenated
    at the end).  The set-point grid itself is built as a list of tuples (about 64 + 32 * n bytes
    a row).  It is a lower bound of the peak (the engine's per-pose work arrays come on top).
    """
    nb = nbeta if (shape.rotational and nbeta > 1) else 1
    P = int(nx) * int(ny) * int(nb)
    total = P * 3 * 8 * 2  # the pose grid (nx, ny, nb, 3) and its flat copy
    for f in hand.fingers:
        S = int(per_joint) ** int(f.n_actuators) + int(extra_inputs)
        n = int(f.n_joints)
        cols = 1 + n + ((3 + 2 * (n + 1)) if metric else 0)
        total += S * P * cols * 8 * max(1, int(copies)) + S * (64 + 32 * int(f.n_actuators))
    return total


def check_field_memory(hand, shape, nx: int, ny: int, nbeta: int, per_joint: int, *, metric: bool = False,
                       copies: int = 1, extra_inputs: int = 0,
                       options: str = "--nx, --ny, --nbeta and --per-joint") -> int:
    """UserError naming ``options`` and the estimate when :func:`estimate_field_bytes` exceeds the
    machine's available memory (:func:`available_memory_bytes`); returns the estimate in bytes."""
    need = estimate_field_bytes(hand, shape, nx, ny, nbeta, per_joint, metric=metric, copies=copies,
                                extra_inputs=extra_inputs)
    avail = available_memory_bytes()
    if avail is not None and need > avail:
        nb = nbeta if (shape.rotational and nbeta > 1) else 1
        inputs = " x ".join(str(int(per_joint) ** f.n_actuators + extra_inputs) for f in hand.fingers)
        raise UserError(f"this grid needs about {_gib(need)} of memory ({nx} x {ny} x {nb} poses, {inputs} set "
                        f"points per finger), more than the {_gib(avail)} available: choose smaller values",
                        source=options)
    return need


def library_finger_sizes(hand, n: int, family: str) -> list[int]:
    """Set points per finger of a planning library's input family (``cagekit.planning.library.input_family``),
    counted without building them: ``n`` per finger (``fingers``) or ``n ** actuators`` (``joints``)."""
    return [int(n) if family == "fingers" else int(n) ** int(f.n_actuators) for f in hand.fingers]


def estimate_library_bytes(hand, nx: int, ny: int, n: int, family: str = "fingers") -> int:
    """Bytes of the main arrays of a planning library (``cagekit plan library``), from the sizes alone.

    P = nx * ny positions (one orientation), S_k set points of finger k (:func:`library_finger_sizes`),
    N = prod S_k hand inputs.  Per finger: energies, displaced configurations and gradients, (S_k, P,
    1 + joints + 3) float64, twice (the row-by-row field is concatenated at the end); the input index
    (N, fingers) int64; the hand's gradient maps that the graph is built from, (N, P, 3) float64 with
    one temporary of the same size for the sum over fingers; and the graph's per-(node, map) targets,
    (N, P) int64.  A lower bound of the peak.
    """
    P = int(nx) * int(ny)
    sizes = library_finger_sizes(hand, n, family)
    N = 1
    for S in sizes:
        N *= S
    total = P * 3 * 8 * 2
    for f, S in zip(hand.fingers, sizes):
        total += S * P * (1 + int(f.n_joints) + 3) * 8 * 2
    total += N * len(sizes) * 8 + N * P * 3 * 8 * 2 + N * P * 8
    return total


def check_library_memory(hand, nx: int, ny: int, n: int, family: str = "fingers",
                         options: str = "--inputs and --grid") -> int:
    """UserError naming ``options`` when :func:`estimate_library_bytes` exceeds the available memory;
    returns the estimate in bytes."""
    need = estimate_library_bytes(hand, nx, ny, n, family)
    avail = available_memory_bytes()
    if avail is not None and need > avail:
        sizes = library_finger_sizes(hand, n, family)
        N = 1
        for S in sizes:
            N *= S
        raise UserError(f"this library needs about {_gib(need)} of memory ({nx} x {ny} positions, "
                        f"{' x '.join(map(str, sizes))} = {N:.3g} hand inputs), more than the {_gib(avail)} "
                        "available: choose smaller values", source=options)
    return need


def memory_error(exc: BaseException, options: str = "--nx, --ny, --nbeta and --per-joint"):
    """The UserError for a MemoryError raised during a computation (the fallback of :func:`check_field_memory`)."""
    return UserError(f"out of memory during the computation ({exc or 'MemoryError'}): choose smaller values",
                     source=options)


def check_out(path, option: str = "--out", what: str = "file") -> None:
    """:func:`cagekit.cli._args.check_output_path` with the message ``cannot write the WHAT: ...``
    (the same words as a write that fails later), checked before any work."""
    try:
        check_output_path(path, option)
    except UserError as exc:
        raise UserError(f"cannot write the {what}: {exc.detail}", source=exc.source, field=exc.field) from None


def check_npz(path, what: str = "field", writer: str = "cagekit field", *, key: str = "meta_json") -> None:
    """UserError unless ``path`` is an existing .npz archive holding ``key`` (as written by ``writer``).

    Catches a text or other file given where a cagekit .npz is expected, before numpy's own advice
    (``allow_pickle=...``) would be shown.
    """
    p = Path(path)
    if not p.is_file():
        raise UserError(f"{what} file not found (write one with '{writer}')", source=str(path))
    hint = f"not a cagekit {what} file (an .npz written by '{writer}')"
    try:
        with zipfile.ZipFile(p) as z:
            names = set(z.namelist())
    except (zipfile.BadZipFile, OSError):
        raise UserError(hint, source=str(path)) from None
    if f"{key}.npy" not in names:
        raise UserError(f"{hint}; this .npz has no '{key}' entry", source=str(path))
