"""Adaptive linearly implicit time stepping, the method: ROS34PW2 and its step control.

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

Error weights: the mechanical state relative to its size and to absolute scales (the
body's tolerances: :mod:`plane_scales` for the plane body); the two energy integrals
relative to the step's own increment (never their running total, which grows without
bound), and their difference work - dissipation, in which mu_v |X|^2 cancels, likewise.
The energy test: the step's defect  E(y1) - E(y0) - dW + dD  (E = K + U + Phi + W_contact)
may be at most c sqrt(h) if positive (energy created), LOSS_FACTOR x that if negative
(c: the body's energy step scale, ``plane_scales.energy_step_tolerance``).  Without it
the local errors, each within the tolerance, add up over the envs' many short steps to a
systematic gain or loss of several per cent of the mechanical energy per episode
(benchmarks/energy_audit.py).

The step's phases are :mod:`step_phases`; this module holds the rules of the control
(the trial step, the Jacobian's refresh, the energy test, the next step size), which the
stepper (speed/lane_stepper.py) applies to each body, lane by lane, for any kind of body
(:mod:`bodies`: each function takes the kind first).
"""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.physics.solver import bodies
from contractile_gym.physics.solver.step_phases import GAMMA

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
LOSS_FACTOR = 2.0  # energy a step may lose, in units of what it may create
ENERGY_MIN_STEP = 1e-6  # s; shorter steps are not refused by the energy test
ROUNDOFF = 1e-14  # relative round-off allowed in a step's energy balance (~50 ulp)

# how a step's energy balance is held (the kernels' ``control`` argument): by the energy
# test above, or closed by relaxation (:func:`relaxation`)
CONTROL_ENERGY_TEST = 0
CONTROL_RELAXATION = 1
CONTROLS = {"energy_test": CONTROL_ENERGY_TEST, "relaxation": CONTROL_RELAXATION}
RELAX_SPAN = 0.2  # |gamma - 1| beyond which the step is rejected instead (no root near 1)
RELAX_PROBE = 1e-3  # the secant's second point, gamma = 1 - RELAX_PROBE
RELAX_ITERATIONS = 6

# columns of a body's step counters (BodyBatch.counters): what the step control did
COUNT_ACCEPTED = 0
COUNT_REJECTED = 1
COUNT_ENERGY_LIMITED = 2  # accepted steps whose next size the energy test set
COUNT_ENERGY_REJECTED = 3  # rejections by the energy test alone (the error test passed)
N_COUNTERS = 4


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


@njit(cache=True, error_model="numpy", inline="always")
def begin_call(kind, t, t_end, h, y, prm, iprm, verts, drv, tol, atol, f0):
    """What a call of the stepper does first: the absolute tolerances into ``atol``, the
    input checks, f(y) into ``f0``.  Returns ``(ok, moments, e_cur, ecap, e_mag)``: y's
    contact moments and stored energy, the energy test's bound and round-off scale."""
    ny = bodies.state_size(kind)
    bodies.tolerances(kind, prm, iprm, tol, atol)
    if not _finite(y, ny) or not (h > 0.0) or not math.isfinite(t_end):
        return False, bodies.inadmissible(kind), 0.0, 0.0, 0.0
    moments = bodies.rhs(kind, t, y, prm, iprm, verts, drv, f0)
    if not moments[0] > 0.0 or not _finite(f0, ny):
        return False, moments, 0.0, 0.0, 0.0
    return (True, moments, bodies.energy(kind, t, y, prm, iprm, verts, drv),
            bodies.energy_step_scale(kind, prm, tol), bodies.energy_magnitude(kind, prm, iprm))


@njit(cache=True, error_model="numpy", inline="always")
def trial_step(t, t_end, h):
    """(hh, last, hg): the step to try from t, whether it ends the call, and hh gamma."""
    hh = h
    last = t + hh >= t_end
    if last:
        hh = t_end - t
    return hh, last, hh * GAMMA


@njit(cache=True, error_model="numpy", inline="always")
def refresh_smooth_part(kind, t, y, prm, iprm, verts, drv, hg, ndof, jac_smooth, smooth_age,
                        prm_free, fs0, yst, fs):
    """The smooth part of the Jacobian at y, recomputed where it is due."""
    age = smooth_age[0]
    if age >= SMOOTH_REFRESH_MAX or (
            age >= SMOOTH_REFRESH
            and matrix_weight(jac_smooth, hg, ndof) >= MATRIX_NEGLIGIBLE):
        bodies.contact_free(kind, prm, prm_free)
        if bodies.rhs(kind, t, y, prm_free, iprm, verts, drv, fs0)[0] > 0.0:
            bodies.smooth_jacobian(kind, t, y, fs0, prm_free, iprm, verts, drv, ndof, yst, fs,
                                   jac_smooth)
        smooth_age[0] = 0


@njit(cache=True, error_model="numpy", inline="always")
def contact_negligible(kind, y, prm, iprm, moments, hg):
    """Whether the contact part may be left out of the step matrix (in flight)."""
    return bodies.contact_weight(kind, y, prm, iprm, moments, hg) < MATRIX_NEGLIGIBLE


