"""The lane versions of a step's phases give each lane the scalar phase's bits."""

from __future__ import annotations

import numpy as np
import pytest

from contractile_gym.physics.model import layout
from contractile_gym.physics.solver import integrator
from contractile_gym.physics.speed import lane_algebra
from contractile_gym.physics.speed.lane_algebra import (
    N_STEP_ROWS,
    NDOF,
    S_ADM,
    S_ATOL,
    S_ERR,
    S_F0,
    S_FOK,
    S_HG,
    S_HH,
    S_JAC,
    S_K,
    S_OK,
    S_PIV,
    S_SMAT,
    S_TL,
    S_Y0,
    S_YNEW,
    admissible_lanes,
    error_estimate_lanes,
    factor_step_matrix_lanes,
    stage_increment_lanes,
    stage_value_lanes,
)
from contractile_gym.physics.speed.lanes import LANES, R_MOM, R_T, R_Y, R_YDOT

NY = layout.NY


def _put(block, row, lane, values):
    values = np.ravel(values)
    block[(row + np.arange(len(values))) * LANES + lane] = values


def _get(block, row, lane, n):
    return block[(row + np.arange(n)) * LANES + lane].copy()


def _lane_jacobians(rng):
    """A Jacobian per lane, among them the cases a pivot search must get right."""
    jacs = rng.normal(size=(LANES, NDOF, 2 * NDOF)) * rng.uniform(0.1, 50.0, (LANES, 1, 1))
    jacs[1] = np.round(jacs[1])  # ties between candidate pivots
    jacs[1, :, :NDOF] = 0.0
    jacs[2] = 0.0
    jacs[2, :, NDOF:] = np.eye(NDOF) / 0.25  # S = 0 at hg = 0.25: singular
    jacs[3, 2, 4] = np.nan  # a non-finite Jacobian
    return jacs


def _filled_block(rng):
    block = np.full(N_STEP_ROWS * LANES, np.nan)
    jacs = _lane_jacobians(rng)
    hgs = rng.uniform(1e-4, 0.3, LANES)
    hgs[1] = 1.0
    hgs[2] = 0.25
    for lane in range(LANES):
        _put(block, S_JAC, lane, jacs[lane])
        block[S_HG * LANES + lane] = hgs[lane]
        block[S_HH * LANES + lane] = hgs[lane] / integrator.GAMMA
        block[S_TL * LANES + lane] = rng.uniform(0.0, 5.0)
        _put(block, S_Y0, lane, rng.normal(size=NY))
        _put(block, S_F0, lane, rng.normal(size=NY))
        _put(block, S_ATOL, lane, rng.uniform(1e-6, 1e-3, NY))
        _put(block, R_YDOT, lane, rng.normal(size=NY) * 10.0)
        _put(block, R_Y, lane, rng.normal(size=NY))
        block[R_T * LANES + lane] = -1.0
    return block, jacs, hgs


def _same_bits(a, b):
    np.testing.assert_array_equal(np.asarray(a).view(np.int64), np.asarray(b).view(np.int64))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_step_matrix_is_factored_as_one_lane_alone(seed):
    rng = np.random.default_rng(seed)
    block, jacs, hgs = _filled_block(rng)
    factor_step_matrix_lanes(block)
    oks = []
    for lane in range(LANES):
        smat = np.zeros((NDOF, NDOF))
        piv = np.zeros(NDOF, np.int64)
        ok = integrator.factor_step_matrix(jacs[lane], smat, piv, hgs[lane], NDOF)
        oks.append(ok)
        assert (block[S_FOK * LANES + lane] == 1.0) == ok
        if ok:  # (a singular lane's scalar factorization stops where it failed)
            _same_bits(_get(block, S_SMAT, lane, NDOF * NDOF), smat.ravel())
            np.testing.assert_array_equal(_get(block, S_PIV, lane, NDOF), piv)
    assert oks[2] is False and oks[0] is True
    assert _get(block, S_PIV, 1, NDOF).tolist() != list(range(NDOF))  # rows were swapped


