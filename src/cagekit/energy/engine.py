"""The fast energy engine, independent of the kinematic model: one algorithm for planar and spatial fingers.

For one finger (a serial chain with ``n`` actuated coordinates, energy weights ``w`` and hard stops
``lo <= alpha <= hi``) and one object pose, the program of the documentation (The model, The energy forward model) is solved for *every* set
point of a batch at once:

1. **gap grid**: a lower bound of the smallest link gap of every cell of a Cartesian joint grid,
   written level by level so that link j is evaluated once per prefix (joints 0..j), not per cell;
2. **reachability by closing** (one pass in C order): a free cell is admissible when a predecessor
   one step back along any non-empty set of axes is, and the move between them is certified
   collision-free (see below).  Such paths stay in the box [lo, cell], so one pass serves every
   set point (a joint is never driven past its set point);
3. **prefix maximum** of ``w . alpha`` over the admissible cells along each joint axis: the grid
   optimum below every set point at once, since U*(theta) = w . theta - max {w . alpha : alpha
   admissible, alpha <= theta};
4. **contact refinement**: each joint in turn (distal first, two sweeps) is pushed toward its set
   point until first contact, then trade moves (back one joint off a grid step, push another,
   push the first back; kept when w . alpha grows) slide the result along the contact.

**Certified moves.**  Every straight joint-space move (a grid edge, a push) is proven collision-
free by gap bounds: links move at most ``lever . |delta alpha|`` along it, so a move whose end gaps
add up to that bound cannot collide; otherwise it is halved (the push searches the left half
first) down to a fixed depth, where a piece is taken on its end samples, and the first contact is
then found by bisection.  Far from the object one or two gap evaluations certify a whole move, and
a thin sliver of the object is not skipped unless it is thinner than the link motion over a
finest piece (CERT_DEPTH, EDGE_DEPTH).

Only a few things depend on the model (planar chain against a planar shape, DH chain against a
solid, ...).  A model is a ``namedtuple`` class of arrays (the finger) and a scene tuple (the
object); :func:`register_model` binds the class to compiled (Numba) functions:

``pose_context(model, scene, pose_row) -> ctx``
    Precomputes whatever the tests need for one object pose (cosines, a rotation matrix ...).
``config_free(alpha, model, scene, ctx) -> bool``
    No link of configuration ``alpha`` overlaps the object (touching allowed).
``gap_grid(G, sizes, model, scene, ctx, gap)``
    A lower bound of each grid cell's smallest link gap (C order; free iff gap >= -TOL_CONTACT).
``gap_from(alpha, j0, model, scene, ctx) -> float``
    A lower bound of the gap of links j0..n-1 (those that move with joint j0).
``free_grid(G, sizes, model, scene, ctx, free)``
    The collision-free mask over the joint grid (used by the tendon-finger engine).
``out_of_reach(model, scene, ctx, G, sizes) -> bool``
    True only when no configuration in the joint ranges can touch the object (a cheap bound); every
    set point is then reached freely.

The compiled kernels dispatch on the model's namedtuple class at compile time (``numba.extending.
overload``), so each model gets its own specialised machine code, the kernels are cached on disk,
and nothing is copied per model.  Note Numba's cache does not see edits to the model functions in
*other* files: after changing a model kernel, clear ``__pycache__`` (``find src -name '*.nb[ic]'
-delete``).

Per pose the cost is about prod(sizes) link gaps for the grid, a few more per grid edge near the
object, and O(S * n^2) pushes for the refinement of S set points; poses run in parallel (``prange``).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic, overload

from cagekit.constants import TOL_CONTACT

__all__ = ["register_model", "registered_models", "solve_batch", "joint_grid", "grid_index"]

#: Refinement pushes reach this many grid steps past the grid optimum: the conservative
#: reachability pass can stop a cell or two short of a contact, and the push recovers it exactly.
PUSH_STEPS = 3.0
#: Straight joint-space moves (pushes, moves between neighbouring grid cells) are certified
#: collision-free by the links' gap bounds: a move whose end gaps add up to at least the largest
#: link motion along it cannot collide, otherwise it is halved, down to 2**-CERT_DEPTH of a push
#: (2**-EDGE_DEPTH of a grid edge).  Only an interval at that depth that is still close to the
#: object is taken on its end samples, so an overlap shallower than about half the link motion
#: over such an interval (~1e-3 finger lengths per push, ~2e-4 per grid edge) could slip through.
CERT_DEPTH = 8
EDGE_DEPTH = 5

_IMPLS: dict[type, dict] = {}


def register_model(model_cls: type, *, pose_context, config_free, free_grid, out_of_reach, gap_grid,
                   gap_from) -> None:
    """Bind a model (its ``namedtuple`` class) to its compiled functions (see the module docstring)."""
    _IMPLS[model_cls] = {"pose_context": pose_context, "config_free": config_free, "free_grid": free_grid,
                         "out_of_reach": out_of_reach, "gap_grid": gap_grid, "gap_from": gap_from}


def registered_models() -> tuple[type, ...]:
    """The model classes registered with :func:`register_model` (e.g. the planar and spatial chains),
    in registration order."""
    return tuple(_IMPLS)


def _impl(model_type, name):
    cls = getattr(model_type, "instance_class", None)
    if cls not in _IMPLS:
        raise TypeError(f"no engine model registered for {model_type} (see cagekit.energy.engine.register_model)")
    return _IMPLS[cls][name]


# --- the four model hooks: Python stubs, resolved per model class at compile time ---------------------------
def pose_context(model, scene, pose_row):  # pragma: no cover - compiled only
    raise NotImplementedError("compiled hook")


def config_free(alpha, model, scene, ctx):  # pragma: no cover - compiled only
    raise NotImplementedError("compiled hook")


def free_grid(G, sizes, model, scene, ctx, free):  # pragma: no cover - compiled only
    raise NotImplementedError("compiled hook")


def out_of_reach(model, scene, ctx, G, sizes):  # pragma: no cover - compiled only
    raise NotImplementedError("compiled hook")


def cell_gaps(G, sizes, model, scene, ctx, gap):  # pragma: no cover - compiled only
    raise NotImplementedError("compiled hook")


def gap_from(alpha, j0, model, scene, ctx):  # pragma: no cover - compiled only
    raise NotImplementedError("compiled hook")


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


# --- the algorithm -------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _push(alpha, j, limit, model, scene, ctx, iters, lever):
    """Increase alpha[j] toward ``limit`` until first contact (alpha stays admissible).

    The interval is halved, left half first, until each piece is certified collision-free by its
    end gaps (links j.. move at most lever[j] per unit of joint j) or reaches CERT_DEPTH; the first
    piece at that depth whose right end collides holds the first contact, found by bisection.
    """
    a0 = alpha[j]
    if limit <= a0:
        return
    L = lever[j]
    g0 = gap_from(alpha, j, model, scene, ctx)
    alpha[j] = limit
    g1 = gap_from(alpha, j, model, scene, ctx)
    t0s = np.empty(CERT_DEPTH + 2)
    t1s = np.empty(CERT_DEPTH + 2)
    g0s = np.empty(CERT_DEPTH + 2)
    g1s = np.empty(CERT_DEPTH + 2)
    ds = np.empty(CERT_DEPTH + 2, dtype=np.int64)
    t0s[0] = a0
    t1s[0] = limit
    g0s[0] = g0
    g1s[0] = g1
    ds[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        t0 = t0s[sp]
        t1 = t1s[sp]
        ga = g0s[sp]
        gb = g1s[sp]
        d = ds[sp]
        if gb >= -TOL_CONTACT and ga + gb >= L * (t1 - t0):
            continue
        if d >= CERT_DEPTH:
            if gb >= -TOL_CONTACT:
                continue
            lo_ = t0
            hi_ = t1
            for _ in range(iters):
                mid = 0.5 * (lo_ + hi_)
                alpha[j] = mid
                if config_free(alpha, model, scene, ctx):
                    lo_ = mid
                else:
                    hi_ = mid
            alpha[j] = lo_
            return
        tm = 0.5 * (t0 + t1)
        alpha[j] = tm
        gm = gap_from(alpha, j, model, scene, ctx)
        # Right half below the left one on the stack: the left half is searched first.
        t0s[sp] = tm
        t1s[sp] = t1
        g0s[sp] = gm
        g1s[sp] = gb
        ds[sp] = d + 1
        t0s[sp + 1] = t0
        t1s[sp + 1] = tm
        g0s[sp + 1] = ga
        g1s[sp + 1] = gm
        ds[sp + 1] = d + 1
        sp += 2
    alpha[j] = limit


@nb.njit(cache=True)
def _move_free(a, b, lever, depth, model, scene, ctx):
    """The straight joint-space move a -> b is collision-free (a assumed free), certified by gaps.

    Links from the first joint that moves on can move at most ``sum_j lever[j] |b_j - a_j|``; the
    move is halved until each piece's end gaps add up to its share of that bound, and pieces at
    ``depth`` halvings are taken on their end samples.
    """
    n = a.shape[0]
    j0 = n
    mv = 0.0
    for j in range(n):
        dj = abs(b[j] - a[j])
        if dj > 0.0:
            j0 = min(j0, j)
            mv += lever[j] * dj
    if j0 == n:
        return True
    q = np.empty(n)
    ga = gap_from(a, j0, model, scene, ctx)
    gb = gap_from(b, j0, model, scene, ctx)
    if gb < -TOL_CONTACT:
        return False
    t0s = np.empty(depth + 2)
    t1s = np.empty(depth + 2)
    g0s = np.empty(depth + 2)
    g1s = np.empty(depth + 2)
    ds = np.empty(depth + 2, dtype=np.int64)
    t0s[0] = 0.0
    t1s[0] = 1.0
    g0s[0] = ga
    g1s[0] = gb
    ds[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        t0 = t0s[sp]
        t1 = t1s[sp]
        g0 = g0s[sp]
        g1 = g1s[sp]
        d = ds[sp]
        if g0 + g1 >= mv * (t1 - t0) or d >= depth:
            continue
        tm = 0.5 * (t0 + t1)
        for j in range(n):
            q[j] = a[j] + tm * (b[j] - a[j])
        gm = gap_from(q, j0, model, scene, ctx)
        if gm < -TOL_CONTACT:
            return False
        t0s[sp] = tm
        t1s[sp] = t1
        g0s[sp] = gm
        g1s[sp] = g1
        ds[sp] = d + 1
        t0s[sp + 1] = t0
        t1s[sp + 1] = tm
        g0s[sp + 1] = g0
        g1s[sp + 1] = gm
        ds[sp + 1] = d + 1
        sp += 2
    return True


@nb.njit(cache=True)
def _refine(alpha, theta, steps, lo, w, model, scene, ctx, iters, lever, pmax):
    """Two sweeps of single-joint pushes toward theta (distal joint first), then trade moves.

    ``pmax`` receives the componentwise largest configuration on the path from the start (the
    pushes only close joints, so that is the result or a state a trade move backed away from).
    """
    n = alpha.shape[0]
    for sweep in range(2):
        for j in range(n - 1, -1, -1):
            lim = min(theta[j], alpha[j] + PUSH_STEPS * steps[j])
            _push(alpha, j, lim, model, scene, ctx, iters, lever)
    for m in range(n):
        pmax[m] = alpha[m]
    _trade(alpha, theta, steps, lo, w, model, scene, ctx, iters, lever, pmax)
    for m in range(n):
        pmax[m] = max(pmax[m], alpha[m])


@nb.njit(cache=True)
def _trade(alpha, theta, steps, lo, w, model, scene, ctx, iters, lever, pmax):
    """Trade moves along the contact.

    Single-joint pushes stop where each joint alone is blocked, but the optimum often lies further
    along the contact: backing one joint off lets another (more heavily weighted) one close further.
    For each ordered pair (k, j), joint k backs off by one grid step (collision-free at half and full
    step), j is pushed toward theta, then k is pushed back; the move is kept when w . alpha grows.
    Without it the error is about one grid cell (p99 ~1% of U_max on random 3-joint R/P fingers);
    with it, a few tenths of a percent, for ~20% more refinement time.
    """
    n = alpha.shape[0]
    trial = np.empty(n)
    for k in range(n):
        for j in range(n):
            if j == k or alpha[j] >= theta[j]:
                continue
            back = max(alpha[k] - steps[k], lo[k])
            if back >= alpha[k]:
                continue
            for m in range(n):
                trial[m] = alpha[m]
            trial[k] = 0.5 * (alpha[k] + back)
            if not config_free(trial, model, scene, ctx):
                continue
            trial[k] = back
            if not config_free(trial, model, scene, ctx):
                continue
            _push(trial, j, min(theta[j], trial[j] + PUSH_STEPS * steps[j]), model, scene, ctx, iters, lever)
            _push(trial, k, min(theta[k], trial[k] + PUSH_STEPS * steps[k]), model, scene, ctx, iters, lever)
            v0 = 0.0
            v1 = 0.0
            for m in range(n):
                v0 += w[m] * alpha[m]
                v1 += w[m] * trial[m]
            if v1 > v0:
                for m in range(n):
                    pmax[m] = max(pmax[m], alpha[m])
                    alpha[m] = trial[m]


@nb.njit(cache=True, parallel=True)
def _field_kernel(G, sizes, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order, iters, energy,
                  displaced):
    """U* and alpha* for every (set point, pose): energy (S, P), displaced (S, P, n); poses in parallel."""
    n = sizes.shape[0]
    total = 1
    for j in range(n):
        total *= sizes[j]
    strides = np.empty(n, dtype=np.int64)
    st = 1
    for j in range(n - 1, -1, -1):
        strides[j] = st
        st *= sizes[j]
    for p in nb.prange(poses.shape[0]):
        _solve_pose(p, G, sizes, strides, total, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order,
                    iters, energy, displaced)


@nb.njit(cache=True)
def _solve_pose(p, G, sizes, strides, total, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order, iters,
                energy, displaced):
    """All set points at pose ``p`` (steps 1-4 of the module docstring)."""
    # Borrowed views (no reference counting) for the hot loops below; the caller holds the arrays.
    model = borrow(model)
    scene = borrow(scene)
    G, sizes, strides, steps, move, lever, lo, w, theta, kidx, order = borrow((G, sizes, strides, steps, move, lever,
                                                                              lo, w, theta, kidx, order))
    n = sizes.shape[0]
    S = theta.shape[0]
    ctx = pose_context(model, scene, poses[p])
    if not config_free(lo, model, scene, ctx):
        for i in range(S):
            energy[i, p] = np.nan
            for j in range(n):
                displaced[i, p, j] = np.nan
        return
    # Out of reach: no configuration touches the object, every set point is reached freely.
    if out_of_reach(model, scene, ctx, G, sizes):
        for i in range(S):
            energy[i, p] = 0.0
            for j in range(n):
                displaced[i, p, j] = theta[i, j]
        return
    # Reachability by closing: a cell is admissible when a path that only closes joints leads to it
    # from the open cell (index 0) through free cells, each move certified collision-free (first by
    # the two cells' gaps against the largest link motion between them, ``move``, then by
    # _move_free with the gaps of the links that move).  Every such path stays in
    # the box [lo, cell], so the set is the same for every set point (a joint is never driven past
    # its set point) and one pass serves them all; C order visits each predecessor first.
    gap = np.empty(total)
    cell_gaps(G, sizes, model, scene, ctx, gap)
    # Out of reach, exactly: every configuration of the range box lies within half a grid step per
    # joint of a cell, so links come within half the summed link motion of one; when every cell's
    # gap exceeds that, no configuration touches the object.
    half = 0.0
    for j in range(n):
        half += 0.5 * move[j]
    gmin = np.inf
    for idx in range(total):
        if gap[idx] < gmin:
            gmin = gap[idx]
    if gmin > half:
        for i in range(S):
            energy[i, p] = 0.0
            for j in range(n):
                displaced[i, p, j] = theta[i, j]
        return
    # One pass in C order with an odometer of grid coordinates (integer division per cell and axis
    # was the kernel's largest cost): reachability, and w . alpha of every reachable cell.
    comp = np.zeros(total, dtype=np.bool_)
    best = np.empty(total)
    arg = np.empty(total, dtype=np.int64)
    coord = np.zeros(n, dtype=np.int64)
    qa = np.empty(n)
    qb = np.empty(n)
    for idx in range(total):
        arg[idx] = idx
        ok = False
        if gap[idx] >= -TOL_CONTACT:
            if idx == 0:
                ok = True
            else:
                # Predecessors: one step back along any non-empty set of axes (straight and
                # diagonal closing moves), so corridors that a diagonal path passes are not lost.
                for msk in range(1, 1 << n):
                    o = idx
                    mv = 0.0
                    inside = True
                    for j in range(n):
                        if (msk >> j) & 1:
                            if coord[j] == 0:
                                inside = False
                                break
                            o -= strides[j]
                            mv += move[j]
                    if not inside or not comp[o]:
                        continue
                    if gap[o] + gap[idx] >= mv:
                        ok = True
                        break
                    for m in range(n):
                        qb[m] = G[m, coord[m]]
                        qa[m] = G[m, coord[m] - ((msk >> m) & 1)]
                    # Near contact, where the cells' gaps do not prove it, the move is certified
                    # by the gaps of the links that move (see _move_free).
                    if _move_free(qa, qb, lever, EDGE_DEPTH, model, scene, ctx):
                        ok = True
                        break
        comp[idx] = ok
        if ok:
            v = 0.0
            for m in range(n):
                v += w[m] * G[m, coord[m]]
            best[idx] = v
        else:
            best[idx] = -np.inf
        m = n - 1
        while m >= 0:
            coord[m] += 1
            if coord[m] < sizes[m]:
                break
            coord[m] = 0
            m -= 1
    # Prefix maximum of w . alpha over the admissible cells, with its arg, along each axis.
    for j in range(n):
        st_j = strides[j]
        block = st_j * sizes[j]
        for base in range(0, total, block):
            for idx in range(base + st_j, base + block):
                o = idx - st_j
                if best[o] > best[idx]:
                    best[idx] = best[o]
                    arg[idx] = arg[o]
    alpha = np.empty(n)
    pmax = np.empty((S, n))
    done = np.zeros(S, dtype=np.bool_)
    # Set points in ``order`` (each after every set point above it), so that a refined result can
    # serve the set points below: if alpha*(theta') <= theta for theta' >= theta, and the path to it
    # stayed below theta (pmax), it is admissible for theta, and the best there up to the error of
    # theta' (U*(theta) <= U*(theta') exactly); it is taken when it beats theta's grid optimum.
    for oi in range(S):
        i = order[oi]
        cell = 0
        for j in range(n):
            cell += kidx[i, j] * strides[j]
        a = arg[cell]
        for j in range(n):
            alpha[j] = G[j, (a // strides[j]) % sizes[j]]
        # No contact: theta's own cell is the best reachable one and theta is a short free closing
        # move from it, so the finger reaches its set point (most pairs in a field).
        if a == cell and _move_free(alpha, theta[i], lever, 3, model, scene, ctx):
            for j in range(n):
                alpha[j] = theta[i, j]
                pmax[i, j] = theta[i, j]
        else:
            src = -1
            vbest = best[cell]
            for oj in range(oi):
                k = order[oj]
                if not done[k]:
                    continue
                fits = True
                for j in range(n):
                    if theta[k, j] < theta[i, j] or pmax[k, j] > theta[i, j]:
                        fits = False
                        break
                if fits:
                    v = 0.0
                    for j in range(n):
                        v += w[j] * displaced[k, p, j]
                    if v > vbest:
                        vbest = v
                        src = k
            if src >= 0:
                for j in range(n):
                    alpha[j] = displaced[src, p, j]
                    pmax[i, j] = pmax[src, j]
            else:
                _refine(alpha, theta[i], steps, lo, w, model, scene, ctx, iters, lever, pmax[i])
            done[i] = True
        e = 0.0
        for j in range(n):
            e += w[j] * (theta[i, j] - alpha[j])
            displaced[i, p, j] = alpha[j]
        energy[i, p] = max(e, 0.0)


# --- Python front --------------------------------------------------------------------------------------------
def joint_grid(lo: np.ndarray, hi: np.ndarray, sizes) -> tuple[np.ndarray, np.ndarray]:
    """Uniform grids including both hard stops: ``G`` (n, Nmax) and ``sizes`` (n,) int64."""
    sizes = np.asarray(sizes, dtype=np.int64)
    G = np.zeros((len(sizes), int(sizes.max())))
    for j, N in enumerate(sizes):
        G[j, :N] = np.linspace(lo[j], hi[j], N)
    return G, sizes


#: Distinct set-point values per joint up to which they are inserted into the joint axes.
MAX_INSERTED = 16


def insert_setpoints(G: np.ndarray, sizes: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Add the set points' own values to each joint axis (when there are at most MAX_INSERTED).

    The box [lo, theta] is then a sub-grid: a corridor narrower than a grid step just below a set
    point (a link clearing the object by a hair at theta) is represented, as in the reference
    solver.  Fields use few distinct values per joint, single evaluations one.
    """
    axes = []
    for j in range(len(sizes)):
        ax = G[j, :sizes[j]]
        vals = np.unique(theta[:, j])
        if len(vals) <= MAX_INSERTED:
            ax = np.unique(np.concatenate([ax, np.clip(vals, ax[0], ax[-1])]))
            # Merge values closer than 1e-9 of the span (duplicates up to rounding).
            keep = np.concatenate([[True], np.diff(ax) > 1e-9 * max(ax[-1] - ax[0], 1e-300)])
            ax = ax[keep]
        axes.append(ax)
    sz = np.array([len(a) for a in axes], dtype=np.int64)
    out = np.zeros((len(sz), int(sz.max())))
    for j, a in enumerate(axes):
        out[j, :len(a)] = a
    return out, sz


