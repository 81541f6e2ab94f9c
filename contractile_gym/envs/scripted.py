"""The paper's open-loop drives as action sequences for the environments.

* :func:`fig9_actions` - Fig. 9's rotating contraction ``G(t) = R(a) diag(g, 1/g) R(a)^T``,
  ``g = 1 + (gamma0 - 1) sin(2 pi t / T)``, ``a = 0.87 pi t / T`` (the body crawls to -x;
  ``mirror=True`` gives the mirror image, which crawls to +x), for ``action_mode=
  "contraction"``: action k is the constant rate ``X_k = log(G(t_k+1) G(t_k)^-1) / dt``
  that carries G exactly from one sample to the next, divided by ``max_rate``.
* :func:`fig8_actions` - Fig. 8's couple ``Q = Q0 sin(2 pi t / T) (n n - tau tau)``
  (floor normal n = e_y), for ``action_mode="couple"``, held at its mid-step value.

>>> env = gym.make("ContractileCrawl-v0")
>>> for a in fig9_actions(230, env.unwrapped.dt, env.unwrapped.config.max_rate, mirror=True):
...     env.step(a)
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import logm

FIG9_PERIOD = 1.15  # s
FIG9_GAMMA0 = 1.2
FIG9_SPIN = 0.87 * math.pi / FIG9_PERIOD  # rad/s
FIG8_PERIOD = 0.4  # s
FIG8_RATIO = 0.95  # Q0 / mu_v (1/s), the paper's value


def fig9_relaxed_shape(t: float, mirror: bool = False, period: float = FIG9_PERIOD,
                       gamma0: float = FIG9_GAMMA0, spin_ratio: float = 0.87) -> np.ndarray:
    """Fig. 9's G(t) (2x2); the eigenvector turns at spin_ratio * pi / period."""
    g = 1.0 + (gamma0 - 1.0) * math.sin(2.0 * math.pi * t / period)
    a = (-1.0 if mirror else 1.0) * spin_ratio * math.pi * t / period
    c, s = math.cos(a), math.sin(a)
    r = np.array([[c, -s], [s, c]])
    return r @ np.diag([g, 1.0 / g]) @ r.T


def fig9_actions(n_steps: int, dt: float, max_rate: float, mirror: bool = False,
                 period: float = FIG9_PERIOD, gamma0: float = FIG9_GAMMA0) -> np.ndarray:
    """(n_steps, 3) float32 actions of the contraction mode reproducing Fig. 9's G(t)."""
    out = np.empty((n_steps, 3), dtype=np.float32)
    g_prev = fig9_relaxed_shape(0.0, mirror, period, gamma0)
    for k in range(n_steps):
        g_next = fig9_relaxed_shape((k + 1) * dt, mirror, period, gamma0)
        x = np.real(logm(g_next @ np.linalg.inv(g_prev))) / dt
        out[k] = (x[0, 0] / max_rate, x[0, 1] / max_rate, x[1, 0] / max_rate)
        g_prev = g_next
    if np.abs(out).max() > 1.0:
        raise ValueError("max_rate is too small for this drive (an action exceeds 1)")
    return out


def fig8_actions(n_steps: int, dt: float, max_couple: float, mu_v: float,
                 ratio: float = FIG8_RATIO, period: float = FIG8_PERIOD) -> np.ndarray:
    """(n_steps, 2) float32 actions of the couple mode: Q11 = -Q22 = -Q0 sin(2 pi t / T)."""
    q0 = ratio * mu_v
    if q0 > max_couple:
        raise ValueError(f"Q0 = {q0:g} Pa exceeds max_couple = {max_couple:g} Pa")
    t_mid = (np.arange(n_steps) + 0.5) * dt
    out = np.zeros((n_steps, 2), dtype=np.float32)
    out[:, 0] = -q0 / max_couple * np.sin(2.0 * math.pi * t_mid / period)
    return out
