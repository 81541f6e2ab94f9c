"""A step's phases (solver/step_phases.py): the same bits at every width, and the right math.

Each lane of a block of 8 must get what a block of width 1 holding that lane alone gets
(the scalar stepper runs width 1, the lane stepper width 8); and the phases must do what
ROS34PW2 says: the LU factors reproduce the step matrix, a stage increment solves its
linear system, the error estimate is the weighted norm of the embedded difference.
"""

from __future__ import annotations

import numpy as np
import pytest

from contractile_gym.physics.model import layout
from contractile_gym.physics.solver import step_phases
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
    S_JC,
    S_JS,
    S_K,
    S_NO_CONTACT,
    S_OK,
    S_PIV,
    S_SMAT,
    S_SUM,
    S_TL,
    S_Y0,
    S_YNEW,
    token,
)
from contractile_gym.physics.solver.bodies import PLANE, state_size_of
from contractile_gym.physics.solver.step_phases import (
    B_HAT,
    GAMMA,
    B,
    C,
    admissible,
    assemble_jacobian,
    error_estimate,
    factor_step_matrix,
    stage_increment,
    stage_value,
)

NY = layout.NY
LANES = 8
WIDE = token(LANES)
NDOF = 5
SOFT = token(NDOF)


def _put(block, row, lane, values, width=LANES):
    values = np.ravel(values)
    block[(row + np.arange(len(values))) * width + lane] = values


def _get(block, row, lane, n, width=LANES):
    return block[(row + np.arange(n)) * width + lane].copy()


def _alone(block, lane):
    """The lane's rows as a block of width 1."""
    return block.reshape(N_STEP_ROWS, LANES)[:, lane].copy()


def _same_bits(a, b):
    np.testing.assert_array_equal(np.asarray(a).view(np.int64), np.asarray(b).view(np.int64))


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
        block[S_HH * LANES + lane] = hgs[lane] / GAMMA
        block[S_TL * LANES + lane] = rng.uniform(0.0, 5.0)
        _put(block, S_Y0, lane, rng.normal(size=NY))
        _put(block, S_F0, lane, rng.normal(size=NY))
        _put(block, S_ATOL, lane, rng.uniform(1e-6, 1e-3, NY))
        _put(block, R_YDOT, lane, rng.normal(size=NY) * 10.0)
        _put(block, R_Y, lane, rng.normal(size=NY))
        block[R_T * LANES + lane] = -1.0
    return block, jacs, hgs


def _step_matrix(jac, hg):
    n = jac.shape[0]
    return np.eye(n) - hg * jac[:, n:] - hg * hg * jac[:, :n]


def _unpack_lu(packed, piv):
    """(P, L, U) of the factors in place with their pivot rows (P S = L U)."""
    n = len(piv)
    lower = np.tril(packed, -1) + np.eye(n)
    upper = np.triu(packed)
    perm = np.arange(n)
    for k, p in enumerate(piv.astype(int)):
        perm[[k, p]] = perm[[p, k]]
    return np.eye(n)[perm], lower, upper


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_step_matrix_is_factored_at_width_8_as_each_lane_alone(seed):
    rng = np.random.default_rng(seed)
    block, jacs, hgs = _filled_block(rng)
    factor_step_matrix(WIDE, SOFT, block)
    for lane in range(LANES):
        one = _alone(block, lane)
        one[S_SMAT:S_SMAT + NDOF * NDOF] = np.nan  # recomputed from S_JAC
        factor_step_matrix(ONE_LANE, NDOF, one)  # a run-time ndof, as the scalar stepper's
        _same_bits(_alone(block, lane), one)
    assert block[S_FOK * LANES + 2] == 0.0 and block[S_FOK * LANES] == 1.0
    assert _get(block, S_PIV, 1, NDOF).tolist() != list(range(NDOF))  # rows were swapped


