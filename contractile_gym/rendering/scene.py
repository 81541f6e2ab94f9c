"""What one frame shows: a :class:`Scene` of plain arrays in world coordinates (m).

:func:`scene_from_state` builds it from a state row and its observation row; the
renderer only draws what a scene holds, so it never touches the physics.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.params import BodyModel


@dataclass
class Scene:
    """One frame: plain arrays, world coordinates (m), y up."""

    outline: np.ndarray  # (K, 2) deformed boundary, closed polygon order
    relaxed_outline: np.ndarray | None  # (K, 2) relaxed shape p0 + G (x - x0), None if rigid
    centre: np.ndarray  # (2,) barycenter p0
    trace: np.ndarray | None  # (M, 2) past centre positions, oldest first
    contact_point: np.ndarray | None  # (2,) boundary point nearest the support
    contact_force: np.ndarray | None  # (2,) total contact force f (N per unit depth)
    support_point: np.ndarray  # (2,)
    support_normal: np.ndarray  # (2,) unit, pointing to the body's side
    weight: float  # m |g| (N per unit depth), scales the force arrow; 0 if no gravity
    time: float = 0.0
    caption: str = ""
    target: np.ndarray | None = None  # (2,) a target point on the support, if the task has one
    adhesion: float | None = None  # adhesion level in [0, 1] (tints the contact region)

    def rotated(self, angle: float) -> Scene:
        """The scene turned by ``angle`` (rad, counter-clockwise) about the origin: a task
        computed in its support's frame shown with the support at its incline."""
        if angle == 0.0:
            return self
        c, s = math.cos(angle), math.sin(angle)
        rot = np.array([[c, -s], [s, c]])

        def turn(a):
            return None if a is None else np.asarray(a, dtype=float) @ rot.T

        return dataclasses.replace(
            self, outline=turn(self.outline), relaxed_outline=turn(self.relaxed_outline),
            centre=turn(self.centre), trace=turn(self.trace),
            contact_point=turn(self.contact_point), contact_force=turn(self.contact_force),
            support_point=turn(self.support_point), support_normal=turn(self.support_normal),
            target=turn(self.target))


def _nearest_boundary_point(kind: str, ref: np.ndarray, p0: np.ndarray, pm: np.ndarray,
                            normal: np.ndarray, radius: float, nu: int) -> np.ndarray:
    """Boundary point nearest the support (world coordinates).

    Disk: exact, ``p0 - R P a/|a|`` with ``a = P^T n``.  Polygon: the vertices weighted by
    ``(d_min/d)^nu``, i.e. the nearest vertex, or the middle of a face lying flat on the
    support (it moves smoothly from one to the other as the body tilts).
    """
    a = pm.T @ normal
    if kind == "disk":
        na = math.hypot(a[0], a[1])
        return p0 - (radius / na) * (pm @ a)
    d = ref @ a
    d = d - d.min()
    scale = max(1e-12, 1e-3 * radius)  # distances below this count as a flat face
    w = (scale / (d + scale)) ** nu
    pts = p0 + ref @ pm.T
    return (w[:, None] * pts).sum(axis=0) / w.sum()


def scene_from_state(
    model: BodyModel,
    state: np.ndarray,
    observation: np.ndarray,
    trace: np.ndarray | None = None,
    time: float = 0.0,
    caption: str = "",
    n_points: int = 96,
    *,
    packed: tuple | None = None,
) -> Scene:
    """The scene of one body from its state row and its observation row.

    ``packed`` is ``(prm, iprm, verts)`` (extra entries ignored), e.g. ``model.pack()[:3]``
    computed once, or a body's rows of a :class:`BodyBatch` (which then also reflect a
    density change made with ``set_density``).  Support, gravity and mass are read from
    ``prm``; the reference boundary from ``model.shape``.
    """
    if packed is None:
        packed = model.pack()
    prm, iprm = packed[0], packed[1]
    y = np.asarray(state, dtype=float).reshape(-1)
    obs = np.asarray(observation, dtype=float).reshape(-1)
    p0 = np.array([y[layout.Q_X], y[layout.Q_Y]])
    pm = obs[layout.O_P:layout.O_P + 4].reshape(2, 2)
    rigid = bool(iprm[layout.I_RIGID])
    shape = model.shape
    ref = shape.boundary_points(n_points)
    outline = p0 + ref @ pm.T
    relaxed = None if rigid else p0 + ref @ obs[layout.O_G:layout.O_G + 4].reshape(2, 2).T

    normal = np.array([prm[layout.P_NX], prm[layout.P_NY]], dtype=float)
    support_point = np.array([prm[layout.P_OX], prm[layout.P_OY]], dtype=float)
    weight = float(prm[layout.P_MASS] * math.hypot(prm[layout.P_GX], prm[layout.P_GY]))

    if obs[layout.O_MIN_DISTANCE] > 0:
        force = obs[[layout.O_FORCE_X, layout.O_FORCE_Y]].copy()
        point = _nearest_boundary_point(shape.kind, ref, p0, pm, normal, shape.radius,
                                        max(8, int(iprm[layout.I_NU_R])))
    else:  # at or through the support: no valid contact field
        force = None
        point = None
    tr = None if trace is None else np.asarray(trace, dtype=float).reshape(-1, 2)
    return Scene(
        outline=outline,
        relaxed_outline=relaxed,
        centre=p0,
        trace=tr,
        contact_point=point,
        contact_force=force,
        support_point=support_point,
        support_normal=normal,
        weight=weight,
        time=float(time),
        caption=str(caption),
    )
