"""Figures for spatial hands: a 3-D view of a hand and a cube (commanded beside displaced fingers),
energy slices through the 6-D field, and the ranking chart (docs: The model, Spatial hands)."""

from __future__ import annotations

import numpy as np

__all__ = ["draw_hand", "draw_solid", "hand_figure", "slices_figure", "ranking_figure", "save"]

_FACES = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]


def _mpl():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def draw_solid(ax, solid, pose, color="tab:orange", alpha=0.35):
    """A box as shaded faces (a sphere as a wire mesh) at ``pose`` (6,)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from cagekit.spatial.objects import rotation_matrix

    pose = np.asarray(pose, dtype=float)
    if solid.is_sphere:
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
        r = solid.half[0]
        ax.plot_wireframe(pose[0] + r * np.cos(u) * np.sin(v), pose[1] + r * np.sin(u) * np.sin(v),
                          pose[2] + r * np.cos(v), color=color, linewidth=0.4)
        return
    V = solid.vertices() @ rotation_matrix(pose[3:]).T + pose[:3]
    ax.add_collection3d(Poly3DCollection([V[list(f)] for f in _FACES], facecolor=color, edgecolor="k",
                                         linewidths=0.6, alpha=alpha))


def draw_palm(ax, hand, color="0.8"):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    px, py = hand.palm
    P = np.array([[-px, -py, 0], [px, -py, 0], [px, py, 0], [-px, py, 0]])
    ax.add_collection3d(Poly3DCollection([P], facecolor=color, edgecolor="0.5", alpha=0.6))


def draw_hand(ax, hand, configs, color="tab:blue", style="-", lw=2.5, label=None, joints=True):
    """Fingers of ``hand`` at joint configurations ``configs`` (one (n_k,) array per finger)."""
    from cagekit.spatial.fk import finger_points

    for k, (f, q) in enumerate(zip(hand.fingers, configs)):
        pts = finger_points(f, np.asarray(q, dtype=float))
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], style, color=color, lw=lw, label=label if k == 0 else None)
        if joints:
            J = pts[::2]
            ax.scatter(J[:, 0], J[:, 1], J[:, 2], color=color, s=10, depthshade=False)


def _equal_3d(ax, pts):
    pts = np.asarray(pts)
    c = (pts.max(0) + pts.min(0)) / 2
    r = (pts.max(0) - pts.min(0)).max() / 2 * 1.05
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(max(c[2] - r, -0.2 * r), max(c[2] - r, -0.2 * r) + 2 * r)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def hand_figure(hand, solid, pose, commanded, displaced, *, title="", views=((22, -60), (88, -90)), energy=None):
    """Hand and object in 3-D: commanded fingers (dashed) beside displaced ones (solid), from two views."""
    from cagekit.spatial.fk import finger_points

    plt = _mpl()
    fig = plt.figure(figsize=(5.2 * len(views), 5.2))
    pts = [finger_points(f, np.asarray(q)) for f, q in zip(hand.fingers, commanded)]
    pts += [finger_points(f, np.asarray(q)) for f, q in zip(hand.fingers, displaced)]
    allp = np.concatenate(pts + [np.array([[hand.palm[0], hand.palm[1], 0], [-hand.palm[0], -hand.palm[1], 0]])])
    for i, (elev, azim) in enumerate(views):
        ax = fig.add_subplot(1, len(views), i + 1, projection="3d")
        draw_palm(ax, hand)
        draw_solid(ax, solid, pose)
        draw_hand(ax, hand, commanded, color="0.45", style="--", lw=1.5, label="commanded", joints=False)
        draw_hand(ax, hand, displaced, color="tab:blue", label="displaced")
        _equal_3d(ax, allp)
        ax.view_init(elev=elev, azim=azim)
        if elev >= 80:
            # Top view: the z axis points at the viewer, its tick labels would pile up into a blob.
            ax.set_zticks([])
            ax.set_zlabel("")
            ax.set_title("top view (looking down z)", fontsize=9)
        if i == 0:
            ax.legend(loc="upper left", fontsize=8)
    sup = title or f"{hand.name}: {solid.spec}"
    if energy is not None:
        sup += f"   U* = {energy:.3g}"
    fig.suptitle(sup)
    fig.tight_layout()
    return fig


def slices_figure(field, input_index, *, orientation: int = 0, vmax=None, title="", rotations=None):
    """Energy slices of one hand input through the 6-D field.

    One x-y map per workspace height at one orientation (poses where the object overlaps the palm or an open
    finger are crossed out), then, when ``rotations`` = (angles (A,), energies (3, A)) is given, U* against a
    rotation about each hand axis at a fixed position (the other three pose coordinates fixed).
    """
    plt = _mpl()
    ws = field.workspace
    nx, ny, nz, K = ws.shape
    idx = np.asarray(input_index)
    E = sum(e[idx[k], :, 0] for k, e in enumerate(field.finger_energy)).reshape(nx, ny, nz, K)
    defined = field.defined[:, 0].reshape(nx, ny, nz, K)
    Em = np.where(defined, E, np.nan)
    vmax = vmax if vmax is not None else (np.nanmax(Em) if np.isfinite(Em).any() else 1.0)
    ncol = nz + (1 if rotations is not None else 0)
    fig, axes = plt.subplots(1, ncol, figsize=(3.3 * ncol + 0.8, 3.6), squeeze=False, layout="constrained")
    axes = axes[0]
    X, Y = np.meshgrid(ws.x, ws.y, indexing="ij")
    dx = (ws.x[1] - ws.x[0]) / 2 if nx > 1 else 0.1
    dy = (ws.y[1] - ws.y[0]) / 2 if ny > 1 else 0.1
    for iz in range(nz):
        ax = axes[iz]
        im = ax.imshow(Em[:, :, iz, orientation].T, origin="lower", cmap="viridis", interpolation="nearest",
                       extent=(ws.x[0] - dx, ws.x[-1] + dx, ws.y[0] - dy, ws.y[-1] + dy), vmin=0,
                       vmax=max(vmax, 1e-12))
        bad = ~defined[:, :, iz, orientation]
        ax.plot(X[bad], Y[bad], "x", color="0.5", ms=5,
                label="invalid pose: the object overlaps the palm or an open finger (no energy)")
        ax.set_title(f"z = {ws.z[iz]:.2f}", fontsize=9)
        ax.set_xlabel("x")
        if iz == 0:
            ax.set_ylabel("y")
    fig.colorbar(im, ax=axes[:nz].tolist(), shrink=0.85, label="U*")
    if rotations is not None:
        ang, Er = rotations
        ax = axes[nz]
        for k, name in enumerate(("about x", "about y", "about z")):
            ax.plot(np.degrees(ang), Er[k], "-", lw=1.8, label=name)
        ax.set_xlabel("rotation (deg)")
        ax.set_ylabel("U*")
        ax.set_title("rotations at the centre", fontsize=9)
        ax.legend(fontsize=7)
    if (~defined[..., orientation]).any():
        from matplotlib.lines import Line2D

        fig.legend(handles=[Line2D([], [], linestyle="none", marker="x", color="0.5", ms=5)],
                   labels=["invalid pose: the object overlaps the palm or an open finger (no energy)"],
                   loc="outside lower center", fontsize=8, frameon=False)
    fig.suptitle(title or f"{field.hand.name}, {field.solid.spec}: energy slices, input {list(map(int, idx))}")
    return fig


def ranking_figure(results, *, title=None, preset=None):
    """Two bar charts: hands sorted by actuator count, and ranked by M_avg (best first).  ``results`` are
    dicts with name, actuators, M_avg and optionally underactuated and M_avg_err (``rank spatial --tol``: drawn as
    error bars, and the ranked chart's hands tied with the one before them, intervals overlapping, hatched);
    ``preset`` (the resolution preset of the ranking, or None when unknown) goes into the default title."""
    if title is None:
        title = "Spatial hands: 6-D manipulability M_avg, " + (f"preset {preset}" if preset else "preset not recorded")
    plt = _mpl()
    from matplotlib.patches import Patch

    res = list(results)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), layout="constrained")
    top = max([r["M_avg"] + (r.get("M_avg_err") or 0.0) for r in res] + [1e-12])
    errs = any(r.get("M_avg_err") is not None for r in res)
    for ax, key, label in ((axes[0], lambda r: (r["actuators"], r["M_avg"]), "sorted by actuator count"),
                           (axes[1], lambda r: (-r["M_avg"], r["actuators"]), "ranked by M_avg")):
        rs = sorted(res, key=key)
        vals = [r["M_avg"] for r in rs]
        colors = ["tab:green" if r.get("underactuated") else "tab:blue" for r in rs]
        yerr = [r.get("M_avg_err") or 0.0 for r in rs] if errs else None
        bars = ax.bar(range(len(rs)), vals, color=colors, yerr=yerr, capsize=3 if errs else 0)
        if errs and label == "ranked by M_avg":
            for i in range(1, len(rs)):  # tied with the one before: not ordered against it
                a, b = rs[i - 1], rs[i]
                if abs(a["M_avg"] - b["M_avg"]) <= (a.get("M_avg_err") or 0.0) + (b.get("M_avg_err") or 0.0):
                    bars[i].set_hatch("//")
        ax.set_xticks(range(len(rs)), [f"{r['name']} ({r['actuators']})" for r in rs], rotation=40, ha="right",
                      fontsize=8)
        ax.set_ylabel("M_avg (mean 6-D ball radius)")
        ax.set_ylim(0, top * 1.25)
        ax.set_title(label)
        for i, v in enumerate(vals):
            ax.text(i, v + 0.01 * top, f"{v:.2g}", ha="center", va="bottom", fontsize=7, rotation=90)
    handles = [Patch(color="tab:blue", label="fully actuated"), Patch(color="tab:green", label="under-actuated")]
    if errs:
        handles.append(Patch(facecolor="white", edgecolor="black", hatch="//", label="tied with the hand before"))
    axes[1].legend(handles=handles, fontsize=8)
    fig.suptitle(title)
    return fig


def save(fig, path, dpi=120):
    plt = _mpl()
    fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=0.12)  # no label cut at the edges
    plt.close(fig)
    return path