@pytest.mark.parametrize("ndof", [3, 5])
def test_the_factors_reproduce_the_step_matrix(ndof):
    """P S = L U to round-off, with |L| <= 1 (partial pivoting), for a rigid body's 3
    coordinates and a soft body's 5."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        jac = rng.normal(size=(ndof, 2 * ndof)) * 10.0 ** rng.uniform(-1, 3)
        hg = 10.0 ** rng.uniform(-4, -1)
        one = np.zeros(N_STEP_ROWS)
        one[S_JAC:S_JAC + 2 * ndof * ndof] = jac.ravel()
        one[S_HG] = hg
        factor_step_matrix(ONE_LANE, ndof, one)
        assert one[S_FOK] == 1.0
        perm, lower, upper = _unpack_lu(one[S_SMAT:S_SMAT + ndof * ndof].reshape(ndof, ndof),
                                        one[S_PIV:S_PIV + ndof])
        smat = _step_matrix(jac, hg)
        np.testing.assert_allclose(lower @ upper, perm @ smat, rtol=0, atol=1e-13 * abs(smat).max())
        assert abs(np.tril(lower, -1)).max() <= 1.0


@pytest.mark.parametrize("ndof", [3, 5])
def test_a_stage_increment_solves_the_stage_system(ndof):
    """k_0 solves (I - h gamma J) k = h f on (q, qdot) with J = [[0, I], [Jq, Jv]], and
    is h f on the explicit components."""
    rng = np.random.default_rng(ndof)
    jac = rng.normal(size=(ndof, 2 * ndof)) * 30.0
    hh = 0.01
    one = np.zeros(N_STEP_ROWS)
    one[S_JAC:S_JAC + 2 * ndof * ndof] = jac.ravel()
    one[S_HH] = hh
    one[S_HG] = hh * GAMMA
    f = rng.normal(size=NY)
    one[S_F0:S_F0 + NY] = f
    factor_step_matrix(ONE_LANE, ndof, one)
    stage_increment(ONE_LANE, PLANE, ndof, one, 0)
    k = one[S_K:S_K + NY]
    full = np.zeros((2 * ndof, 2 * ndof))
    full[:ndof, ndof:] = np.eye(ndof)
    full[ndof:, :ndof] = jac[:, :ndof]
    full[ndof:, ndof:] = jac[:, ndof:]
    q = np.arange(layout.Q_X, layout.Q_X + ndof)
    v = np.arange(layout.V_X, layout.V_X + ndof)
    rhs = hh * np.concatenate([f[q], f[v]])
    expected = np.linalg.solve(np.eye(2 * ndof) - hh * GAMMA * full, rhs)
    np.testing.assert_allclose(np.concatenate([k[q], k[v]]), expected, rtol=1e-10,
                               atol=1e-14)
    explicit = np.setdiff1d(np.arange(NY), np.concatenate([q, v]))
    _same_bits(k[explicit], hh * f[explicit])


@pytest.mark.parametrize("seed", [0, 3])
def test_stage_increments_and_values_at_width_8_are_those_of_each_lane_alone(seed):
    rng = np.random.default_rng(seed)
    block, _, _ = _filled_block(rng)
    factor_step_matrix(WIDE, SOFT, block)
    on = np.array([1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0])
    block[S_OK * LANES:(S_OK + 1) * LANES] = on
    alone = [_alone(block, lane) for lane in range(LANES)]
    for s in range(4):
        f_stage = rng.normal(size=(LANES, NY)) * 3.0
        for lane in range(LANES):
            _put(block, S_F0 if s == 0 else R_YDOT, lane, f_stage[lane])
            _put(alone[lane], S_F0 if s == 0 else R_YDOT, 0, f_stage[lane], width=1)
        stage_increment(WIDE, PLANE, SOFT, block, s)
        if s < 3:
            stage_value(WIDE, PLANE, block, s + 1)
        for lane in range(LANES):
            stage_increment(ONE_LANE, PLANE, NDOF, alone[lane], s)
            if s < 3:
                stage_value(ONE_LANE, PLANE, alone[lane], s + 1)
            _same_bits(_alone(block, lane), alone[lane])
    for lane in np.flatnonzero(on == 0.0):  # a lane that waits keeps its time
        assert block[R_T * LANES + lane] == -1.0
    lane = 0
    assert block[R_T * LANES + lane] == (block[S_TL * LANES + lane]
                                         + C[3] * block[S_HH * LANES + lane])


@pytest.mark.parametrize("couple", [False, True])
def test_the_error_estimate_is_the_weighted_embedded_difference(couple):
    rng = np.random.default_rng(7)
    block, _, _ = _filled_block(rng)
    for lane in range(LANES):
        _put(block, S_K, lane, rng.normal(size=4 * NY) * 10.0 ** rng.uniform(-8, -1))
    block[S_K * LANES + 5] = np.inf  # a lane with an infinite increment: NaN ratios
    tol = 1e-3
    error_estimate(WIDE, PLANE, block, tol, couple)
    zw, zd = layout.Z_WORK, layout.Z_DISSIPATED
    for lane in range(LANES):
        one = _alone(block, lane)
        error_estimate(ONE_LANE, PLANE, one, tol, couple)
        _same_bits(_alone(block, lane), one)
        if lane == 5:
            assert not np.isfinite(one[S_YNEW])
            continue
        y = one[S_Y0:S_Y0 + NY]
        k = one[S_K:S_K + 4 * NY].reshape(4, NY)
        atol = one[S_ATOL:S_ATOL + NY]
        ynew = y + B @ k
        e = (B - B_HAT) @ k
        np.testing.assert_allclose(one[S_YNEW:S_YNEW + NY], ynew, rtol=1e-14, atol=1e-15)
        ratio = abs(e) / (atol + tol * np.maximum(abs(y), abs(ynew)))
        for i in (zw, zd):  # the energy integrals: relative to the step's increment
            ratio[i] = abs(e[i]) / (atol[i] + tol * abs(ynew[i] - y[i]))
        if not couple:
            ratio[layout.G_TH:layout.G_CH + 1] = 0.0
        d_net = (ynew[zw] - y[zw]) - (ynew[zd] - y[zd])
        net = abs(e[zw] - e[zd]) / (atol[zw] + tol * abs(d_net))
        assert one[S_ERR] == pytest.approx(max(ratio.max(), net), rel=1e-12)


def test_admissible_is_the_steppers_test():
    """dmin > 0 and every component of dy/dt finite, lane by lane."""
    rng = np.random.default_rng(5)
    block, _, _ = _filled_block(rng)
    block[R_MOM * LANES:(R_MOM + 1) * LANES] = [1e-3, 2e-3, -1.0, 0.0, 1e-3, 1e-3, 1e-3, 5.0]
    block[(R_YDOT + 4) * LANES + 4] = np.inf
    block[(R_YDOT + 14) * LANES + 5] = np.nan
    block[(R_YDOT + 0) * LANES + 6] = -np.inf
    block[(R_YDOT + 3) * LANES + 7] = 1e308  # large, finite
    admissible(WIDE, PLANE, block)
    for lane in range(LANES):
        one = _alone(block, lane)
        admissible(ONE_LANE, PLANE, one)
        assert one[S_ADM] == block[S_ADM * LANES + lane]
    assert block[S_ADM * LANES:(S_ADM + 1) * LANES].tolist() == [1, 1, 0, 0, 0, 0, 0, 1]


def test_the_rows_fit_in_the_block():
    """The block's rows hold every kind's state (a plane body's here), and a worker's
    block stays in the L1 cache."""
    assert S_Y0 >= R_YDOT + NY
    assert N_STEP_ROWS * LANES * 8 < 32 * 1024
    assert step_phases.STAGE_STRIDE >= state_size_of(PLANE) == NY


@pytest.mark.parametrize("width, ndof", [(LANES, NDOF), (1, 3), (1, 5)])
def test_the_jacobian_is_the_sum_of_its_parts_in_the_marked_lanes(width, ndof):
    """S_JAC = (0 in flight, else the contact part) + the smooth part where S_SUM is set;
    elsewhere S_JAC is kept, and nothing else is written."""
    rng = np.random.default_rng(4)
    block = rng.normal(size=N_STEP_ROWS * width)
    lanes = np.arange(width)
    summed = lanes % 3 != 0 if width > 1 else np.ones(1, bool)  # lanes 0, 3, 6 keep theirs
    no_contact = lanes % 2 == 1
    block[S_SUM * width:(S_SUM + 1) * width] = summed
    block[S_NO_CONTACT * width:(S_NO_CONTACT + 1) * width] = no_contact
    block[S_JS * width + lanes[-1]] = -0.0  # 0.0 + -0.0 is 0.0
    before = block.copy()
    n = 2 * ndof * ndof
    assemble_jacobian(token(width), token(ndof) if width > 1 else ndof, block)

    def rows(b, row, lane):
        return b[(row + np.arange(n)) * width + lane]
    for lane in lanes:
        got = rows(block, S_JAC, lane)
        contact = np.zeros(n) if no_contact[lane] else rows(before, S_JC, lane)
        want = contact + rows(before, S_JS, lane) if summed[lane] else rows(before, S_JAC, lane)
        assert got.tobytes() == want.tobytes(), lane
    rest = np.ones(N_STEP_ROWS * width, bool)
    rest[S_JAC * width:(S_JAC + n) * width] = False
    np.testing.assert_array_equal(block[rest], before[rest])  # only S_JAC is written