@pytest.mark.parametrize("seed", [0, 3])
def test_stage_increments_and_values_are_those_of_one_lane_alone(seed):
    rng = np.random.default_rng(seed)
    block, jacs, hgs = _filled_block(rng)
    factor_step_matrix_lanes(block)
    on = np.array([1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0])
    block[S_OK * LANES:(S_OK + 1) * LANES] = on
    scalar = []
    for lane in range(LANES):
        smat = np.zeros((NDOF, NDOF))
        piv = np.zeros(NDOF, np.int64)
        integrator.factor_step_matrix(jacs[lane], smat, piv, hgs[lane], NDOF)
        scalar.append((smat, piv, np.zeros((4, NY)), np.zeros((4, NDOF))))
    y_before = block[R_Y * LANES:(R_Y + NY) * LANES].copy()
    for s in range(4):
        f_stage = rng.normal(size=(LANES, NY)) * 3.0
        for lane in range(LANES):
            _put(block, S_F0 if s == 0 else R_YDOT, lane, f_stage[lane])
        stage_increment_lanes(block, s)
        for lane in range(LANES):
            smat, piv, k, lin = scalar[lane]
            hh = block[S_HH * LANES + lane]
            integrator.stage_increment(s, hh, hgs[lane], f_stage[lane].copy(), k, jacs[lane],
                                       smat, piv, NDOF, lin)
            if lane not in (2, 3):  # singular, non-finite: nothing to compare
                _same_bits(_get(block, S_K + s * NY, lane, NY), k[s])
        if s < 3:
            stage_value_lanes(block, s + 1)
            for lane in range(LANES):
                if on[lane] == 0.0:  # a lane that waits keeps its state and time
                    _same_bits(_get(block, R_Y, lane, NY), y_before[lane::LANES])
                    assert block[R_T * LANES + lane] == -1.0
                    continue
                y0 = _get(block, S_Y0, lane, NY)
                yst = np.zeros(NY)
                integrator.stage_value(s + 1, y0, _k_of(block, lane), yst)
                _same_bits(_get(block, R_Y, lane, NY), yst)
                assert block[R_T * LANES + lane] == (
                    block[S_TL * LANES + lane] + integrator.C[s + 1] * block[S_HH * LANES + lane])


def _k_of(block, lane):
    return np.array([_get(block, S_K + s * NY, lane, NY) for s in range(4)])


@pytest.mark.parametrize("couple", [False, True])
def test_the_error_estimate_is_that_of_one_lane_alone(couple):
    rng = np.random.default_rng(7)
    block, _, _ = _filled_block(rng)
    for lane in range(LANES):
        _put(block, S_K, lane, rng.normal(size=4 * NY) * 10.0 ** rng.uniform(-8, -1))
    block[S_K * LANES + 5] = np.inf  # a lane with an infinite increment: NaN ratios
    tol = 1e-3
    error_estimate_lanes(block, tol, couple)
    for lane in range(LANES):
        ynew = np.zeros(NY)
        err = integrator.error_estimate(_get(block, S_Y0, lane, NY), _k_of(block, lane), ynew,
                                        _get(block, S_ATOL, lane, NY), tol, couple)
        _same_bits(_get(block, S_YNEW, lane, NY), ynew)
        _same_bits(block[S_ERR * LANES + lane], err)
    assert not np.isfinite(block[S_YNEW * LANES + 5])


def test_admissible_lanes_is_the_steppers_test():
    """dmin > 0 and every component of dy/dt finite (integrator._finite), lane by lane."""
    rng = np.random.default_rng(5)
    block, _, _ = _filled_block(rng)
    block[R_MOM * LANES:(R_MOM + 1) * LANES] = [1e-3, 2e-3, -1.0, 0.0, 1e-3, 1e-3, 1e-3, 5.0]
    block[(R_YDOT + 4) * LANES + 4] = np.inf
    block[(R_YDOT + 14) * LANES + 5] = np.nan
    block[(R_YDOT + 0) * LANES + 6] = -np.inf
    block[(R_YDOT + 3) * LANES + 7] = 1e308  # large, finite
    admissible_lanes(block)
    for lane in range(LANES):
        f = _get(block, R_YDOT, lane, NY)
        expected = block[R_MOM * LANES + lane] > 0.0 and integrator._finite(f, NY)
        assert (block[S_ADM * LANES + lane] == 1.0) == expected, lane
    assert block[S_ADM * LANES:(S_ADM + 1) * LANES].tolist() == [1, 1, 0, 0, 0, 0, 0, 1]


def test_the_rows_fit_in_the_block():
    assert lane_algebra.S_Y0 >= R_YDOT + NY
    assert N_STEP_ROWS * LANES * 8 < 32 * 1024  # a worker's block stays in the L1 cache
