"""Actuation: from a controller's command to the drive row the integrator follows.

A controller acts once per control interval ``dt``.  Two kinds of command exist:

* **contraction rate** ``X = dG/dt G^-1`` (traceless, 1/s), held over the interval: the
  drive restarts from the current relaxed shape, ``G(t) = exp((t - t_k) X) G(t_k)``, so G
  is continuous (drive kind ``contraction_rate``);
* **couple** ``Q`` (deviatoric, Pa), held over the interval; G then follows eq. (24)
  (drive kind ``couple``).

In both, the commanded rate is scaled by a factor ``s`` in [0, 1] (direction kept) so that
G ends the interval within a stretch bound: its principal stretches stay in
``[1/limit, limit]``.  For det M = 1 the largest principal stretch ``lam`` of M obeys
``lam^2 + lam^-2 = |M|_F^2``, so the bound is one on ``|G|_F^2``.

In contraction mode two optional actuator bounds can scale the rate down further: one on
the reactive couple ``|Q|_F`` (Pa) and one on the actuator power ``|vol Q . X|`` (W per m
depth), both evaluated at the start of the interval for the commanded X (the couple
and power change over the interval with the motion and are not bounded there).  The
final factor is the min of the three; each is reported separately (``factors_out``).

Everything here works on whole batches (leading body axis) so that one body and N bodies
run the same arithmetic.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.drives import prescribed_contraction
from contractile_gym.physics.model.dynamics import body_matrices
from contractile_gym.physics.model.kinematics import matrix_of
from contractile_gym.physics.model.linalg2 import ddot, expm_traceless, inv, log_unimodular, mm
from contractile_gym.physics.model.material import elastic_rate, reactive_couple

COMMAND_CONTRACTION = 0  # a -> X = max_rate [[a0, a1], [a2, -a0]]
COMMAND_COUPLE = 1  # a -> Q = max_couple [[a0, a1], [a1, -a0]]

BISECTIONS = 40  # the stretch-bound factor is found to 2^-40
# columns of the factors_out array of apply_commands (final factor = their min)
FACTOR_STRETCH, FACTOR_COUPLE, FACTOR_POWER = 0, 1, 2
NFACTORS = 3


def frob2_limit(stretch_limit: float) -> float:
    """The bound on |G|_F^2 equivalent to principal stretches in [1/limit, limit]."""
    return stretch_limit * stretch_limit + 1.0 / (stretch_limit * stretch_limit)


@njit(cache=True, error_model="numpy", inline="always")
def _frob2_end(g, x0, x1, x2, dt):
    """|exp(dt X) G|_F^2."""
    m = mm(expm_traceless((x0, x1, x2, -x0), dt), g)
    return m[0] * m[0] + m[1] * m[1] + m[2] * m[2] + m[3] * m[3]


@njit(cache=True, error_model="numpy")
def stretch_bound_scale(g, b0, b1, b2, d0, d1, d2, dt, frob2_max):
    """Largest s in [0, 1] with |exp(dt (B + s D)) G|_F^2 <= max(frob2_max, value at s=0).

    B is the part of the rate the command does not control (the elastic drift in couple
    mode, zero in contraction mode), D the commanded part.
    """
    limit = max(frob2_max, _frob2_end(g, b0, b1, b2, dt))
    if _frob2_end(g, b0 + d0, b1 + d1, b2 + d2, dt) <= limit:
        return 1.0
    lo = 0.0
    hi = 1.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        if _frob2_end(g, b0 + mid * d0, b1 + mid * d1, b2 + mid * d2, dt) <= limit:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, error_model="numpy", inline="always")
def _commands_finite(commands):
    for i in range(commands.shape[0]):
        for j in range(commands.shape[1]):
            if not math.isfinite(commands[i, j]):
                return False
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _clip1(v):
    return min(1.0, max(-1.0, v))


@njit(cache=True, error_model="numpy", inline="always")
def _smallest_positive_root(a2, a1, a0):
    """Smallest root s > 0 of a2 s^2 + 2 a1 s + a0 (a2 >= 0), inf if none.

    The rationalised forms avoid the cancellation of the textbook formula.
    """
    if a2 <= 0.0:  # linear (or constant)
        return -0.5 * a0 / a1 if a0 * a1 < 0.0 else math.inf
    disc = a1 * a1 - a2 * a0
    if disc < 0.0:
        return math.inf
    sq = math.sqrt(disc)
    if a0 < 0.0:  # roots of opposite signs: the positive one
        return -a0 / (a1 + sq) if a1 > 0.0 else (sq - a1) / a2
    if a0 > 0.0 and a1 < 0.0:  # both roots positive: the smaller one
        return a0 / (sq - a1)
    return math.inf


@njit(cache=True, error_model="numpy")
def actuator_bound_scales(f, le0, le1, x, c1, mu, muv, vol, couple_max, power_max):
    """(s_couple, s_power): the largest s in [0, 1] such that the rate s X meets the
    bound on |Q|_F, resp. on |vol Q . X|, at the start of the interval.

    With G and P given, L_e(s X) = L_e(0) + s (L_e(X) - L_e(0)) and the reactive couple
    (24) is linear in (L_e, X), so Q(s) = Q0 + s D exactly: |Q(s)|^2 and the power
    P(s) = vol (s Q0 . X + s^2 D . X) are quadratics in s, and the factors are their
    roots in closed form (exact, and cheaper than a bisection on reactive_couple).
    ``le0``, ``le1`` are L_e at s = 0 and s = 1.  D . X = mu_v |X|^2 + mu |sym(F X F^-1)|^2
    >= 0, so {s >= 0 : P(s) <= P_max} is an interval [0, s*]; |Q(s)|^2 is convex, so
    {|Q(s)| <= limit} is one too.  If |Q0| already exceeds the bound (elastic couple of a
    strongly deformed body), the limit is |Q0|: the command may not raise |Q|, as the
    stretch bound treats a G already past its limit.
    """
    q0 = reactive_couple(f, le0, (0.0, 0.0, 0.0, 0.0), c1, mu, muv)
    q1 = reactive_couple(f, le1, x, c1, mu, muv)
    d = (q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2], q1[3] - q0[3])
    s_couple = 1.0
    if couple_max < math.inf:
        q02 = ddot(q0, q0)
        lim2 = max(couple_max * couple_max, q02)
        if ddot(q1, q1) > lim2:
            a1 = ddot(q0, d)
            if q02 < lim2:
                s_couple = min(1.0, _smallest_positive_root(ddot(d, d), a1, q02 - lim2))
            else:  # |Q(s)|^2 - |Q0|^2 = s (2 a1 + s |D|^2): only a command lowering |Q|
                s_couple = min(1.0, -2.0 * a1 / ddot(d, d)) if a1 < 0.0 else 0.0
    s_power = 1.0
    if power_max < math.inf:
        p1 = vol * ddot(q0, x)  # P(s) = p1 s + p2 s^2
        p2 = vol * ddot(d, x)
        if abs(p1 + p2) > power_max or (p1 < 0.0 and p2 > 0.0):
            up = _smallest_positive_root(p2, 0.5 * p1, -power_max)  # P(s) = +P_max
            down = _smallest_positive_root(p2, 0.5 * p1, power_max)  # P(s) = -P_max
            s_power = min(1.0, up, down)
    return s_couple, s_power


@njit(cache=True, error_model="numpy")
def apply_commands(commands, active, kind, t, state, prm, drive, max_drive, frob2_max, dt,
                   scale_out, couple_max=math.inf, power_max=math.inf, factors_out=None):
    """Write the drive rows of the ``active`` bodies for the next control interval.

    Returns False, writing nothing, when any command (active or not) is NaN or inf
    (the caller raises; checked here so a step costs one compiled call).  Entries are clipped
    to [-1, 1] and multiplied by ``max_drive``: max_rate (1/s, ``COMMAND_CONTRACTION``,
    A = 3) or max_couple (Pa, ``COMMAND_COUPLE``, A = 2).  In couple mode the end-of-
    interval G is predicted with X ~ (2 c1 dev C + Q) / mu_v (eq. (24) without the small
    viscous term).  The factor s the command is scaled by is written to ``scale_out``.

    Contraction mode only: ``couple_max`` (Pa) bounds |Q|_F and ``power_max`` (W/m)
    bounds |vol Q . X| at the start of the interval (:func:`actuator_bound_scales`);
    ``inf`` (the default) switches a bound off and leaves the result bit for bit as
    without it.  Couple mode ignores them (its couple is bounded by max_couple).  With
    ``factors_out`` (N, NFACTORS) the stretch, couple and power factors are written to
    its columns FACTOR_*; s is their min.
    """
    if not (couple_max > 0.0 and power_max > 0.0):
        raise ValueError("couple_max and power_max must be > 0 (inf: no bound)")
    if not _commands_finite(commands):
        return False
    limited = couple_max < math.inf or power_max < math.inf
    for b in range(commands.shape[0]):
        if not active[b]:
            continue
        drv = drive[b]
        s_couple = 1.0
        s_power = 1.0
        if kind == COMMAND_CONTRACTION:
            a0 = _clip1(commands[b, 0]) * max_drive
            a1 = _clip1(commands[b, 1]) * max_drive
            a2 = _clip1(commands[b, 2]) * max_drive
            # the current G of the drive law, renormalised to det 1 (round-off)
            g, _ = prescribed_contraction(t[b], layout.DRIVE_CONTRACTION_RATE, drv)
            det = g[0] * g[3] - g[1] * g[2]
            k = 1.0 / math.sqrt(det)
            g = (g[0] * k, g[1] * k, g[2] * k, g[3] * k)
            s_stretch = stretch_bound_scale(g, 0.0, 0.0, 0.0, a0, a1, a2, dt, frob2_max)
            if limited:
                _, _, pm, pd = body_matrices(state[b], False)
                f = mm(pm, inv(g))
                finv = inv(f)
                pinv = inv(pm)
                x = (a0, a1, a2, -a0)
                s_couple, s_power = actuator_bound_scales(
                    f, elastic_rate(pd, pinv, f, finv, (0.0, 0.0, 0.0, 0.0)),
                    elastic_rate(pd, pinv, f, finv, x), x, prm[b, layout.P_C1],
                    prm[b, layout.P_MU], prm[b, layout.P_MUV], prm[b, layout.P_VOL],
                    couple_max, power_max)
            s = min(s_stretch, s_couple, s_power)
            drv[layout.DR_X11] = s * a0
            drv[layout.DR_X12] = s * a1
            drv[layout.DR_X21] = s * a2
            drv[layout.DR_G11] = g[0]
            drv[layout.DR_G12] = g[1]
            drv[layout.DR_G21] = g[2]
            drv[layout.DR_G22] = g[3]
            drv[layout.DR_T0] = t[b]
        else:
            qa = _clip1(commands[b, 0]) * max_drive
            qb = _clip1(commands[b, 1]) * max_drive
            y = state[b]
            muv = prm[b, layout.P_MUV]
            c1 = prm[b, layout.P_C1]
            g = matrix_of(y[layout.G_TH], y[layout.G_KA], y[layout.G_CH])
            p = matrix_of(y[layout.Q_TH], y[layout.Q_KA], y[layout.Q_CH])
            # F = P G^-1 (det G = 1), C = F^T F, elastic drift 2 c1 dev C / mu_v
            f = mm(p, (g[3], -g[1], -g[2], g[0]))
            c11 = f[0] * f[0] + f[2] * f[2]
            c12 = f[0] * f[1] + f[2] * f[3]
            c22 = f[1] * f[1] + f[3] * f[3]
            k = 2.0 * c1 / muv
            s_stretch = stretch_bound_scale(g, k * 0.5 * (c11 - c22), k * c12, k * c12,
                                            qa / muv, qb / muv, qb / muv, dt, frob2_max)
            s = s_stretch
            drv[layout.DR_QC_A] = s * qa
            drv[layout.DR_QC_B] = s * qb
            drv[layout.DR_QA_A] = 0.0
            drv[layout.DR_QA_B] = 0.0
        scale_out[b] = s
        if factors_out is not None:
            factors_out[b, FACTOR_STRETCH] = s_stretch
            factors_out[b, FACTOR_COUPLE] = s_couple
            factors_out[b, FACTOR_POWER] = s_power
    return True


@njit(cache=True, error_model="numpy")
def _log_step(g0, g1):
    return log_unimodular(mm(g1, inv(g0)))


def rate_between(g0: np.ndarray, g1: np.ndarray, dt: float) -> np.ndarray:
    """The constant rate X (2x2, traceless, 1/s) with exp(dt X) G0 = G1 (both det 1).

    This is how a prescribed relaxed-shape law becomes contraction commands: holding X
    over [t, t + dt] carries G exactly from one sample to the next.
    """
    a = tuple(float(v) for v in np.asarray(g0, dtype=float).ravel())
    b = tuple(float(v) for v in np.asarray(g1, dtype=float).ravel())
    x = _log_step(a, b)
    out = np.array(x).reshape(2, 2) / dt
    if not np.all(np.isfinite(out)):
        raise ValueError("no real rate carries G0 to G1 in one step (G1 G0^-1 has a negative "
                         "eigenvalue); use a smaller step")
    return out
