"""Compiled helpers of the environments: state -> observations and reward terms.

Both work on whole batches (a leading body axis), so the single environment (one body)
and the native vector environment (N bodies) run exactly the same arithmetic.  They use
only the public array layouts (:mod:`contractile_gym.physics.layout`,
:mod:`contractile_gym.physics.observation` columns), never the integrator's internals.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from contractile_gym.physics import layout

TASK_CRAWL = 0
TASK_JUMP = 1

# --- columns of the per-body "terms" array filled by ``features`` --------------------
T_X, T_Y, T_VX, T_VY = 0, 1, 2, 3  # barycenter position and velocity (end of the step)
T_X_VELOCITY, T_Y_VELOCITY = 4, 5  # (x - x_prev) / dt, (y - y_prev) / dt
T_CLEARANCE = 6  # nearest distance of the boundary to the support (m)
T_POWER = 7  # mean actuator power over the step, (work - work_prev) / dt (W per m depth)
T_ENERGY = 8  # mechanical energy K + U + Phi + W (J per m depth)
T_R_FORWARD = 9  # crawl: forward_reward_weight * direction * x_velocity
T_R_HEIGHT = 10  # jump: height_reward_weight * max(clearance - rest_clearance, 0)
T_R_SHAPING = 11  # jump: rise_reward_weight * y_velocity
T_R_CTRL = 12  # ctrl_cost_weight * power+ (or |power|) / (m |g|)   (a cost, >= 0)
T_REWARD = 13  # the reward
T_DRIVE_SCALE = 14  # factor in [0, 1] the action was scaled by to respect the stretch bound
NT = 15

# --- the float parameters of ``features`` (one row per env) ---------------------------
W_FORWARD, W_DIRECTION, W_HEIGHT, W_RISE, W_CTRL = 0, 1, 2, 3, 4
W_REST_CLEARANCE, W_WEIGHT, W_ABS_POWER, W_DT = 5, 6, 7, 8
NW = 9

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
def features(rows, state, prev, active, task, include_x, w, scale, obs_out, terms_out):
    """Observation vectors (float32, clipped to their bounds) and reward terms.

    ``rows`` are BodyBatch.observe() rows, ``prev`` (N, 3) holds x, y and the actuator
    work at the start of the step (updated in place to the current values).  Only the
    ``active`` bodies are computed.
    """
    for b in range(rows.shape[0]):
        if not active[b]:
            continue
        o = rows[b]
        y = state[b]
        dt = w[W_DT]
        x = y[layout.Q_X]
        h = y[layout.Q_Y]
        vx_step = (x - prev[b, 0]) / dt
        vy_step = (h - prev[b, 1]) / dt
        power = (o[layout.O_WORK] - prev[b, 2]) / dt
        prev[b, 0] = x
        prev[b, 1] = h
        prev[b, 2] = o[layout.O_WORK]
        clearance = o[layout.O_MIN_DISTANCE]
        cost_power = abs(power) if w[W_ABS_POWER] != 0.0 else max(power, 0.0)
        r_ctrl = w[W_CTRL] * cost_power / w[W_WEIGHT]
        r_fwd = 0.0
        r_height = 0.0
        r_shape = 0.0
        if task == TASK_CRAWL:
            r_fwd = w[W_FORWARD] * w[W_DIRECTION] * vx_step
        else:
            r_height = w[W_HEIGHT] * max(clearance - w[W_REST_CLEARANCE], 0.0)
            r_shape = w[W_RISE] * vy_step
        t = terms_out[b]
        t[T_X] = x
        t[T_Y] = h
        t[T_VX] = y[layout.V_X]
        t[T_VY] = y[layout.V_Y]
        t[T_X_VELOCITY] = vx_step
        t[T_Y_VELOCITY] = vy_step
        t[T_CLEARANCE] = clearance
        t[T_POWER] = power
        t[T_ENERGY] = (o[layout.O_KINETIC] + o[layout.O_GRAVITY] + o[layout.O_ELASTIC]
                       + o[layout.O_CONTACT])
        t[T_R_FORWARD] = r_fwd
        t[T_R_HEIGHT] = r_height
        t[T_R_SHAPING] = r_shape
        t[T_R_CTRL] = r_ctrl
        t[T_REWARD] = r_fwd + r_height + r_shape - r_ctrl
        t[T_DRIVE_SCALE] = scale[b]
        for j in range(NT):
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


def observation_bounds(include_x: bool) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 arrays of the observation vector."""
    hi = ([BOUND_HEIGHT] + [BOUND_MATRIX] * 4 + [BOUND_RATE] * 4 + [BOUND_MATRIX] * 4
          + [BOUND_VELOCITY] * 2 + [BOUND_HEIGHT])
    lo = [-v for v in hi]
    lo[-1] = 0.0
    if include_x:
        hi = [BOUND_POSITION] + hi
        lo = [-BOUND_POSITION] + lo
    return np.array(lo, dtype=np.float32), np.array(hi, dtype=np.float32)
