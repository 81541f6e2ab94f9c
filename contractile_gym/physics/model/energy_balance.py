"""Energy balance of a run from its observation rows (``BodyBatch.observe()`` over time).

    r = Delta E - Delta W_act + Delta D,    E = K + U + Phi + W_contact

(r > 0: the integrator created energy, r < 0: it lost some.)  The residual is reported
against the *mechanical* energy scale of the run,

    scale = max_t [ K + |U - U(0)| + Phi + |W_contact - W_contact(0)| ],

the largest mechanical energy the body held, with gravity and the contact potential
counted from their initial values (their zero is arbitrary).  It is not measured against
the dissipation or the actuator work: those contain ``mu_v |X|^2`` (the resistance to
contraction), which appears once in the work and once in the dissipation and cancels in
``r``; in couple mode (mu_v = 1e6 Pa s) it is 1e3-1e4 x the mechanical energy and would
hide any error.  That part, ``M = int vol mu_v |X|^2 dt``, is shown apart
(:func:`muv_dissipation`): ``r = Delta E - (Delta W - M) + (Delta D - M)``.

>>> rows = np.stack(history)                  # (T, N, layout.NO), rows[0] at the start
>>> bal = balance(rows, muv=muv_dissipation(rows, prm, iprm))
>>> bal.relative                              # r / scale per body
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.drives import MODE_COUPLE, MODE_FROZEN, drive_mode
from contractile_gym.physics.model.linalg2 import ddot, inv, mm
from contractile_gym.physics.model.material import contraction_rate


@dataclass(frozen=True)
class EnergyBalance:
    """Per body (arrays of shape (N,), or scalars for rows of shape (T, NO))."""

    energy: np.ndarray  # E = K + U + Phi + W_contact at the end (J per m depth)
    energy_change: np.ndarray  # Delta E
    work: np.ndarray  # Delta W_act, actuator work over the run
    dissipated: np.ndarray  # Delta D
    residual: np.ndarray  # r = Delta E - Delta W_act + Delta D at the end
    residual_extreme: np.ndarray  # r(t) of largest |r(t)| over the run (signed)
    scale: np.ndarray  # mechanical energy scale (see the module docstring)
    relative: np.ndarray  # residual / scale
    muv: np.ndarray | None  # M = int vol mu_v |X|^2 dt (in both work and dissipation)


def mechanical_energy(rows: np.ndarray) -> np.ndarray:
    """E = K + U + Phi + W_contact of observation rows (any leading shape)."""
    return (rows[..., layout.O_KINETIC] + rows[..., layout.O_GRAVITY]
            + rows[..., layout.O_ELASTIC] + rows[..., layout.O_CONTACT])


def energy_scale(rows: np.ndarray) -> np.ndarray:
    """max_t [K + |U - U0| + Phi + |W - W0|] of rows (T, ...) (see the module docstring)."""
    r0 = rows[0]
    held = (rows[..., layout.O_KINETIC]
            + np.abs(rows[..., layout.O_GRAVITY] - r0[..., layout.O_GRAVITY])
            + rows[..., layout.O_ELASTIC]
            + np.abs(rows[..., layout.O_CONTACT] - r0[..., layout.O_CONTACT]))
    return held.max(axis=0)


def balance(rows: np.ndarray, muv: np.ndarray | None = None) -> EnergyBalance:
    """Energy balance of rows (T, N, layout.NO) or (T, layout.NO); rows[0] is the start.

    ``muv`` (optional, per body) is the mu_v |X|^2 part to report apart, e.g. from
    :func:`muv_dissipation`; it does not enter the residual (it cancels there).
    """
    rows = np.asarray(rows, dtype=float)
    if rows.ndim not in (2, 3) or rows.shape[-1] != layout.NO or rows.shape[0] < 1:
        raise ValueError(f"rows must have shape (T, N, {layout.NO}) or (T, {layout.NO}), "
                         f"got {rows.shape}")
    e = mechanical_energy(rows)
    work = rows[..., layout.O_WORK] - rows[0, ..., layout.O_WORK]
    diss = rows[..., layout.O_DISSIPATED] - rows[0, ..., layout.O_DISSIPATED]
    path = (e - e[0]) - work + diss
    worst = np.take_along_axis(path, np.abs(path).argmax(axis=0)[None], axis=0)[0]
    scale = energy_scale(rows)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(scale > 0.0, path[-1] / scale, 0.0)
    return EnergyBalance(energy=e[-1], energy_change=e[-1] - e[0], work=work[-1],
                         dissipated=diss[-1], residual=path[-1], residual_extreme=worst,
                         scale=scale, relative=rel,
                         muv=None if muv is None else np.asarray(muv, dtype=float))


@njit(cache=True, error_model="numpy")
def _muv_power(row, q, prm):
    """vol mu_v |X|^2 of a soft body's observation row, X solved from eq. (24) with Q = q.

    Eq. (24) relates X and Q in both modes (Q is the reactive couple in contraction
    mode), so X follows from P, dP/dt, G and Q of the row."""
    pm = (row[layout.O_P], row[layout.O_P + 1], row[layout.O_P + 2], row[layout.O_P + 3])
    pd = (row[layout.O_PDOT], row[layout.O_PDOT + 1], row[layout.O_PDOT + 2],
          row[layout.O_PDOT + 3])
    g = (row[layout.O_G], row[layout.O_G + 1], row[layout.O_G + 2], row[layout.O_G + 3])
    f = mm(pm, inv(g))
    x = contraction_rate(f, mm(pd, inv(pm)), q, prm[layout.P_C1], prm[layout.P_MU],
                         prm[layout.P_MUV])
    return prm[layout.P_VOL] * prm[layout.P_MUV] * ddot(x, x)


@njit(cache=True, error_model="numpy")
def _muv_integral(rows, times, prm, iprm):
    nt, nb = rows.shape[0], rows.shape[1]
    out = np.zeros(nb)
    for b in range(nb):
        if iprm[b, layout.I_RIGID] == 1 or drive_mode(iprm[b, layout.I_DRIVE]) == MODE_FROZEN:
            continue
        couple = drive_mode(iprm[b, layout.I_DRIVE]) == MODE_COUPLE
        for k in range(nt - 1):
            r1 = rows[k + 1, b]
            q = (r1[layout.O_Q], r1[layout.O_Q + 1], r1[layout.O_Q + 2], r1[layout.O_Q + 3])
            right = _muv_power(r1, q, prm[b])
            dt = times[k + 1] - times[k]
            if couple:
                # Q is held over the interval: its left end is the earlier state with this Q
                out[b] += 0.5 * dt * (_muv_power(rows[k, b], q, prm[b]) + right)
            else:
                # contraction mode: X is held over the interval, so |X|^2 is constant
                out[b] += dt * right
    return out


def muv_dissipation(rows: np.ndarray, prm: np.ndarray, iprm: np.ndarray,
                    dt: float | np.ndarray = 0.02) -> np.ndarray:
    """M = int vol mu_v |X|^2 dt per body from rows (T, N, NO) sampled at control steps.

    Assumes the env's drives: the drive (X in contraction mode, Q in couple mode) is
    held over each interval between rows, and each row is observed at the end of its
    interval (as ``BodyBatch.observe()`` after ``advance``).  Exact in contraction mode
    (X constant), trapezoidal in couple mode (X relaxes on mu_v / c1 ~ 17 s there), so
    an estimate: it is for showing the cancelling part, not for the residual.
    ``dt`` is the interval (scalar) or the times of the rows (length T).
    """
    rows = np.ascontiguousarray(rows, dtype=float)
    if rows.ndim == 2:
        rows = rows[:, None, :]
    prm = np.atleast_2d(np.asarray(prm, dtype=float))
    iprm = np.atleast_2d(np.asarray(iprm, dtype=np.int64))
    dt_arr = np.asarray(dt, dtype=float)
    times = dt_arr if dt_arr.ndim == 1 else dt_arr * np.arange(rows.shape[0], dtype=float)
    if times.shape != (rows.shape[0],):
        raise ValueError("dt must be a scalar or the times of the rows")
    return _muv_integral(rows, times, prm, iprm)
