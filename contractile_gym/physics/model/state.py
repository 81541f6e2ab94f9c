"""Initial states: a row of the state array from physical quantities."""

from __future__ import annotations

import math

import numpy as np

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.drives import MODE_PRESCRIBED, drive_mode, prescribed_contraction
from contractile_gym.physics.model.kinematics import coordinates_of
from contractile_gym.physics.model.params import DRIVE_KINDS, BodyModel


def nearest_distance(model: BodyModel, p0, pm) -> float:
    """Distance from the support of the body's boundary point nearest to it."""
    n = np.asarray(model.support.normal)
    a = np.asarray(pm).reshape(2, 2).T @ n
    dc = float((np.asarray(p0) - np.asarray(model.support.point)) @ n)
    if model.shape.kind == "disk":
        return dc - model.shape.radius * float(np.hypot(*a))
    return dc + float(np.min(model.shape.vertices @ a))


def initial_state(
    model: BodyModel,
    *,
    position: tuple[float, float] = (0.0, 0.0),
    clearance: float | None = None,
    angle: float = 0.0,
    velocity: tuple[float, float] = (0.0, 0.0),
    angular_velocity: float = 0.0,
    kappa: float = 0.0,
    chi: float = 1.0,
    kappa_rate: float = 0.0,
    chi_rate: float = 0.0,
    relaxed_shape: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 1.0),
    t0: float = 0.0,
) -> np.ndarray:
    """State row of a body with barycenter ``position`` and P = R(angle) U(kappa, chi).

    With ``clearance`` the body is moved along the support normal until its nearest
    boundary point is at that distance.  ``relaxed_shape`` is G (row-major, det 1) for
    passive and couple drives; contraction drives prescribe G themselves.
    """
    values = dict(angle=angle, angular_velocity=angular_velocity, kappa=kappa, chi=chi,
                  kappa_rate=kappa_rate, chi_rate=chi_rate)
    for name, v in values.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise ValueError(f"initial.{name} must be a finite number, got {v!r}")
    if not chi > 0:
        raise ValueError(f"initial.chi must be > 0, got {chi!r}")
    if model.material.rigid and (kappa != 0 or chi != 1 or kappa_rate != 0 or chi_rate != 0):
        raise ValueError("a rigid body has no stretch: initial.kappa/chi must be 0/1")
    p0 = np.asarray(position, dtype=float)
    v0 = np.asarray(velocity, dtype=float)
    if p0.shape != (2,) or not np.all(np.isfinite(p0)):
        raise ValueError(f"initial.position must be a finite 2-vector, got {position!r}")
    if v0.shape != (2,) or not np.all(np.isfinite(v0)):
        raise ValueError(f"initial.velocity must be a finite 2-vector, got {velocity!r}")
    c, s = math.cos(angle), math.sin(angle)
    u = np.array([[(1 + kappa**2) / chi, kappa], [kappa, chi]])
    pm = np.array([[c, -s], [s, c]]) @ u
    if clearance is not None:
        if not (isinstance(clearance, (int, float)) and clearance > 0):
            raise ValueError(f"initial.clearance must be > 0, got {clearance!r}")
        p0 = p0 + (clearance - nearest_distance(model, p0, pm)) * np.asarray(model.support.normal)
    dmin = nearest_distance(model, p0, pm)
    if not dmin > 0:
        raise ValueError(f"initial state: the body starts at or below the support "
                         f"(nearest boundary point at distance {dmin:.3g} m)")

    y = np.zeros(layout.NY)
    y[[layout.Q_X, layout.Q_Y]] = p0
    y[[layout.V_X, layout.V_Y]] = v0
    y[layout.Q_TH] = angle
    y[layout.V_TH] = angular_velocity
    y[layout.Q_KA], y[layout.Q_CH] = (0.0, 1.0) if model.material.rigid else (kappa, chi)
    y[layout.V_KA], y[layout.V_CH] = (0.0, 0.0) if model.material.rigid else (kappa_rate, chi_rate)
    kind = DRIVE_KINDS[model.drive.kind]
    if drive_mode(kind) == MODE_PRESCRIBED:
        g, _ = prescribed_contraction(t0, kind, model.drive.pack())
    else:
        g = tuple(float(v) for v in relaxed_shape)
        if len(g) != 4 or not all(math.isfinite(v) for v in g) or abs(g[0] * g[3] - g[1] * g[2]
                                                                        - 1) > 1e-9:
            raise ValueError(f"initial.relaxed_shape must be a 2x2 matrix with det 1, got "
                             f"{relaxed_shape!r}")
    y[[layout.G_TH, layout.G_KA, layout.G_CH]] = coordinates_of(g)
    return y
