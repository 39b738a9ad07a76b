"""Draw docs/figures/conventions.png: the planar hand frame, the joint-angle and left/right conventions, and
an object pose (run: python docs/figures/conventions.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc, FancyArrowPatch, Polygon

import cagekit as ck
from cagekit.kinematics import hand_points

OUT = Path(__file__).with_name("conventions.png")


def arrow(ax, p, q, **kw):
    ax.add_patch(FancyArrowPatch(p, q, arrowstyle="-|>", mutation_scale=12, lw=1.2, **kw))


def angle_arc(ax, centre, start_deg, end_deg, r, label, colour, label_r=None, ccw=True):
    lo, hi = (start_deg, end_deg) if ccw else (end_deg, start_deg)
    ax.add_patch(Arc(centre, 2 * r, 2 * r, theta1=lo, theta2=hi, color=colour, lw=1.4))
    tip = math.radians(end_deg)
    back = math.radians(end_deg - (6 if ccw else -6))
    p = np.array(centre) + r * np.array([math.cos(back), math.sin(back)])
    q = np.array(centre) + r * np.array([math.cos(tip), math.sin(tip)])
    arrow(ax, p, q, color=colour)
    mid = math.radians((start_deg + end_deg) / 2)
    lr = label_r or r + 0.07
    ax.text(centre[0] + lr * math.cos(mid), centre[1] + lr * math.sin(mid), label, color=colour, ha="center",
            va="center", fontsize=11)


def main() -> None:
    hand = ck.load_hand("builtin:t42f")
    t1, t2 = 1.1, 0.7
    right, left = hand_points(hand, np.array([t1, t2, t1, t2]))
    fig = Figure(figsize=(8.6, 5.4), dpi=110, layout="constrained")
    ax = fig.add_subplot()
    ax.add_patch(Polygon([(-0.95, 0), (0.95, 0), (0.95, -0.08), (-0.95, -0.08)], closed=True, hatch="///",
                         facecolor="0.92", edgecolor="0.4", lw=0.8))
    ax.plot([-0.25, 0.25], [0, 0], color="0.25", lw=5, solid_capstyle="butt")
    ax.text(-0.7, -0.04, "palm: y <= 0", ha="center", va="center", fontsize=9, color="0.25",
            bbox=dict(facecolor="white", edgecolor="none", pad=1))
    for pts, name in ((right, "right finger"), (left, "left finger (mirror image)")):
        ax.plot(pts[:, 0], pts[:, 1], "-o", color="tab:red", lw=3, ms=5, mfc="white")
        ax.text(pts[-1, 0], pts[-1, 1] + 0.05, name, ha="center", fontsize=9, color="tab:red")
    # hand frame
    arrow(ax, (0, 0.0), (0.17, 0.0), color="k")
    arrow(ax, (0, 0), (0, 0.22), color="k")
    ax.text(0.15, 0.025, "x", fontsize=11)
    ax.text(0.015, 0.23, "y", fontsize=11)
    # right finger: theta_1 from +x, counter-clockwise; theta_2 relative to link 1
    b, k = right[0], right[1]
    ax.plot([b[0], b[0] + 0.3], [b[1], b[1]], ":", color="tab:blue")
    angle_arc(ax, b, 0, math.degrees(t1), 0.16, r"$\theta_1$", "tab:blue")
    d1 = (k - b) / np.linalg.norm(k - b)
    ax.plot([k[0], k[0] + 0.22 * d1[0]], [k[1], k[1] + 0.22 * d1[1]], ":", color="tab:blue")
    angle_arc(ax, k, math.degrees(t1), math.degrees(t1 + t2), 0.12, r"$\theta_2$", "tab:blue")
    # left finger: the same numbers from -x, clockwise
    b, k = left[0], left[1]
    ax.plot([b[0] - 0.3, b[0]], [b[1], b[1]], ":", color="tab:green")
    angle_arc(ax, b, 180, 180 - math.degrees(t1), 0.16, r"$\theta_1$", "tab:green", ccw=False)
    # an object at pose (x, y, beta)
    x, y, beta, s = 0.0, 0.42, 0.35, 0.24
    c, sn = math.cos(beta), math.sin(beta)
    corners = [(x + c * u - sn * v, y + sn * u + c * v) for u, v in ((-s / 2, -s / 2), (s / 2, -s / 2),
                                                                     (s / 2, s / 2), (-s / 2, s / 2))]
    ax.add_patch(Polygon(corners, closed=True, facecolor="0.85", edgecolor="0.2", lw=1.2))
    ax.plot([x], [y], "k+", ms=9)
    ax.plot([x, x + 0.3], [y, y], ":", color="0.3")
    angle_arc(ax, (x, y), 0, math.degrees(beta), 0.26, r"$\beta$", "0.2", label_r=0.32)
    ax.text(x - 0.02, y - 0.05, "(x, y)", ha="right", fontsize=10)
    rho = math.hypot(s / 2, s / 2)
    ax.plot([x, corners[2][0]], [y, corners[2][1]], "--", color="tab:purple", lw=1)
    ax.text((x + corners[2][0]) / 2 - 0.045, (y + corners[2][1]) / 2 + 0.01, r"$\rho$", color="tab:purple",
            fontsize=11)
    ax.set_title(r"builtin:t42f at set point ($\theta_1$, $\theta_2$ | $\theta_1$, $\theta_2$) = "
                 f"({t1}, {t2} | {t1}, {t2}) rad; object pose q = (x, y, beta), rho = {rho:.2f}", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlim(-0.95, 0.95)
    ax.set_ylim(-0.12, 1.05)
    ax.set_xlabel("x, along the palm (normalised length)")
    ax.set_ylabel("y, out of the palm")
    fig.savefig(OUT)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
