"""The planar object model: :class:`Shape`, a union of discs and convex polygons in its body frame.

The constructors and the spec parser are in :mod:`cagekit.geometry.shapes`.  A pose is ``(x, y, beta)``:
the body frame's origin in the hand frame and its rotation (rad, counter-clockwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

__all__ = ["Shape", "transform_points"]


@dataclass(frozen=True)
class Shape:
    """A planar object as a union of discs and convex polygons in its body frame.

    Attributes
    ----------
    kind : str
        ``circle``, ``square``, ``rect``, ``egg``, ``polygon`` (convex: one primitive; non-convex: its
        convex parts), ``disc`` (a circle off the reference point) or ``union``.
    spec : str
        The canonical spec string (``circle:radius=0.15``); it identifies the shape.
    discs : tuple of (cx, cy, r)
        Disc primitives, body frame.
    polys : tuple of tuple of (x, y)
        Convex polygon primitives, counter-clockwise, body frame.
    rotational : bool
        False for shapes whose energy does not depend on beta (a circle centred on its reference
        point); fields then use a single orientation.
    boundary : tuple of (x, y)
        The outline of a non-convex polygon (counter-clockwise), for figures; empty otherwise.
    """

    kind: str
    spec: str
    discs: tuple = ()
    polys: tuple = ()
    rotational: bool = True
    boundary: tuple = field(default=(), compare=False, repr=False)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    # --- arrays for the kernels -------------------------------------------------------------
    @cached_property
    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(discs (n, 3), verts (m, 2), starts (k + 1,))`` for :mod:`cagekit.geometry.kernels`."""
        discs = np.array(self.discs, dtype=float).reshape(-1, 3)
        verts = [np.asarray(p, dtype=float) for p in self.polys]
        starts = np.zeros(len(verts) + 1, dtype=np.int64)
        for i, p in enumerate(verts):
            starts[i + 1] = starts[i] + len(p)
        allv = np.concatenate(verts) if verts else np.zeros((0, 2))
        return discs, np.ascontiguousarray(allv), starts

    @property
    def period(self) -> float:
        """Rotational symmetry period (rad): pi/2 for squares, pi for rectangles, 2 pi otherwise;
        ``inf`` for non-rotational shapes (circles)."""
        if not self.rotational:
            return math.inf
        return {"square": math.pi / 2, "rect": math.pi}.get(self.kind, 2 * math.pi)

    @cached_property
    def mirror_symmetric(self) -> bool:
        """True when the shape equals its mirror image about its body y axis (x -> -x).

        Then the world mirrored about the hand's y axis maps the object at (x, y, beta) to the same
        object at (-x, y, -beta), which lets mirrored fingers share one energy computation.
        """
        prims = [("d", round(cx, 12), round(cy, 12), round(r, 12)) for cx, cy, r in self.discs]
        prims += [("p",) + tuple(sorted((round(x, 12), round(y, 12)) for x, y in p)) for p in self.polys]
        mirrored = [("d", round(-cx, 12), round(cy, 12), round(r, 12)) for cx, cy, r in self.discs]
        mirrored += [("p",) + tuple(sorted((round(-x, 12), round(y, 12)) for x, y in p)) for p in self.polys]
        return sorted(prims) == sorted(mirrored)

    @cached_property
    def radius(self) -> float:
        """Characteristic length rho: the largest distance from the body origin to the boundary.

        It makes rotation commensurate with translation: a rotation beta moves the farthest
        boundary point by rho * beta, so fields use ``rho * beta`` as the rotational coordinate.
        """
        r = 0.0
        for cx, cy, rad in self.discs:
            r = max(r, math.hypot(cx, cy) + rad)
        for p in self.polys:
            r = max(r, float(np.max(np.hypot(*np.asarray(p).T))))
        return r

    @cached_property
    def diameter(self) -> float:
        """Width of the object: the largest distance between two of its boundary points."""
        pts = self._hull_points(720)
        d = pts[:, None, :] - pts[None, :, :]
        return float(np.sqrt((d**2).sum(-1)).max())

    @cached_property
    def min_width(self) -> float:
        """Smallest caliper width (the narrowest gap it can pass through), from the support function."""
        ang = np.linspace(0.0, np.pi, 721)
        u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        return float(np.min(self.support(u) + self.support(-u)))

    def support(self, u: np.ndarray) -> np.ndarray:
        """Support function h(u) = max over the body of <u, p>; u (..., 2) unit vectors, body frame."""
        u = np.asarray(u, dtype=float)
        h = np.full(u.shape[:-1], -np.inf)
        for cx, cy, r in self.discs:
            h = np.maximum(h, u[..., 0] * cx + u[..., 1] * cy + r)
        for p in self.polys:
            p = np.asarray(p)
            h = np.maximum(h, (u @ p.T).max(axis=-1))
        return h

    @property
    def convex(self) -> bool:
        """Whether the shape is convex (every kind but non-convex polygons, off-centre discs' unions and
        unions of several primitives)."""
        return not (self.kind == "union" or (self.kind == "polygon" and len(self.polys) > 1))

    def outline(self, n: int = 256, pose=None) -> np.ndarray:
        """Boundary points, (m, 2), counter-clockwise, in the body frame or at ``pose`` (x, y, beta).

        Convex shapes: the convex hull of the primitives (discs as ``n`` points).  A non-convex polygon:
        its own vertices.  Other unions: the outer boundary traced by
        :func:`cagekit.geometry.decompose.union_outline` (the hull where that fails).
        """
        if self.boundary:
            pts = np.asarray(self.boundary, dtype=float)
        elif not self.convex and len(self.discs) + len(self.polys) > 1:
            from cagekit.geometry.decompose import union_outline

            key = ("outline", int(n))
            if key not in self._cache:  # traced once per size (about a second for a few discs)
                try:
                    self._cache[key] = union_outline(self.discs, self.polys, n)
                except ValueError:
                    self._cache[key] = self._hull_points(n)
            pts = self._cache[key]
        else:
            pts = self._hull_points(n)
        if pose is not None:
            pts = transform_points(pts, pose)
        return pts

    def _hull_points(self, n: int) -> np.ndarray:
        """Boundary points of the convex hull of the primitives (discs as ``n`` points), counter-clockwise."""
        pts = []
        for cx, cy, r in self.discs:
            t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
            pts.append(np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], axis=-1))
        for p in self.polys:
            pts.append(np.asarray(p, dtype=float))
        pts = np.concatenate(pts)
        if len(self.discs) + len(self.polys) > 1:
            from scipy.spatial import ConvexHull

            pts = pts[ConvexHull(pts).vertices]
        return pts

    def __hash__(self) -> int:
        return hash(self.spec)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Shape) and other.spec == self.spec

    def __str__(self) -> str:
        return self.spec


def transform_points(pts: np.ndarray, pose) -> np.ndarray:
    """Body-frame points (m, 2) to the hand frame at ``pose`` (x, y, beta)."""
    x, y, b = (float(v) for v in pose)
    c, s = math.cos(b), math.sin(b)
    R = np.array([[c, -s], [s, c]])
    return np.asarray(pts) @ R.T + np.array([x, y])
