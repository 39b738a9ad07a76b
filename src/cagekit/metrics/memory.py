"""Peak memory of a metric run, estimated from its sizes before anything is allocated, and the memory the
machine can give it: a run that would not fit refuses up front instead of being killed part way.

**What a planar run holds** (:func:`cagekit.metrics.scores.hand_scores`, the sweep's ``score_hand``), with
S_k the set points of finger k (n_k joints), N = S_1 S_2 the hand inputs (every pair), P the grid poses of
one object, d = 2 or 3 the gradient dimension and T the compiled kernels' threads, all float64 (8 bytes):

* while the field is computed (:func:`cagekit.energy.field.compute_field`): the input index built as one
  (N,) array per finger then an (N, 2) array, 32 N bytes at its peak (16 N kept); per finger the energies and
  displaced configurations, S_k P (1 + n_k), twice while the engine's result is copied into the full grid
  (``palm_poses=False``) or while a mirror finger's arrays are re-indexed; the engine's per-pose work
  arrays, 25 bytes per joint-grid cell per thread;
* while it is scored (:func:`cagekit.metrics.scores.field_scores`): the field, its gradients S_k P 3 (kept
  by the field), with seven (S_k, P) temporaries while a finger's gradient is formed; the mirror check's
  (S, P) copy and temporaries and the pair count of the product check (17 N); and the per-chunk work of
  :func:`pose_chunk` (at most :data:`CHUNK_BYTES` of per-finger vectors and points, plus the compiled
  kernels' cage-scaled sets, (N + 1) d per pose up to the same bound, and 25 bytes per pair per thread of
  pair index and cage strengths).

Measured against the peak resident memory of such runs (above the process's own), the estimate is within
tens of percent and above it (``tests/metrics/test_memory.py``, the numbers in its module docstring).
Before 2026-12 the caging radius copied the per-finger vectors and points of every valid pose at once;
they are now formed a chunk of poses at a time (:func:`pose_chunk`, bit-identical radii).

What still grows with the full product of inputs: the field's input index (32 N bytes while it is built,
16 N kept; 113 N before 2026-12-20, when it was built as a list of tuples) and, per pose, the caging radius's pair points ((N + 1) d floats) and per-thread pair
strengths: a three-joint finger at 25 set points per joint (N = 2.4e8) needs 7.8 GB for the index
alone, and more for the caging radius's pair points.  :func:`check_memory` refuses such a run with one line saying what it needs, what is available
and which option to lower.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from cagekit.errors import UserError

__all__ = ["CHUNK_BYTES", "WORKER_BASELINE_BYTES", "FingerSize", "available_bytes", "format_bytes", "pose_chunk",
           "planar_run_bytes", "planar_hand_bytes", "spatial_run_bytes", "check_memory", "kernel_threads"]

#: Bound on each working buffer of the caging radius (shared with :mod:`cagekit.metrics.radii`).
CHUNK_BYTES = 32 * 2**20

#: Resident memory of a fresh worker process once cagekit is imported and its compiled kernels loaded
#: (measured: 196 MB on Linux, Python 3.11; rounded up).  A sweep's local workers each add it.
WORKER_BASELINE_BYTES = 256 * 2**20

#: Bytes per joint-grid cell of the engine's per-pose work arrays (gap, component, best, argument).
_ENGINE_CELL_BYTES = 25
#: Bytes per evaluated pair of the caging kernel's per-pose work (pair index 16, strength 8, flag 1).
_PAIR_BYTES = 25
#: Bytes per hand input while the field's index is built (one int64 array per finger, then the (N, 2) array):
#: 32.0 measured with tracemalloc for S = 343 and 2197.
_INDEX_BUILD_BYTES = 32
#: Bytes per hand input of the product check (mixed-radix code, counts, flags).
_PRODUCT_CHECK_BYTES = 17
#: (S, P) float temporaries of one gradient component (neighbours, three differences, selections).
_GRADIENT_TEMPS = 7
#: (S, P) float arrays of the mirror check (the partner copy and the comparison's temporaries).
_MIRROR_TEMPS = 5
#: qhull's work on one pose's 6-D sets (hull vertices of each summand, the inner hull): a base and bytes per
#: row of the largest summand (8.3 MB measured above the field for model_b's 3,125-row coupled sum).
_HULL_BASE = 4 * 2**20
_HULL_ROW_BYTES = 2048
#: The allocator's share on top of the live arrays: freed blocks below glibc's (dynamic, up to 32 MiB) mmap
#: threshold stay in the heap, so the resident peak exceeds the live peak (by 5-10% measured, tracemalloc's
#: peak against the resident one).
_ALLOCATOR = 1.1


@dataclass(frozen=True)
class FingerSize:
    """One finger of a run: ``S`` set points, ``joints`` joints, ``cells`` joint-grid cells of the engine
    (its uniform grid with the set points' values inserted) and ``actuators`` inputs per set point."""

    S: int
    joints: int
    cells: int = 0
    actuators: int = 1


def format_bytes(n: float) -> str:
    """``n`` bytes as ``'1.5 GiB'`` (from 128 MiB up) or ``'96 MiB'``."""
    return f"{n / 2 ** 30:.3g} GiB" if n >= 2 ** 27 else f"{n / 2 ** 20:.3g} MiB"


def _read_int(path: str) -> int | None:
    try:
        with open(path) as fh:
            text = fh.read().strip()
    except OSError:
        return None
    if not text or text == "max":
        return None
    try:
        return int(text.split()[0])
    except ValueError:
        return None


def _cgroup_room() -> int | None:
    """Memory left under this process's cgroup limit (v2 ``memory.max`` - ``memory.current``, v1
    ``memory.limit_in_bytes`` - ``memory.usage_in_bytes``), or None without a limit."""
    try:
        with open("/proc/self/cgroup") as fh:
            lines = fh.read().splitlines()
    except OSError:
        return None
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, path = parts
        if controllers == "":  # v2
            base = "/sys/fs/cgroup" + path.rstrip("/")
            limit, used = _read_int(base + "/memory.max"), _read_int(base + "/memory.current")
        elif "memory" in controllers.split(","):  # v1
            base = "/sys/fs/cgroup/memory" + path.rstrip("/")
            limit, used = _read_int(base + "/memory.limit_in_bytes"), _read_int(base + "/memory.usage_in_bytes")
        else:
            continue
        if limit is not None and limit < 2 ** 60:  # v1 reports "no limit" as a huge number
            return max(0, limit - (used or 0))
    return None


def available_bytes() -> int | None:
    """Memory the machine can give this process now (bytes), or None when unknown.

    ``MemAvailable`` of ``/proc/meminfo`` (free memory plus reclaimable caches) where it exists, else
    ``SC_AVPHYS_PAGES`` (free pages) or ``SC_PHYS_PAGES`` (all of it), and no more than the room left under
    this process's cgroup limit when it has one.
    """
    avail = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        avail = None
    if avail is None:
        for name in ("SC_AVPHYS_PAGES", "SC_PHYS_PAGES"):
            try:
                avail = int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf(name))
                break
            except (ValueError, OSError, AttributeError):
                continue
    room = _cgroup_room()
    if room is not None:
        avail = room if avail is None else min(avail, room)
    return avail


