"""Compiled: the observation vector and the task-independent terms of a step.

Works on whole batches (a leading body axis), so the single environment (one body) and
the native vector environment (N bodies) run exactly the same arithmetic.  It reads the
core's public rows (:mod:`contractile_gym.physics.model.layout`: state, observation rows) and
fills the step terms ``T_*``; the task's own reward kernel completes ``T_REWARD``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from contractile_gym.physics.model import actuation, layout

# observation bounds (finite, generous): values beyond are clipped (documented)
BOUND_POSITION = 1.0e4  # x (m)
BOUND_HEIGHT = 1.0e3  # y, clearance (m)
BOUND_MATRIX = 1.0e2  # P, G entries
BOUND_RATE = 1.0e4  # dP/dt entries (1/s)
BOUND_VELOCITY = 1.0e3  # barycenter velocity (m/s)


@njit(cache=True, error_model="numpy", inline="always")
def _clip(v, lo, hi):
    if not math.isfinite(v):
        return 0.0
    return min(hi, max(lo, v))


@njit(cache=True, error_model="numpy")
def features(rows, state, prev, reset_ref, active, include_x, w, scale, factors,
             rest_clearance, obs_out, terms_out):
    """Observation vectors (float32, clipped to their bounds) and the common step terms.

    ``rows`` are BodyBatch.observe() rows, ``prev`` (N, 3) holds x, y and the actuator
    work at the start of the step (updated in place to the current values), ``scale`` and
    ``factors`` the actuation's factors (physics.actuation), ``reset_ref``
    (N, layout.NR) the values at the reset and the running energy scale (updated).  Only
    the ``active`` bodies are computed.  ``T_REWARD`` is left for the task's reward.
    """
    for b in range(rows.shape[0]):
        if not active[b]:
            continue
        o = rows[b]
        y = state[b]
        dt = w[layout.W_DT]
        x = y[layout.Q_X]
        h = y[layout.Q_Y]
        vx_step = (x - prev[b, 0]) / dt
        vy_step = (h - prev[b, 1]) / dt
        power = (o[layout.O_WORK] - prev[b, 2]) / dt
        prev[b, 0] = x
        prev[b, 1] = h
        prev[b, 2] = o[layout.O_WORK]
        clearance = o[layout.O_MIN_DISTANCE]
        cost_power = abs(power) if w[layout.W_ABS_POWER] != 0.0 else max(power, 0.0)
        t = terms_out[b]
        t[layout.T_X] = x
        t[layout.T_Y] = h
        t[layout.T_VX] = y[layout.V_X]
        t[layout.T_VY] = y[layout.V_Y]
        t[layout.T_X_VELOCITY] = vx_step
        t[layout.T_Y_VELOCITY] = vy_step
        t[layout.T_CLEARANCE] = clearance
        t[layout.T_POWER] = power
        t[layout.T_ENERGY] = (o[layout.O_KINETIC] + o[layout.O_GRAVITY] + o[layout.O_ELASTIC]
                              + o[layout.O_CONTACT])
        t[layout.T_REST_CLEARANCE] = rest_clearance[b]
        t[layout.T_REWARD_CTRL] = -w[layout.W_CTRL] * cost_power / w[layout.W_WEIGHT]
        t[layout.T_REWARD] = 0.0
        t[layout.T_DRIVE_SCALE] = scale[b]
        t[layout.T_COUPLE_SCALE] = factors[b, actuation.FACTOR_COUPLE]
        t[layout.T_POWER_SCALE] = factors[b, actuation.FACTOR_POWER]
        # the energy balance since the reset, in J per m: energy - energy0 + dissipated -
        # work is the integrator's residual, against the largest mechanical energy held
        ref = reset_ref[b]
        held = (o[layout.O_KINETIC] + abs(o[layout.O_GRAVITY] - ref[layout.R_GRAVITY])
                + o[layout.O_ELASTIC] + abs(o[layout.O_CONTACT] - ref[layout.R_CONTACT]))
        ref[layout.R_SCALE] = max(ref[layout.R_SCALE], held)
        t[layout.T_DISSIPATED] = o[layout.O_DISSIPATED] - ref[layout.R_DISSIPATED]
        t[layout.T_WORK] = o[layout.O_WORK] - ref[layout.R_WORK]
        t[layout.T_ENERGY_SCALE] = ref[layout.R_SCALE]
        for j in range(layout.NT):
            if not math.isfinite(t[j]):
                t[j] = 0.0
        v = obs_out[b]
        k = 0
        if include_x:
            v[0] = _clip(x, -BOUND_POSITION, BOUND_POSITION)
            k = 1
        v[k] = _clip(h, -BOUND_HEIGHT, BOUND_HEIGHT)
        for i in range(4):
            v[k + 1 + i] = _clip(o[layout.O_P + i], -BOUND_MATRIX, BOUND_MATRIX)
            v[k + 5 + i] = _clip(o[layout.O_PDOT + i], -BOUND_RATE, BOUND_RATE)
            v[k + 9 + i] = _clip(o[layout.O_G + i], -BOUND_MATRIX, BOUND_MATRIX)
        v[k + 13] = _clip(y[layout.V_X], -BOUND_VELOCITY, BOUND_VELOCITY)
        v[k + 14] = _clip(y[layout.V_Y], -BOUND_VELOCITY, BOUND_VELOCITY)
        v[k + 15] = _clip(clearance, 0.0, BOUND_HEIGHT)


def observation_bounds(include_x: bool, extras=()) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 arrays of the observation vector; ``extras`` are the task's
    appended entries ``(name, low, high)``."""
    hi = ([BOUND_HEIGHT] + [BOUND_MATRIX] * 4 + [BOUND_RATE] * 4 + [BOUND_MATRIX] * 4
          + [BOUND_VELOCITY] * 2 + [BOUND_HEIGHT])
    lo = [-v for v in hi]
    lo[-1] = 0.0
    if include_x:
        hi = [BOUND_POSITION] + hi
        lo = [-BOUND_POSITION] + lo
    lo = lo + [low for _, low, _ in extras]
    hi = hi + [high for _, _, high in extras]
    return np.array(lo, dtype=np.float32), np.array(hi, dtype=np.float32)