@njit(cache=True, error_model="numpy", inline="always")
def energy_error(kind, err, e_new, e_cur, y, ynew, hh, ecap, e_mag):
    """err raised to the step's energy test where that is stricter (see the module doc)."""
    zw = bodies.work_row(kind)
    zd = bodies.dissipated_row(kind)
    d_w = ynew[zw] - y[zw]
    d_d = ynew[zd] - y[zd]
    defect = e_new - e_cur - d_w + d_d
    # round-off of the energy and of the running integrals (large in couple
    # mode): without it a fast transient could drive h to underflow
    floor = ROUNDOFF * (abs(e_new) + abs(e_cur) + e_mag + abs(ynew[zw]) + abs(ynew[zd]))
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
def relaxed_state(kind, y, ynew, gamma, out):
    """y + gamma (ynew - y) into ``out`` (which may be ynew)."""
    for i in range(bodies.state_size(kind)):
        out[i] = y[i] + gamma * (ynew[i] - y[i])


@njit(cache=True, error_model="numpy", inline="always")
def relaxed_time(t, hh, gamma, t_end, last):
    """Where a relaxed step ends: t + gamma hh; the call's end for its last step (there the
    state is y + gamma D at t + hh: the 'fixed time' variant, one order lower for that one
    step).  NaN where a step that was not the last would reach the end (the caller rejects
    it: rare, gamma > 1 within RELAX_SPAN of a step just short of the end)."""
    if last:
        return t_end
    t_new = t + gamma * hh
    return t_new if t_new < t_end else math.nan


@njit(cache=True, error_model="numpy", inline="always")
def admissible_rhs(kind, moments, f):
    """Whether a right-hand side evaluated alone is admissible (step_phases.admissible)."""
    return moments[0] > 0.0 and _finite(f, bodies.state_size(kind))


@njit(cache=True, error_model="numpy")
def relaxation(kind, t, hh, y, ynew, e_cur, e_new, prm, iprm, verts, drv, e_mag, fixed_time,
               ytrial):
    """(ok, gamma, E(y + gamma D)): the relaxation of the step D = ynew - y (Ketcheson 2019;
    Ranocha, Loczi & Ketcheson 2020 for dissipative balances), the gamma near 1 with

        E(y + gamma D) - E(y) = gamma (dW - dD),

    the step's energy balance closed exactly (dW, dD: the increments of the work and
    dissipation integrals, which scale with gamma too).  Found by the secant method on
    g(gamma) = (E(y + gamma D) - E(y)) / gamma - (dW - dD) from gamma = 1 (where g is the
    step's defect) and 1 - RELAX_PROBE, to the round-off of the energy.  Not ok: the step
    books negative dissipation, or no root within RELAX_SPAN of 1 (the caller rejects the
    step; one shorter than ENERGY_MIN_STEP is taken as it is).  The state at gamma is
    evaluated at time t + gamma hh, or with ``fixed_time`` (the call's last step, which
    must end on its end) at t + hh; ``ytrial`` is scratch."""
    ok, gamma, e = _relaxation(kind, t, hh, y, ynew, e_cur, e_new, prm, iprm, verts, drv,
                               e_mag, fixed_time, ytrial)
    # below ENERGY_MIN_STEP the step resolves the contact's own relaxation: as the energy
    # test does there, the step is taken as it is (no underflow spiral)
    if not ok and hh <= ENERGY_MIN_STEP:
        return True, 1.0, e_new
    return ok, gamma, e


@njit(cache=True, error_model="numpy", inline="always")
def _relaxation(kind, t, hh, y, ynew, e_cur, e_new, prm, iprm, verts, drv, e_mag, fixed_time,
                ytrial):
    zw = bodies.work_row(kind)
    zd = bodies.dissipated_row(kind)
    d_w = ynew[zw] - y[zw]
    d_d = ynew[zd] - y[zd]
    floor = ROUNDOFF * (abs(e_new) + abs(e_cur) + e_mag + abs(ynew[zw]) + abs(ynew[zd]))
    if d_d < -floor:
        return False, 1.0, e_new  # dissipation cannot be negative: no creation, strictly
    g1 = e_new - e_cur - (d_w - d_d)
    if abs(g1) <= floor:
        return True, 1.0, e_new
    gamma1 = 1.0
    gamma0 = 1.0 - RELAX_PROBE
    relaxed_state(kind, y, ynew, gamma0, ytrial)
    e0 = bodies.energy(kind, t + (1.0 if fixed_time else gamma0) * hh, ytrial, prm, iprm, verts,
                       drv)
    g0 = (e0 - e_cur) / gamma0 - (d_w - d_d)
    for _ in range(RELAX_ITERATIONS):
        if not (math.isfinite(g0) and g0 != g1):
            return False, 1.0, e_new
        gamma = gamma1 - g1 * (gamma1 - gamma0) / (g1 - g0)
        if not abs(gamma - 1.0) <= RELAX_SPAN:
            return False, 1.0, e_new
        relaxed_state(kind, y, ynew, gamma, ytrial)
        e = bodies.energy(kind, t + (1.0 if fixed_time else gamma) * hh, ytrial, prm, iprm,
                          verts, drv)
        g = (e - e_cur) / gamma - (d_w - d_d)
        if abs(g) * gamma <= floor:
            return True, gamma, e
        gamma0, g0 = gamma1, g1
        gamma1, g1 = gamma, g
    return False, 1.0, e_new
