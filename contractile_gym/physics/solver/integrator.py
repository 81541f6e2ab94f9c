"""Adaptive linearly implicit time stepping: the Rosenbrock-W method ROS34PW2.

ROS34PW2 (Rang & Angermann 2005) has 4 stages, order 3 with an embedded order-2
solution for step control, and is L-stable and stiffly accurate, so the stiff contact
(repulsion ~ d^-(k+1), friction and damping up to 1e10 Pa s/m, relaxing in
microseconds) is damped rather than resolved.  The mechanical unknowns (q, qdot) are
treated implicitly; the relaxed shape and the energy integrals ride along explicitly
(a W-method keeps its order with such a partial Jacobian, and with any matrix).  The
matrix (:mod:`jacobian`) is the contact part, exact and fresh every step, plus the
smooth contact-free part by finite differences, refreshed every SMOOTH_REFRESH steps.
Since qdot = v exactly, the linear systems reduce to ndof x ndof (:mod:`step_phases`).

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
envs' many short steps to a systematic gain or loss of several per cent of the mechanical
energy per episode (benchmarks/energy_audit.py).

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
from contractile_gym.physics.solver.block import (
    N_STEP_ROWS,
    ONE_LANE,
    R_MOM,
    R_T,
    R_Y,
    R_YDOT,
    S_ADM,
    S_ATOL,
    S_ERR,
    S_F0,
    S_FOK,
    S_HG,
    S_HH,
    S_JAC,
    S_OK,
    S_TL,
    S_Y0,
    S_YNEW,
    to_rows,
)
from contractile_gym.physics.solver.borrow import borrowed
from contractile_gym.physics.solver.jacobian import contact_free, contact_jacobian, smooth_jacobian
from contractile_gym.physics.solver.step_phases import (
    GAMMA,
    admissible,
    error_estimate,
    factor_step_matrix,
    stage_increment,
    stage_value,
)

SAFETY = 0.9
GROW_MAX = 5.0
SHRINK_MIN = 0.2
INADMISSIBLE_SHRINK = 0.25
H_MIN = 1e-14
# The step matrix S = I - hg Jv - hg^2 Jq (step_phases.py) needs a Jacobian part only where
# it is not negligible there: a part whose entries add at most MATRIX_NEGLIGIBLE to any row
# of S changes the step by about that much, and a W-method keeps its order with any matrix.
# At the envs' short steps the contact part is negligible in flight, and the smooth part in
# the still shorter steps of an impact.
MATRIX_NEGLIGIBLE = 1e-3
SMOOTH_REFRESH = 20  # accepted steps between refreshes of the smooth part of the Jacobian...
SMOOTH_REFRESH_MAX = 400  # ... where it matters at the step size; and at the latest
SMOOTH_FORCE = SMOOTH_REFRESH_MAX  # a jac_age that forces a refresh (new body, changed mass)
# contact_weight's bound over-estimates the contact part's row sums (the inertia of the shape
# coordinates, ~m R^2 / 4, enters it crudely); this factor brings it back near them
CONTACT_WEIGHT_FACTOR = 16.0
# step control by the energy balance (see energy_step_tolerance), set by the audit of the
# envs' action patterns (benchmarks/energy_audit.py).  The bound grows like sqrt(h) rather
# than h: impacts, whose defects are short and of either sign, then get less of the budget
# and the smooth stretches more, which takes fewer steps for the same episode residuals
# (docs/speed_history.md)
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


# advance_body's scratch: a block of width 1 (step_phases' rows), then for the Jacobian's
# refresh two state rows, the contact part (for the largest body, ndof = NQ) and a
# parameter row
WORK_SIZE = N_STEP_ROWS + 2 * layout.NY + 2 * layout.NQ * layout.NQ + layout.NP


@njit(cache=True, error_model="numpy", inline="always")
def scratch():
    """Zeroed scratch for one call of :func:`advance_body`."""
    return np.zeros(WORK_SIZE)


@njit(cache=True, error_model="numpy")
def zero_jacobian(jac, ndof):
    for i in range(ndof):
        for j in range(2 * ndof):
            jac[i, j] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def scratch_views(buf, ndof):
    """advance_body's views of its scratch (:func:`scratch`): the block, and the arrays
    the scalar functions it calls take (rows of the block where they are step data)."""
    ny = layout.NY
    nj = ndof * 2 * ndof
    block = buf[:N_STEP_ROWS]
    yst = block[R_Y:R_Y + ny]  # a stage value (or scratch of the smooth Jacobian)
    f = block[R_YDOT:R_YDOT + ny]  # dy/dt at yst or at the new state
    f0 = block[S_F0:S_F0 + ny]  # dy/dt at y
    ynew = block[S_YNEW:S_YNEW + ny]
    atol = block[S_ATOL:S_ATOL + ny]
    jac = block[S_JAC:S_JAC + nj].reshape((ndof, 2 * ndof))  # d(accelerations)/d(q, qdot)
    o = N_STEP_ROWS
    fs0 = buf[o:o + ny]  # scratch of the smooth Jacobian
    fs = buf[o + ny:o + 2 * ny]
    o += 2 * ny
    jac_contact = buf[o:o + nj].reshape((ndof, 2 * ndof))
    o += 2 * layout.NQ * layout.NQ
    prm_free = buf[o:o + layout.NP]  # for the smooth Jacobian (filled when it is refreshed)
    return block, yst, f, f0, ynew, atol, jac, jac_contact, fs0, fs, prm_free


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


@njit(cache=True, error_model="numpy", inline="always")
def _admissible(block, moments):
    """Whether the right-hand side just evaluated into the block (R_YDOT, with ``moments``)
    is admissible: step_phases.admissible at width 1."""
    block[R_MOM] = moments[0]
    admissible(ONE_LANE, block)
    return block[S_ADM] != 0.0


@njit(cache=True, error_model="numpy")
def advance_body(t, t_end, y, prm, iprm, verts, drv, tol, h, max_steps, counters,
                 jac_smooth, smooth_age, work):
    """Advance one body's state row ``y`` in place from t to t_end.

    ``h`` is the first trial step (the last accepted step of a previous call).
    Returns ``(t_reached, h_next, status)``; ``counters`` (N_COUNTERS) adds the accepted
    and rejected steps, and of them those the energy test decided (COUNT_*).
    ``jac_smooth`` (NQ, 2 NQ) carries the smooth part of the Jacobian from call to call;
    ``smooth_age[0]`` counts the accepted steps since it was computed (set it to
    SMOOTH_FORCE to force a refresh).  ``work`` (WORK_SIZE, zeros) is scratch
    (:func:`scratch`), held by the caller for the call.

    The step's phases are those of :mod:`step_phases` on a block of width 1; the lane
    stepper (speed/lane_stepper.py) runs the same phases on blocks of LANES bodies, with
    this control lane by lane.
    """
    # the scratch and counters are written without bounds checks: too short is bad input
    if (work.shape[0] < WORK_SIZE or counters.shape[0] < N_COUNTERS
            or smooth_age.shape[0] < 1):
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
    ny = layout.NY
    ndof = 3 if iprm[layout.I_RIGID] == 1 else 5
    block, yst, f, f0, ynew, atol, jac, jac_contact, fs0, fs, prm_free = scratch_views(
        buf, ndof)
    ok, moments, e_cur, ecap, e_mag = begin_call(t, t_end, h, y, prm, iprm, verts, drv, tol,
                                                 atol, f0)
    if not ok:
        return t, h, layout.STATUS_BAD_INPUT
    couple = drive_mode(iprm[layout.I_DRIVE]) == MODE_COUPLE
    to_rows(ONE_LANE, block, S_Y0, 0, y, ny)
    block[S_OK] = 1.0  # the phases' lane goes on (a failed step stops here)

    steps = 0
    just_rejected = False  # no growth right after a rejection (avoids accept/reject cycles)
    fresh = False  # jac is up to date for y
    while t < t_end:
        if steps >= max_steps:
            return t, h, layout.STATUS_TOO_MANY_STEPS
        if h < H_MIN * max(1.0, abs(t)):
            return t, h, layout.STATUS_STEP_TOO_SMALL
        hh, last, hg = trial_step(t, t_end, h)
        block[S_TL] = t
        block[S_HH] = hh
        block[S_HG] = hg
        ok = True
        if not fresh:
            ok = refresh_jacobian(t, y, prm, iprm, verts, drv, moments, hg, ndof, jac_smooth,
                                  smooth_age, jac, jac_contact, prm_free, fs0, yst, fs)
            fresh = ok
        if ok:
            factor_step_matrix(ONE_LANE, ndof, block)
            ok = block[S_FOK] != 0.0
        if ok:
            # stage 0 from f(y); then each stage value and its derivative
            stage_increment(ONE_LANE, ndof, block, 0)
            for s in range(1, 4):
                stage_value(ONE_LANE, block, s)
                if not _admissible(block, evaluate(block[R_T], yst, prm, iprm, verts, drv, f)):
                    ok = False
                    break
                stage_increment(ONE_LANE, ndof, block, s)
        err = math.inf
        err_error_test = math.inf  # err before the energy test (for the counters)
        if ok:
            error_estimate(ONE_LANE, block, tol, couple)
            err = block[S_ERR]
            ok = math.isfinite(err)
        if ok and err <= 1.0:
            # the accepted state must be admissible too; its derivative starts the next step
            new_moments = evaluate(t + hh, ynew, prm, iprm, verts, drv, f)
            ok = _admissible(block, new_moments)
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
                to_rows(ONE_LANE, block, S_Y0, 0, y, ny)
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
