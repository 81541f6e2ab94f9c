"""Adaptive linearly implicit time stepping: the Rosenbrock-W method ROS34PW2.

ROS34PW2 (Rang & Angermann 2005) has 4 stages, order 3 with an embedded order-2
solution for step control, and is L-stable and stiffly accurate, so the stiff contact
(repulsion ~ d^-(k+1), friction and damping up to 1e10 Pa s/m, relaxing in
microseconds) is damped rather than resolved.  The mechanical unknowns (q, qdot) are
treated implicitly; the relaxed shape and the energy integrals ride along explicitly
(a W-method keeps its order with such a partial Jacobian, and with any matrix).  The
matrix (:mod:`jacobian`) is the contact part, exact and fresh every step, plus the
smooth contact-free part by finite differences, refreshed every SMOOTH_REFRESH steps.
Since qdot = v exactly, the linear systems reduce to ndof x ndof (see advance_body).

A step is rejected and retried smaller when the error estimate exceeds the tolerance,
when its energy balance does not close (below), when any stage would put a boundary
point at d <= 0 (or chi <= 0), or when anything becomes non-finite.

Error weights: the mechanical state relative to its size and to absolute scales
(:func:`absolute_tolerances`); the two energy integrals relative to the step's own
increment (never their running total, which grows without bound), and their difference
work - dissipation, in which mu_v |X|^2 cancels, likewise.  The energy test: the step's
defect  E(y1) - E(y0) - dW + dD  (E = K + U + Phi + W_contact) may be at most
:func:`energy_step_tolerance` x sqrt(h) if positive (energy created), LOSS_FACTOR x that
if negative.  Without it the local errors, each within the tolerance, add up over the
envs' many short steps to a systematic gain or loss (up to +6 % / -22 % of the
mechanical energy per episode at tol 1e-3, benchmarks/energy_audit.py).

A body that cannot go on gets a status code; it never returns garbage.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.drives import MODE_COUPLE, drive_mode
from contractile_gym.physics.model.dynamics import INADMISSIBLE, evaluate
from contractile_gym.physics.model.observation import stored_energy
from contractile_gym.physics.solver.borrow import borrowed
from contractile_gym.physics.solver.jacobian import contact_free, contact_jacobian, smooth_jacobian

GAMMA = 0.435866521508459
ALPHA = np.array((
    (0.0, 0.0, 0.0),
    (0.87173304301691801, 0.0, 0.0),
    (0.84457060015369423, -0.11299064236484185, 0.0),
    (0.0, 0.0, 1.0),
))
GAMMAS = np.array((
    (0.0, 0.0, 0.0),
    (-0.87173304301691801, 0.0, 0.0),
    (-0.90338057013044082, 0.054180672388095326, 0.0),
    (0.24212380706095346, -1.2232505839045147, 0.54526025533510214),
))
B = np.array((0.24212380706095346, -1.2232505839045147, 1.5452602553351020, 0.435866521508459))
B_HAT = np.array((0.37810903145819369, -0.096042292212423178, 0.5, 0.2179332607542295))
C = np.array((0.0, 0.87173304301691801, 0.73157995778885238, 1.0))

SAFETY = 0.9
GROW_MAX = 5.0
SHRINK_MIN = 0.2
INADMISSIBLE_SHRINK = 0.25
H_MIN = 1e-14
# The step matrix S = I - hg Jv - hg^2 Jq (see advance_body) needs a Jacobian part only where
# it is not negligible there: a part whose entries add at most MATRIX_NEGLIGIBLE to any row
# of S changes the step by about that much, and a W-method keeps its order with any matrix.
# At the envs' steps (~1e-4 s, ~80 per control step since the energy test) the contact part
# is negligible in flight and the smooth part in the short steps of an impact.
MATRIX_NEGLIGIBLE = 1e-3
SMOOTH_REFRESH = 20  # accepted steps between refreshes of the smooth part of the Jacobian...
SMOOTH_REFRESH_MAX = 400  # ... where it matters at the step size; and at the latest
SMOOTH_FORCE = SMOOTH_REFRESH_MAX  # a jac_age that forces a refresh (new body, changed mass)
# the contact part's bound (contact_weight) against its true row sums: within 0.1-0.2x on
# the envs' disk over 300 random steps, from the inertia of the shape coordinates (~m R^2 / 4)
CONTACT_WEIGHT_FACTOR = 16.0
# step control by the energy balance (see energy_step_tolerance), set by the audit of the
# envs' action patterns (benchmarks/energy_audit.py, tol 1e-3).  A bound x h (a power,
# ENERGY_RATE 0.5 of the weight times the contact velocity: +2.8e-4 / -2.1e-3 of every
# episode's mechanical energy) spends most steps in impacts, whose defects are short and of
# either sign; x sqrt(h) moves the budget there from the smooth stretches: 21 % fewer steps
# over the audit's worst patterns, with their residuals within 0.3x / 1.4x of those of x h
# (docs/speed_history.md, "Where the steps go")
ENERGY_STEP = 0.1
LOSS_FACTOR = 2.0  # energy a step may lose, in units of what it may create
ENERGY_MIN_STEP = 1e-6  # s; shorter steps are not refused by the energy test
ROUNDOFF = 1e-14  # relative round-off allowed in a step's energy balance (~50 ulp)

# columns of a body's step counters (BodyBatch.counters): what the step control did
COUNT_ACCEPTED = 0
COUNT_REJECTED = 1
COUNT_ENERGY_LIMITED = 2  # accepted steps whose next size the energy test set
COUNT_ENERGY_REJECTED = 3  # rejections by the energy test alone (the error test passed)
N_COUNTERS = 4


@njit(cache=True, error_model="numpy")
def _lu_factor(a, piv, n):
    """In-place LU with partial pivoting of the leading n x n block; False if singular."""
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        if not big > 0.0:
            return False
        piv[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        for i in range(k + 1, n):
            a[i, k] /= a[k, k]
            for j in range(k + 1, n):
                a[i, j] -= a[i, k] * a[k, j]
    return True


@njit(cache=True, error_model="numpy")
def _lu_solve(a, piv, n, b):
    """Solve with :func:`_lu_factor`'s result in place of b."""
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    # each sum in a local: a and b may share memory as far as the compiler knows, so
    # b[i] -= ... would store and reload b[i] every term (same operations, same order)
    for i in range(n):
        acc = b[i]
        for j in range(i):
            acc -= a[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * b[j]
        b[i] = acc / a[i, i]


@njit(cache=True, error_model="numpy")
def absolute_tolerances(prm, iprm, tol, atol):
    """Per-component absolute tolerances, scaled by the contact length d0.

    Positions are resolved relative to d0 (the contact scale), shape coordinates
    relative to d0 / R (R = half the body size: a shape error e moves the boundary by
    about R e, so both move it by about tol d0), velocities relative to sqrt(|g| d0),
    energies to m |g| d0.
    """
    d0 = prm[layout.P_D0]
    size = 0.5 * prm[layout.P_LENGTH]
    g = math.sqrt(prm[layout.P_GX] ** 2 + prm[layout.P_GY] ** 2)
    vs = math.sqrt(g * d0) if g > 0.0 else d0
    es = prm[layout.P_MASS] * (g * d0 + vs * vs)
    for i in range(2):
        atol[layout.Q_X + i] = tol * d0
        atol[layout.V_X + i] = tol * vs
    for i in range(3):
        atol[layout.Q_TH + i] = tol * d0 / size
        atol[layout.V_TH + i] = tol * vs / size
        atol[layout.G_TH + i] = tol * d0 / size
    atol[layout.Z_DISSIPATED] = tol * es
    atol[layout.Z_WORK] = tol * es


@njit(cache=True, error_model="numpy")
def energy_step_tolerance(prm, tol):
    """c (J per m depth per sqrt(s)): a step of h may create at most c sqrt(h) of energy.

    c sqrt(h) = ENERGY_STEP x sqrt(tol x 1e-3) x E_s x sqrt(h / t_s), with E_s = m |g| d0
    (lifting the body through the contact layer) and t_s = sqrt(d0 / |g|) (falling
    through it); a step may lose LOSS_FACTOR x as much.  For the envs' disk at tol 1e-3:
    6.2e-4 J x sqrt(h / 14 ms), i.e. 0.33 W at h = 0.25 ms, 1.7 W at 10 us.
    Why sqrt(h): a bound x h (a power) bounds a run's residual by its duration but makes
    short steps pay most (the defect of an order-3 step ~ C h^4, so h ~ C^(-1/3)); a bound
    per step would minimise the steps for a given total (h ~ C^(-1/4)) but lets a run of
    tiny steps add up without bound.  x sqrt(h) is between: the allowed rate grows only as
    h^(-1/2) in the short steps of an impact, whose defects are of either sign.
    The sqrt(tol): at tight tolerances the ordinary error test already holds the
    balance (~tol^0.75), a bound linear in tol would only add steps there.
    """
    tol_e = math.sqrt(tol * 1e-3)
    g = math.sqrt(prm[layout.P_GX] ** 2 + prm[layout.P_GY] ** 2)
    d0 = prm[layout.P_D0]
    if g > 0.0:  # E_s / sqrt(t_s) = m |g| d0 (|g| / d0)^(1/4)
        return ENERGY_STEP * tol_e * prm[layout.P_MASS] * g * d0 * math.sqrt(math.sqrt(g / d0))
    # no gravity: the scales of absolute_tolerances (velocity d0 per second, t_s = 1 s)
    return ENERGY_STEP * tol_e * prm[layout.P_MASS] * d0 * d0


def global_error_estimate(prm, state, tol: float, duration: float) -> np.ndarray:
    """Stated bound on the global error of each state component after ``duration`` s.

    10 x (atol + tol |y|) per simulated second, measured on the paper's stiffest
    well-conditioned runs (Fig. 4 with friction, a couple-driven soft body), where
    tol vs tol/2 differ by at most 3 x (atol + tol |y|) after 1 s.  Runs with repeated
    small hops (the Fig. 9 crawler) are sensitive to perturbations: there the
    difference grows to ~1e3-1e4 x this scale within 1 s, from the physics, not the
    stepper.
    """
    atol = np.empty(layout.NY)
    absolute_tolerances(prm, np.zeros(layout.NI, np.int64), tol, atol)
    return 10.0 * (atol + tol * np.abs(state)) * max(duration, 1.0)


@njit(cache=True, error_model="numpy")
def _finite(v, n):
    for i in range(n):
        if not math.isfinite(v[i]):
            return False
    return True


@njit(cache=True, error_model="numpy")
def matrix_weight(jac, hg, ndof):
    """Largest row sum of |hg Jv| + |hg^2 Jq|: what a Jacobian part adds to the step matrix."""
    big = 0.0
    for i in range(ndof):
        acc = 0.0
        for j in range(ndof):
            acc += hg * hg * abs(jac[i, j]) + hg * abs(jac[i, ndof + j])
        big = max(big, acc)
    return big


@njit(cache=True, error_model="numpy")
def contact_weight(y, prm, iprm, moments, hg):
    """Upper estimate of :func:`matrix_weight` of the contact part, from y's moments.

    Every field is a power d^-nu of the distance, so its position derivative is at most
    nu / dmin times the field (repulsion, adhesion; damping and friction times the boundary
    velocity), and its velocity derivative is the damping and friction coefficient itself.
    A few multiply-adds instead of the moment derivatives of :func:`contact_jacobian`.
    """
    dmin, m_rep, m_adh, m_damp, m_fric = moments
    stiff = ((prm[layout.P_ALPHA_R] + prm[layout.P_BETA_R]) * iprm[layout.I_NU_R] * m_rep[0]
             + prm[layout.P_BETA_A] * iprm[layout.I_NU_A] * m_adh[0]) / dmin
    damp_d = prm[layout.P_BETA_D] * m_damp[0]
    damp_f = prm[layout.P_BETA_F] * m_fric[0]
    # boundary speed: translation plus the shape rates times the body size
    speed = (abs(y[layout.V_X]) + abs(y[layout.V_Y]) + prm[layout.P_LENGTH] * (
        abs(y[layout.V_TH]) + abs(y[layout.V_KA]) + abs(y[layout.V_CH])))
    slope = (iprm[layout.I_NU_D] * damp_d + iprm[layout.I_NU_F] * damp_f) * speed / dmin
    return CONTACT_WEIGHT_FACTOR * (hg * hg * (stiff + slope) + hg * (damp_d + damp_f)) / (
        prm[layout.P_MASS])


# advance_body's scratch for the largest body (ndof = NQ): 11 state rows, two Jacobians,
# the Schur complement, 4 vectors and a parameter row
WORK_SIZE = (11 * layout.NY + 2 * layout.NQ * 2 * layout.NQ + layout.NQ * layout.NQ
             + 4 * layout.NQ + layout.NP)


@njit(cache=True, error_model="numpy", inline="always")
def scratch():
    """Zeroed scratch arrays ``(work, piv)`` for one call of :func:`advance_body`."""
    return np.zeros(WORK_SIZE), np.zeros(layout.NQ, np.int64)


@njit(cache=True, error_model="numpy")
def zero_jacobian(jac, ndof):
    for i in range(ndof):
        for j in range(2 * ndof):
            jac[i, j] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def scratch_views(buf, ndof):
    """advance_body's scratch arrays, as views of one buffer (:func:`scratch`)."""
    ny = layout.NY
    nj = ndof * 2 * ndof
    k = buf[:4 * ny].reshape((4, ny))  # stage increments
    yst = buf[4 * ny:5 * ny]  # stage value
    f = buf[5 * ny:6 * ny]
    f0 = buf[6 * ny:7 * ny]  # dy/dt at y
    ynew = buf[7 * ny:8 * ny]
    fs0 = buf[8 * ny:9 * ny]  # scratch of the smooth Jacobian
    fs = buf[9 * ny:10 * ny]
    atol = buf[10 * ny:11 * ny]
    o = 11 * ny
    jac = buf[o:o + nj].reshape((ndof, 2 * ndof))  # d(accelerations)/d(q, qdot)
    jac_contact = buf[o + nj:o + 2 * nj].reshape((ndof, 2 * ndof))
    o += 2 * nj
    smat = buf[o:o + ndof * ndof].reshape((ndof, ndof))  # Schur complement, LU-factored
    o += ndof * ndof
    lin = buf[o:o + 4 * ndof].reshape((4, ndof))  # uq, uv, rq, rv of a stage's solve
    o += 4 * ndof
    prm_free = buf[o:o + layout.NP]  # for the smooth Jacobian (filled when it is refreshed)
    return k, yst, f, f0, ynew, fs0, fs, atol, jac, jac_contact, smat, lin, prm_free


@njit(cache=True, error_model="numpy", inline="always")
def energy_magnitude(prm, iprm):
    """Magnitude of the terms summed in the energy (2 c1 vol |F|^2 ~ 4 c1 vol): round-off."""
    return 4.0 * prm[layout.P_C1] * prm[layout.P_VOL] if iprm[layout.I_RIGID] == 0 else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def begin_call(t, t_end, h, y, prm, iprm, verts, drv, tol, atol, f0):
    """What a call of the stepper does first: the absolute tolerances into ``atol``, the
    input checks, f(y) into ``f0``.  Returns ``(ok, moments, e_cur, ecap, e_mag)``: y's
    contact moments and stored energy, the energy test's bound and round-off scale."""
    absolute_tolerances(prm, iprm, tol, atol)
    if not _finite(y, layout.NY) or not (h > 0.0) or not math.isfinite(t_end):
        return False, INADMISSIBLE, 0.0, 0.0, 0.0
    moments = evaluate(t, y, prm, iprm, verts, drv, f0)
    if not moments[0] > 0.0 or not _finite(f0, layout.NY):
        return False, moments, 0.0, 0.0, 0.0
    return (True, moments, stored_energy(t, y, prm, iprm, verts, drv),
            energy_step_tolerance(prm, tol), energy_magnitude(prm, iprm))


@njit(cache=True, error_model="numpy", inline="always")
def trial_step(t, t_end, h):
    """(hh, last, hg): the step to try from t, whether it ends the call, and hh gamma."""
    hh = h
    last = t + hh >= t_end
    if last:
        hh = t_end - t
    return hh, last, hh * GAMMA


@njit(cache=True, error_model="numpy", inline="always")
def refresh_smooth_part(t, y, prm, iprm, verts, drv, hg, ndof, jac_smooth, smooth_age,
                        prm_free, fs0, yst, fs):
    """The smooth part of the Jacobian at y, recomputed where it is due."""
    age = smooth_age[0]
    if age >= SMOOTH_REFRESH_MAX or (
            age >= SMOOTH_REFRESH
            and matrix_weight(jac_smooth, hg, ndof) >= MATRIX_NEGLIGIBLE):
        contact_free(prm, prm_free)
        if evaluate(t, y, prm_free, iprm, verts, drv, fs0)[0] > 0.0:
            smooth_jacobian(t, y, fs0, prm_free, iprm, verts, drv, ndof, yst, fs,
                            jac_smooth)
        smooth_age[0] = 0


@njit(cache=True, error_model="numpy", inline="always")
def contact_negligible(y, prm, iprm, moments, hg):
    """Whether the contact part may be left out of the step matrix (in flight)."""
    return contact_weight(y, prm, iprm, moments, hg) < MATRIX_NEGLIGIBLE


@njit(cache=True, error_model="numpy", inline="always")
def sum_of_parts(jac_contact, jac_smooth, ndof, jac):
    for i in range(ndof):
        for j in range(2 * ndof):
            jac[i, j] = jac_contact[i, j] + jac_smooth[i, j]


@njit(cache=True, error_model="numpy", inline="always")
def refresh_jacobian(t, y, prm, iprm, verts, drv, moments, hg, ndof, jac_smooth, smooth_age,
                     jac, jac_contact, prm_free, fs0, yst, fs):
    """The step matrix's Jacobian at y (its smooth part refreshed where due); False if the
    contact part is not finite."""
    ok = True
    refresh_smooth_part(t, y, prm, iprm, verts, drv, hg, ndof, jac_smooth, smooth_age,
                        prm_free, fs0, yst, fs)
    if contact_negligible(y, prm, iprm, moments, hg):
        zero_jacobian(jac_contact, ndof)  # in flight: the fields are too weak to matter
    else:
        ok = contact_jacobian(y, prm, iprm, verts, moments, ndof, jac_contact)
    sum_of_parts(jac_contact, jac_smooth, ndof, jac)
    return ok


@njit(cache=True, error_model="numpy", inline="always")
def factor_step_matrix(jac, smat, piv, hg, ndof):
    """S = I - hg Jv - hg^2 Jq, LU-factored in place; False if singular."""
    for i in range(ndof):
        for j in range(ndof):
            smat[i, j] = ((1.0 if i == j else 0.0) - hg * jac[i, ndof + j]
                          - hg * hg * jac[i, j])
    return _lu_factor(smat, piv, ndof)


@njit(cache=True, error_model="numpy", inline="always")
def stage_value(s, y, k, yst):
    """Y_s = y + sum_j alpha_sj k_j."""
    for i in range(layout.NY):
        acc = y[i]
        for j in range(s):
            acc += ALPHA[s, j] * k[j, i]
        yst[i] = acc


@njit(cache=True, error_model="numpy", inline="always")
def stage_increment(s, hh, hg, f, k, jac, smat, piv, ndof, lin):
    """k_s from f = f(Y_s): (I - h gamma J) k_s = h f + h J sum_j gamma_sj k_j on (q, qdot);
    the other components (G, energy integrals) are explicit: k_s = h f."""
    uq = lin[0]
    uv = lin[1]
    rq = lin[2]
    rv = lin[3]
    for i in range(ndof):
        aq = 0.0
        av = 0.0
        for j in range(s):
            aq += GAMMAS[s, j] * k[j, layout.Q_X + i]
            av += GAMMAS[s, j] * k[j, layout.V_X + i]
        uq[i] = aq
        uv[i] = av
    for i in range(ndof):
        acc = f[layout.V_X + i]
        for j in range(ndof):
            acc += jac[i, j] * uq[j] + jac[i, ndof + j] * uv[j]
        rq[i] = hh * (f[layout.Q_X + i] + uv[i])
        rv[i] = hh * acc
    for i in range(ndof):
        acc = rv[i]
        for j in range(ndof):
            acc += hg * jac[i, j] * rq[j]
        uv[i] = acc
    _lu_solve(smat, piv, ndof, uv)
    for i in range(layout.NY):
        k[s, i] = hh * f[i]
    for i in range(ndof):
        k[s, layout.V_X + i] = uv[i]
        k[s, layout.Q_X + i] = rq[i] + hg * uv[i]


@njit(cache=True, error_model="numpy", inline="always")
def error_estimate(y, k, ynew, atol, tol, couple):
    """ynew = the order-3 solution; returns the weighted norm of its error estimate."""
    err = 0.0
    e_net = 0.0
    for i in range(layout.NY):
        acc = y[i]
        e = 0.0
        for s in range(4):
            acc += B[s] * k[s, i]
            e += (B[s] - B_HAT[s]) * k[s, i]
        ynew[i] = acc
        if i >= layout.G_TH and i <= layout.G_CH and not couple:
            continue
        if i == layout.Z_DISSIPATED or i == layout.Z_WORK:
            # the energy integrals: relative to this step's increment, never to
            # the running total (which would let their error grow with it)
            err = max(err, abs(e) / (atol[i] + tol * abs(acc - y[i])))
            e_net += e if i == layout.Z_WORK else -e
            continue
        err = max(err, abs(e) / (atol[i] + tol * max(abs(y[i]), abs(acc))))
    # work - dissipation, what the balance sees: mu_v |X|^2 is in both and
    # cancels there, so it must not loosen this test
    d_net = (ynew[layout.Z_WORK] - y[layout.Z_WORK]) - (
        ynew[layout.Z_DISSIPATED] - y[layout.Z_DISSIPATED])
    return max(err, abs(e_net) / (atol[layout.Z_WORK] + tol * abs(d_net)))


@njit(cache=True, error_model="numpy", inline="always")
def energy_error(err, e_new, e_cur, y, ynew, hh, ecap, e_mag):
    """err raised to the step's energy test where that is stricter (see the module doc)."""
    d_w = ynew[layout.Z_WORK] - y[layout.Z_WORK]
    d_d = ynew[layout.Z_DISSIPATED] - y[layout.Z_DISSIPATED]
    defect = e_new - e_cur - d_w + d_d
    # round-off of the energy and of the running integrals (large in couple
    # mode): without it a fast transient could drive h to underflow
    floor = ROUNDOFF * (abs(e_new) + abs(e_cur) + e_mag + abs(ynew[layout.Z_WORK])
                        + abs(ynew[layout.Z_DISSIPATED]))
    # energy created is held to ecap sqrt(h); energy lost (the damping of stiff
    # contact modes a large L-stable step does not resolve) to LOSS_FACTOR x
    cap = ecap * math.sqrt(hh) + floor
    err_e = max(defect, -defect / LOSS_FACTOR) / cap
    # below ENERGY_MIN_STEP the step resolves the contact's own relaxation;
    # there the ordinary error test alone decides (no underflow spiral)
    if hh > ENERGY_MIN_STEP or err_e <= 1.0:
        return max(err, err_e)
    return err


@njit(cache=True, error_model="numpy", inline="always")
def accepted_step(err, hh, h, last, just_rejected):
    """The next trial step after an accepted one."""
    fac = GROW_MAX if err == 0.0 else min(GROW_MAX, SAFETY * err ** (-1.0 / 3.0))
    if just_rejected:
        fac = min(fac, 1.0)
    if not last or fac < 1.0:
        return hh * max(SHRINK_MIN, fac)
    return h


@njit(cache=True, error_model="numpy", inline="always")
def rejected_step(ok, err, hh):
    """The step to retry with after a rejection (a quarter if the step was inadmissible)."""
    if ok:
        return hh * max(SHRINK_MIN, min(1.0, SAFETY * err ** (-1.0 / 3.0)))
    return hh * INADMISSIBLE_SHRINK


@njit(cache=True, error_model="numpy")
def advance_body(t, t_end, y, prm, iprm, verts, drv, tol, h, max_steps, counters,
                 jac_smooth, smooth_age, work, piv):
    """Advance one body's state row ``y`` in place from t to t_end.

    ``h`` is the first trial step (the last accepted step of a previous call).
    Returns ``(t_reached, h_next, status)``; ``counters`` (N_COUNTERS) adds the accepted
    and rejected steps, and of them those the energy test decided (COUNT_*).
    ``jac_smooth`` (NQ, 2 NQ) carries the smooth part of the Jacobian from call to call;
    ``smooth_age[0]`` counts the accepted steps since it was computed (set it to
    SMOOTH_FORCE to force a refresh).  ``work`` (WORK_SIZE, zeros) and ``piv`` (NQ,
    int64) are scratch (:func:`scratch`), held by the caller for the call.

    With J = [[0, I], [Jq, Jv]] (qdot = v exactly), each stage's linear system
    (I - h gamma J) k = r reduces to the ndof x ndof Schur complement
    S = I - h gamma Jv - (h gamma)^2 Jq:  S k_v = r_v + h gamma Jq r_q,  k_q = r_q + h gamma k_v.
    The lane stepper (lane_stepper.py) takes the same steps with the same functions.
    """
    # the scratch and counters are written without bounds checks: too short is bad input
    if (work.shape[0] < WORK_SIZE or piv.shape[0] < layout.NQ
            or counters.shape[0] < N_COUNTERS or smooth_age.shape[0] < 1):
        return t, h, layout.STATUS_BAD_INPUT
    # every array below is borrowed (no reference counting in the calls; see borrow.py):
    # the caller holds the arguments for the whole call
    y = borrowed(y)
    prm = borrowed(prm)
    iprm = borrowed(iprm)
    verts = borrowed(verts)
    drv = borrowed(drv)
    counters = borrowed(counters)
    jac_smooth = borrowed(jac_smooth)
    smooth_age = borrowed(smooth_age)
    buf = borrowed(work)
    piv = borrowed(piv)
    ny = layout.NY
    ndof = 3 if iprm[layout.I_RIGID] == 1 else 5
    k, yst, f, f0, ynew, fs0, fs, atol, jac, jac_contact, smat, lin, prm_free = scratch_views(
        buf, ndof)
    ok, moments, e_cur, ecap, e_mag = begin_call(t, t_end, h, y, prm, iprm, verts, drv, tol,
                                                 atol, f0)
    if not ok:
        return t, h, layout.STATUS_BAD_INPUT
    couple = drive_mode(iprm[layout.I_DRIVE]) == MODE_COUPLE

    steps = 0
    just_rejected = False  # no growth right after a rejection (avoids accept/reject cycles)
    fresh = False  # jac is up to date for y
    while t < t_end:
        if steps >= max_steps:
            return t, h, layout.STATUS_TOO_MANY_STEPS
        if h < H_MIN * max(1.0, abs(t)):
            return t, h, layout.STATUS_STEP_TOO_SMALL
        hh, last, hg = trial_step(t, t_end, h)
        ok = True
        if not fresh:
            ok = refresh_jacobian(t, y, prm, iprm, verts, drv, moments, hg, ndof, jac_smooth,
                                  smooth_age, jac, jac_contact, prm_free, fs0, yst, fs)
            fresh = ok
        if ok:
            ok = factor_step_matrix(jac, smat, piv, hg, ndof)
        if ok:
            for s in range(4):
                # stage value and its derivative (stage 0 reuses f(y))
                if s == 0:
                    for i in range(ny):
                        f[i] = f0[i]
                else:
                    stage_value(s, y, k, yst)
                    if not evaluate(t + C[s] * hh, yst, prm, iprm, verts, drv, f)[0] > 0.0:
                        ok = False
                        break
                    if not _finite(f, ny):
                        ok = False
                        break
                stage_increment(s, hh, hg, f, k, jac, smat, piv, ndof, lin)
        err = math.inf
        err_error_test = math.inf  # err before the energy test (for the counters)
        if ok:
            err = error_estimate(y, k, ynew, atol, tol, couple)
            ok = math.isfinite(err)
        if ok and err <= 1.0:
            # the accepted state must be admissible too; its derivative starts the next step
            new_moments = evaluate(t + hh, ynew, prm, iprm, verts, drv, f)
            ok = new_moments[0] > 0.0 and _finite(f, ny)
            e_new = e_cur
            err_error_test = err
            if ok:
                e_new = stored_energy(t + hh, ynew, prm, iprm, verts, drv)
                ok = math.isfinite(e_new)
            if ok:
                err = energy_error(err, e_new, e_cur, y, ynew, hh, ecap, e_mag)
            if ok and err <= 1.0:
                moments = new_moments
                e_cur = e_new
                fresh = False
                smooth_age[0] += 1
                t = t_end if last else t + hh
                for i in range(ny):
                    y[i] = ynew[i]
                    f0[i] = f[i]
                steps += 1
                counters[COUNT_ACCEPTED] += 1
                if err > err_error_test:
                    counters[COUNT_ENERGY_LIMITED] += 1
                h = accepted_step(err, hh, h, last, just_rejected)
                just_rejected = False
                continue
        counters[COUNT_REJECTED] += 1
        if ok and err_error_test <= 1.0:
            counters[COUNT_ENERGY_REJECTED] += 1
        just_rejected = True
        h = rejected_step(ok, err, hh)
    return t, h, layout.STATUS_OK