def grid_index(theta: np.ndarray, lo: np.ndarray, steps: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Index of the last grid value <= theta on each joint (a small slack absorbs rounding); (S, n) int64."""
    # A joint with an empty range (lo == hi, e.g. a palm slider of a zero-width palm) has step 0:
    # its only grid value is its stop.
    safe = np.where(steps > 0, steps, 1.0)
    kidx = np.where(steps > 0, np.floor((theta - lo) / safe + 1e-9), 0.0).astype(np.int64)
    return np.clip(kidx, 0, sizes - 1)


def solve_batch(model, scene, lo, hi, weights, poses, setpoints, sizes, levers, iters: int = 8):
    """Run the engine for one finger model against one object over poses x set points.

    Parameters
    ----------
    model : registered namedtuple
        The finger's kernel arrays (see :func:`register_model`).
    scene : tuple
        The object's kernel arrays, as the model's hooks expect them.
    lo, hi, weights : (n,) float
        Hard stops and energy weights tau_i K_i of the finger's actuated coordinates.
    poses : (P, d) float
        Object poses, one row each, in the model's pose parameterisation.
    setpoints : (S, n) float
        Commanded set points inside [lo, hi].
    sizes : (n,) int
        Joint-grid resolution (each >= 2).
    iters : int
        Bisection steps of the contact refinement.
    levers : (n,) float
        Per joint, the largest distance a link point moves per unit joint motion (>= 0): the
        bound with which the links' gaps certify moves collision-free (grid edges, pushes).

    Returns
    -------
    energy : (S, P) float
        NaN where the open finger overlaps the object.
    displaced : (S, P, n) float
    """
    if type(model) not in _IMPLS:
        raise TypeError(f"no engine model registered for {type(model).__name__}")
    lo = np.ascontiguousarray(lo, dtype=float)
    hi = np.ascontiguousarray(hi, dtype=float)
    w = np.ascontiguousarray(weights, dtype=float)
    poses = np.ascontiguousarray(poses, dtype=float)
    theta = np.ascontiguousarray(setpoints, dtype=float).reshape(-1, len(lo))
    G, sz = joint_grid(lo, hi, sizes)
    if np.any(sz < 2):
        raise ValueError(f"every joint grid needs at least 2 values, got {tuple(sz)}")
    G, sz = insert_setpoints(G, sz, theta)
    # A "step" is the widest spacing of each axis: it bounds refinement moves and link motion.
    steps = np.array([np.max(np.diff(G[j, :sz[j]])) if sz[j] > 1 else 0.0 for j in range(len(sz))])
    kidx = np.stack([np.searchsorted(G[j, :sz[j]], theta[:, j] + 1e-12, side="right") - 1
                     for j in range(len(sz))], axis=1).astype(np.int64)
    kidx = np.clip(kidx, 0, sz - 1)
    energy = np.empty((len(theta), len(poses)))
    displaced = np.empty((len(theta), len(poses), len(lo)))
    lever = np.ascontiguousarray(levers, dtype=float)
    if lever.shape != lo.shape or not np.all(lever >= 0):
        raise ValueError("levers must be non-negative, one per joint")
    move = steps * lever
    span = np.where(hi > lo, hi - lo, 1.0)
    order = np.argsort(-((theta - lo) / span).sum(axis=1), kind="stable").astype(np.int64)
    _field_kernel(G, sz, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order, iters, energy, displaced)
    return energy, displaced
