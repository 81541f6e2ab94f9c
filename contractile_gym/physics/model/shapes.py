"""Reference shapes: boundary, area, Euler tensor, and the calibration of alpha_r.

A shape is a disk (diameter ``size``) or a convex polygon (vertices counter-clockwise;
``square(size)`` is the paper's "cube").  Vertices are stored about the barycenter
x0, as the dynamics needs (x - x0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from contractile_gym.physics.model import layout


@dataclass(frozen=True)
class Shape:
    """A reference shape; build it with :func:`disk`, :func:`square` or :func:`polygon`."""

    kind: str  # "disk" or "polygon"
    size: float  # diameter (disk) or the largest vertex distance * 2 (polygon)
    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    @property
    def radius(self) -> float:
        return 0.5 * self.size

    @property
    def area(self) -> float:
        if self.kind == "disk":
            return math.pi * self.radius**2
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    def second_moment(self) -> np.ndarray:
        """int (x - x0)(x - x0)^T dA; the Euler tensor is density times this."""
        if self.kind == "disk":
            return math.pi * self.radius**4 / 4.0 * np.eye(2)
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        cross = x * yn - xn * y
        ixx = np.sum(cross * (x * x + x * xn + xn * xn)) / 12.0
        iyy = np.sum(cross * (y * y + y * yn + yn * yn)) / 12.0
        ixy = np.sum(cross * (x * yn + 2 * x * y + 2 * xn * yn + xn * y)) / 24.0
        return np.array([[ixx, ixy], [ixy, iyy]])

    def boundary_points(self, n: int = 128) -> np.ndarray:
        """Points of the reference boundary (about x0), closed polygon order."""
        if self.kind == "disk":
            phi = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
            return self.radius * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        return self.vertices.copy()


def disk(diameter: float) -> Shape:
    if not diameter > 0:
        raise ValueError(f"disk diameter must be > 0, got {diameter!r}")
    return Shape("disk", float(diameter))


def polygon(vertices) -> Shape:
    """Convex polygon from vertices (counter-clockwise), recentred on its barycenter."""
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or not 3 <= len(v) <= layout.MAXV:
        raise ValueError(f"polygon needs 3..{layout.MAXV} vertices of 2 coordinates, got {v.shape}")
    x, y = v[:, 0], v[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = 0.5 * cross.sum()
    if not area > 0:
        raise ValueError("polygon vertices must be counter-clockwise with positive area")
    e = np.roll(v, -1, axis=0) - v
    turn = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    if np.any(turn <= 0):
        raise ValueError("polygon must be strictly convex")
    cx = np.sum((x + np.roll(x, -1)) * cross) / (6 * area)
    cy = np.sum((y + np.roll(y, -1)) * cross) / (6 * area)
    v = v - np.array([cx, cy])
    return Shape("polygon", float(2 * np.max(np.hypot(v[:, 0], v[:, 1]))), v)


def square(edge: float) -> Shape:
    if not edge > 0:
        raise ValueError(f"square edge must be > 0, got {edge!r}")
    h = 0.5 * edge
    s = polygon([[-h, -h], [h, -h], [h, h], [-h, h]])
    return Shape("polygon", float(edge), s.vertices)


def square_boundary_integral(edge: float, d0: float, nu_r: int) -> float:
    """int over the boundary of a square lying flat with its bottom face at d0, of d^-nu_r."""
    from contractile_gym.physics.model.contact import boundary_moments

    sq = square(edge)
    prm = np.zeros(layout.NP)
    iprm = np.zeros(layout.NI, dtype=np.int64)
    iprm[layout.I_SHAPE] = layout.SHAPE_POLYGON
    iprm[layout.I_NVERT] = 4
    verts = np.zeros((layout.MAXV, 2))
    verts[:4] = sq.vertices
    return boundary_moments(prm, iprm, verts, d0 + 0.5 * edge, 0.0, 1.0, nu_r)[0]


def calibrated_alpha_r(density: float, edge: float, gravity: float, d0: float, nu_r: int) -> float:
    """alpha_r such that a square of this edge and density rests flat at d0.

    See docs/physics.md, Contact fields (calibration of alpha_r).
    """
    return density * edge**2 * gravity / square_boundary_integral(edge, d0, nu_r)
