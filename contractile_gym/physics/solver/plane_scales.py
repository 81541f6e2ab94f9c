"""The plane body's scales for the step control (solver/integrator.py's rules).

The absolute tolerances of each state component, the bound of the energy test, the
weight of the contact part of the Jacobian and the round-off scale of the energy: what the
rules of the control need to know of a body, in the plane body's state layout and
parameters (model/layout.py).  solver/bodies.py hands them to the stepper for that kind.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from contractile_gym.physics.model import layout

# contact_weight's bound over-estimates the contact part's row sums (the inertia of the shape
# coordinates, ~m R^2 / 4, enters it crudely); this factor brings it back near them
CONTACT_WEIGHT_FACTOR = 16.0
# step control by the energy balance (see energy_step_tolerance), set by the audit of the
# envs' action patterns (benchmarks/energy_audit.py).  The bound grows like sqrt(h) rather
# than h: impacts, whose defects are short and of either sign, then get less of the budget
# and the smooth stretches more, which takes fewer steps for the same episode residuals
# (docs/speed_history.md)
ENERGY_STEP = 0.1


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


@njit(cache=True, error_model="numpy", inline="always")
def energy_magnitude(prm, iprm):
    """Magnitude of the terms summed in the energy (2 c1 vol |F|^2 ~ 4 c1 vol): round-off."""
    return 4.0 * prm[layout.P_C1] * prm[layout.P_VOL] if iprm[layout.I_RIGID] == 0 else 0.0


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
