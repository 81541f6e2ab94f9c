"""The contact Jacobian in lanes (physics/speed/lane_jacobian.py) against contact_jacobian,
bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import contact_moments
from contractile_gym.physics.model.dynamics import body_matrices
from contractile_gym.physics.model.kinematics import matrix_of
from contractile_gym.physics.solver.block import NM, R_P, S_JC, S_MOM, S_Y0
from contractile_gym.physics.solver.jacobian import contact_jacobian
from contractile_gym.physics.speed.lane_jacobian import (
    J_NEAR,
    J_OK,
    N_BLOCK_ROWS,
    contact_jacobian_lanes,
)
from contractile_gym.physics.speed.lanes import LANES
from tests.physics.test_lanes import DRIVES, _bodies, moments_of, store_moments

NDOF = 5


@njit(cache=False, error_model="numpy")
def _moments_rows(state, prm, iprm, verts, out):
    for b in range(state.shape[0]):
        y = state[b]
        pm = body_matrices(y, False)[2]
        m = contact_moments(prm[b], iprm[b], verts[b], (y[layout.Q_X], y[layout.Q_Y]), pm)
        store_moments(out[b], m)


@njit(cache=False, error_model="numpy")
def _scalar(state, prm, iprm, verts, moments, admissible, jac, ok):
    for b in range(state.shape[0]):
        if not admissible[b]:
            continue
        mom = moments_of(moments[b])
        ok[b] = contact_jacobian(state[b], prm[b], iprm[b], verts[b], mom, NDOF, jac[b])


def _in_lanes(state, prm, iprm, moments):
    n = len(state)
    jac = np.zeros((n, NDOF, 2 * NDOF))
    ok = np.zeros(n, bool)
    near = np.zeros(n, bool)
    for first in range(0, n, LANES):
        block = np.full(N_BLOCK_ROWS * LANES, np.nan)
        lanes = np.arange(LANES)
        for lane in lanes:
            b = first + lane
            block[(S_Y0 + np.arange(layout.NY)) * LANES + lane] = state[b]
            block[(R_P + np.arange(layout.NP)) * LANES + lane] = prm[b]
            block[(S_MOM + np.arange(NM)) * LANES + lane] = moments[b]
        contact_jacobian_lanes(block, iprm[first])
        for lane in lanes:
            b = first + lane
            jac[b] = block[(S_JC + np.arange(2 * NDOF * NDOF)) * LANES + lane].reshape(
                NDOF, 2 * NDOF)
            ok[b] = block[J_OK * LANES + lane] == 1.0
            near[b] = block[J_NEAR * LANES + lane] == 1.0
    return jac, ok, near


@pytest.mark.parametrize("kind", ["couple", "contraction_rate"])
@pytest.mark.parametrize("nu_f", [2, 6])  # friction's exponent = damping's, or not
def test_the_contact_jacobian_in_lanes_is_that_of_each_body(kind, nu_f):
    t, state, prm, iprm, verts, drv = _bodies(kind, nu_f, np.random.default_rng(11))
    n = len(t)
    moments = np.zeros((n, NM))
    _moments_rows(state, prm, iprm, verts, moments)
    admissible = (moments[:, 0] > 0) & (state[:, layout.Q_CH] > 0)
    jac = np.zeros((n, NDOF, 2 * NDOF))
    ok = np.zeros(n, bool)
    _scalar(state, prm, iprm, verts, moments, admissible, jac, ok)
    jac_l, ok_l, near = _in_lanes(state, prm, iprm, moments)
    rho = prm[:, layout.P_RADIUS] * np.hypot(*_support_a(state, prm).T)
    np.testing.assert_array_equal(near, moments[:, 0] <= rho)
    check = admissible & near
    assert check.sum() >= LANES and (admissible & ~near).any()  # both paths were there
    np.testing.assert_array_equal(ok_l[check], ok[check])
    np.testing.assert_array_equal(jac_l[check].view(np.int64), jac[check].view(np.int64))
    assert (jac[check] != 0).any()


def _support_a(state, prm):
    """a = P^T n per body (the disk's rho is its radius times |a|)."""
    out = []
    for y, p in zip(state, prm, strict=True):
        pm = np.array(matrix_of(y[layout.Q_TH], y[layout.Q_KA], y[layout.Q_CH])).reshape(2, 2)
        out.append(pm.T @ p[[layout.P_NX, layout.P_NY]])
    return np.array(out)


def test_the_block_stays_small():
    assert N_BLOCK_ROWS * LANES * 8 < 40 * 1024  # a worker's block within the L1 cache
    assert DRIVES  # (the bodies' drives: tests/physics/test_lanes.py)