def kernel_threads() -> int:
    """Threads of the compiled (Numba) kernels in this process."""
    try:
        import numba

        return max(1, int(numba.get_num_threads()))
    except (ImportError, RuntimeError):
        return os.cpu_count() or 1


def _pose_bytes(fingers, d: int) -> int:
    """Bytes per pose of a chunk's per-finger work in :func:`cagekit.metrics.scores.field_scores`: the
    vectors (selected, then NaN-cleaned, then the live poses' copy: 3 d), the displaced configurations
    (n) and joint points (2 (n + 1)) of each finger, and the plain radius's padded sets and their
    cleaned copy (2 x 2 S_max d)."""
    smax = max(f.S for f in fingers)
    per = sum(f.S * (3 * d + f.joints + 2 * (f.joints + 1)) for f in fingers)
    return 8 * (per + 2 * len(fingers) * smax * d)


def pose_chunk(fingers, d: int, poses: int) -> int:
    """Poses per chunk of :func:`cagekit.metrics.scores.field_scores`: as many as keep the per-finger work
    (:func:`_pose_bytes`) within :data:`CHUNK_BYTES`, at least one, at most ``poses``."""
    return int(max(1, min(max(poses, 1), CHUNK_BYTES // max(1, _pose_bytes(fingers, d)))))


def _cage_work(N: int, d: int, chunk: int, threads: int) -> int:
    """The caging radius's buffers for a chunk of poses: the cage-scaled sets ((N + 1) d per pose, a
    sub-chunk within CHUNK_BYTES) and each thread's pair index and strengths."""
    per_pose = (N + 1) * d * 8
    sub = max(1, min(chunk, CHUNK_BYTES // per_pose))
    return sub * per_pose + min(threads, sub) * _PAIR_BYTES * N


def planar_run_bytes(fingers, objects, *, threads: int = 1, mirrored: bool = False, palm_poses: bool = True,
                     hold_previous: bool = False) -> int:
    """Peak bytes above the process's own of scoring one two-finger hand over ``objects`` (module docstring).

    Parameters
    ----------
    fingers : sequence of FingerSize
    objects : sequence of (P, d)
        Per object, the grid's pose count and the gradient dimension.
    threads : int
        Threads of the compiled kernels.
    mirrored : bool
        The second finger mirrors the first (its field is re-indexed from the first's; the mirror check runs).
    palm_poses : bool
        False: the engine solves the palm-free poses only and its result is copied into the full grid.
    hold_previous : bool
        The caller keeps an object's field (with its gradients) while the next one is computed.
    """
    N = math.prod(int(f.S) for f in fingers)
    index = 16 * N
    setpoints = sum(f.S * (48 + 8 * f.actuators) for f in fingers)
    peak = 0
    held = 0
    for P, d in objects:
        P, d = int(P), int(d)
        arrays = [8 * f.S * P * (1 + f.joints) for f in fingers]
        engine = max(threads * (_ENGINE_CELL_BYTES * f.cells + 24 * f.S * f.joints) for f in fingers)
        # The field: the index built first, then finger after finger.
        build = held + setpoints + _INDEX_BUILD_BYTES * N
        done = held + index
        for k, a in enumerate(fingers):
            twin = mirrored and k > 0
            extra = arrays[k] if (twin or not palm_poses) else 0
            build = max(build, done + arrays[k] + extra + (0 if twin else engine))
            done += arrays[k]
        field = done - held
        grads = [8 * f.S * P * 3 for f in fingers]
        sp = [8 * f.S * P for f in fingers]
        # Scoring: masks, the mirror and product checks, the gradients, then the chunks of poses.
        score = field + max(max(sp) + max(f.S * P for f in fingers),
                            _PRODUCT_CHECK_BYTES * N, _MIRROR_TEMPS * max(sp) if mirrored else 0)
        acc = field
        for g, s in zip(grads, sp):
            score = max(score, acc + g + _GRADIENT_TEMPS * s)
            acc += g
        chunk = pose_chunk(fingers, d, P)
        work = chunk * _pose_bytes(fingers, d) + _cage_work(N, d, chunk, threads)
        score = max(score, acc + work + 3 * 8 * P)
        peak = max(peak, build, score)
        held = acc if hold_previous else 0
    return int(_ALLOCATOR * peak)


def planar_hand_bytes(hand, shapes, grids, per_joint, *, sizes=None, threads: int | None = None,
                      palm_poses: bool = True, hold_previous: bool = False) -> int:
    """:func:`planar_run_bytes` of ``hand`` (two fingers) at ``per_joint`` set points per joint over the
    objects ``shapes`` on ``grids`` (one per object: a :class:`~cagekit.energy.grids.PoseGrid`, or its
    (nx, ny, nb) shape); ``sizes`` the engine's joint grids per finger (default: the engine's own)."""
    from cagekit.energy.planar import default_sizes

    fingers = []
    for k, f in enumerate(hand.fingers):
        sz = default_sizes(f) if sizes is None or sizes[k] is None else tuple(sizes[k])
        ins = min(int(per_joint), 16)
        cells = math.prod(int(s) + ins for s in sz)
        fingers.append(FingerSize(int(per_joint) ** int(f.n_actuators), int(f.n_joints), cells, int(f.n_actuators)))
    objects = []
    for s, g in zip(shapes, grids):
        shape = g.shape if hasattr(g, "shape") else tuple(g)
        nb = int(shape[2])
        objects.append((int(shape[0]) * int(shape[1]) * nb, 3 if (s.rotational and nb > 1) else 2))
    mirrored = len(hand.fingers) == 2 and hand.fingers[1] == hand.fingers[0].mirrored()
    return planar_run_bytes(fingers, objects, threads=kernel_threads() if threads is None else threads,
                            mirrored=mirrored, palm_poses=palm_poses, hold_previous=hold_previous)


def spatial_run_bytes(fingers, poses: int, *, threads: int = 1, coupled: int = 0) -> int:
    """Peak bytes above the process's own of one spatial hand's M_avg (:func:`cagekit.spatial.metric.hand_m_avg`).

    ``fingers`` (FingerSize per finger: inputs S, joints, joint-grid cells), ``poses`` P workspace poses
    (each with a 13-point stencil), ``coupled`` the rows of the largest explicit coupled-group sum per pose.
    Per finger the engine returns energies (S, 13 P) and displaced configurations (S, 13 P, n) (the
    previous finger's displaced array is still referenced while the next is computed); the field's masks
    take (S, 13 P) flags and (S, P) floats; the gradients (S, P, 6) are kept, with six (S, P) temporaries
    while one is formed; per pose, the coupled sums and qhull's work on the summands (a base and about
    2 kB per row of the largest summand).  The previous object's field is released before the next is
    computed.
    """
    P13 = 13 * int(poses)
    stencil = 2 * P13 * 6 * 8
    peak = 0
    done = stencil
    prev_disp = 0
    for f in fingers:
        e = 8 * f.S * P13
        disp = 8 * f.S * P13 * f.joints
        engine = threads * (_ENGINE_CELL_BYTES * f.cells + 24 * f.S * f.joints)
        peak = max(peak, done + prev_disp + e + disp + engine)
        done += e
        prev_disp = disp
    field = done
    masks = max(f.S * P13 + 9 * f.S * poses for f in fingers)
    peak = max(peak, field + masks)
    acc = field
    for f in fingers:
        g = 8 * f.S * poses * 6
        peak = max(peak, acc + g + 6 * 8 * f.S * poses)
        acc += g
    per_pose = 4 * 8 * 6 * (int(coupled) + sum(f.S for f in fingers))
    hull = _HULL_BASE + _HULL_ROW_BYTES * max([int(coupled)] + [f.S for f in fingers])
    peak = max(peak, acc + per_pose + hull + 8 * 8 * poses)
    return int(_ALLOCATOR * peak)


def check_memory(need: int, *, what: str, lower: str, source: str | None = None,
                 available: int | None = None) -> int:
    """UserError, before any work, when ``need`` bytes exceed :func:`available_bytes` (or ``available``):
    one line saying what ``what`` needs, what is available and what to ``lower`` (``source``: the option
    or file it names first).  Returns ``need``."""
    avail = available_bytes() if available is None else available
    if avail is not None and need > avail:
        raise UserError(f"{what} needs about {format_bytes(need)} of memory, more than the {format_bytes(avail)} "
                        f"available: lower {lower}", source=source)
    return need
