"""The lane right-hand side and stored energy (physics/speed/lanes.py) against dynamics.evaluate
and observation.stored_energy, bit for bit.

Every lane must get the very numbers the scalar evaluate gives its state: the stepper in
lanes is then the scalar stepper, body by body.  The states cover the disk's regimes
(near the support: the Legendre forms; far: the trapezoidal rule; at or through it, and
chi <= 0: inadmissible), every drive kind, and lanes whose field coefficients differ
(some zero, some not).
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.dynamics import evaluate
from contractile_gym.physics.model.observation import stored_energy
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material
from contractile_gym.physics.model.shapes import disk
from contractile_gym.physics.model.state import initial_state
from contractile_gym.physics.solver.block import NM, R_D, R_MOM, R_P, R_T, R_Y, R_YDOT
from contractile_gym.physics.speed import lanes
from contractile_gym.physics.speed.lanes import (
    LANES,
    N_ROWS,
    R_E,
    evaluate_lanes,
    stored_energy_lanes,
)

DRIVES = {
    "passive": Drive(),
    "couple": Drive(kind="couple", qc_a=2e4, qa_a=1e4, qa_b=-5e3, omega=15.0, phase=0.3),
    "rotating_contraction": Drive(kind="rotating_contraction", gamma0=1.3, omega=12.0,
                                  phase=0.2, axis0=0.4, spin=3.0),
    "contraction_rate": Drive(kind="contraction_rate", x11=2.0, x12=-1.0, x21=0.5, t0=0.1),
}


@njit(cache=False, error_model="numpy")
def store_moments(row, moments):
    """A moments tuple (dmin, then four fields' six moments) into a row of NM numbers."""
    dmin, m_rep, m_adh, m_damp, m_fric = moments
    row[0] = dmin
    for i in range(6):
        row[1 + i] = m_rep[i]
        row[7 + i] = m_adh[i]
        row[13 + i] = m_damp[i]
        row[19 + i] = m_fric[i]


@njit(cache=False, error_model="numpy")
def moments_of(row):
    """The moments tuple of such a row."""
    return (row[0], (row[1], row[2], row[3], row[4], row[5], row[6]),
            (row[7], row[8], row[9], row[10], row[11], row[12]),
            (row[13], row[14], row[15], row[16], row[17], row[18]),
            (row[19], row[20], row[21], row[22], row[23], row[24]))


@njit(cache=False, error_model="numpy")
def _scalar(t, state, prm, iprm, verts, drv, ydot, mom, energy):
    for b in range(state.shape[0]):
        energy[b] = stored_energy(t[b], state[b], prm[b], iprm[b], verts[b], drv[b])
        m = evaluate(t[b], state[b], prm[b], iprm[b], verts[b], drv[b], ydot[b])
        store_moments(mom[b], m)


@njit(cache=False, error_model="numpy")
def _in_lanes(t, state, prm, iprm, drv, ydot, mom, energy):
    block = np.zeros(N_ROWS * LANES)
    for first in range(0, state.shape[0], LANES):
        for lane in range(LANES):
            b = first + lane
            for i in range(layout.NY):
                block[(R_Y + i) * LANES + lane] = state[b, i]
            for i in range(layout.NP):
                block[(R_P + i) * LANES + lane] = prm[b, i]
            for i in range(layout.ND):
                block[(R_D + i) * LANES + lane] = drv[b, i]
            block[R_T * LANES + lane] = t[b]
        evaluate_lanes(block, iprm[first])
        stored_energy_lanes(block, iprm[first])
        for lane in range(LANES):
            b = first + lane
            energy[b] = block[R_E * LANES + lane]
            for i in range(layout.NY):
                ydot[b, i] = block[(R_YDOT + i) * LANES + lane]
            for i in range(NM):
                mom[b, i] = block[(R_MOM + i) * LANES + lane]


def _bodies(kind: str, nu_f: int, rng: np.random.Generator, n: int = 4 * LANES):
    """n soft disks with one drive kind and one set of exponents, the rest varied."""
    rows = []
    for i in range(n):
        beta_d = 0.0 if i % 3 == 0 else 1e-4 * (1 + i)
        model = BodyModel(
            shape=disk(0.5),
            material=Material(density=300.0 + 10 * i, mu=50.0 + i, mu_v=1e3 * (1 + i % 4)),
            contact=Contact(d0=0.002, nu_r=8, nu_a=6, beta_r=0.0 if i % 2 else 1e-6,
                            beta_a=0.0 if i % 4 == 1 else 1e-9 * (1 + i), nu_d=2,
                            beta_d=beta_d, nu_f=nu_f, beta_f=0.0 if i % 5 == 2 else 1e-7),
            drive=DRIVES[kind],
        )
        # regimes: resting, a few d0 up, far up (trapezoid), through the floor, chi <= 0
        clearance = (0.0015, 0.004, 0.01, 0.8, 3.0, 0.002)[i % 6]
        y = initial_state(model, clearance=clearance, angle=rng.uniform(-1, 1),
                          velocity=tuple(rng.normal(size=2)), angular_velocity=rng.normal(),
                          kappa=rng.uniform(-0.3, 0.3), chi=rng.uniform(0.7, 1.4),
                          kappa_rate=rng.normal(), chi_rate=rng.normal())
        if i % 6 == 5:  # initial_state refuses a body through the floor: move it there
            y[layout.Q_Y] -= 0.01
        if i % 7 == 6:
            y[layout.Q_CH] = -0.1
        y[layout.G_TH:layout.G_CH + 1] = rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 1.1
        rows.append((model.pack(), y))
    prm = np.stack([p[0] for p, _ in rows])
    iprm = np.stack([p[1] for p, _ in rows])
    verts = np.stack([p[2] for p, _ in rows])
    drv = np.stack([p[3] for p, _ in rows])
    state = np.stack([y for _, y in rows])
    return rng.uniform(0, 2, n), state, prm, iprm, verts, drv


@pytest.mark.parametrize("kind", sorted(DRIVES))
@pytest.mark.parametrize("nu_f", [2, 6])  # friction's exponent = damping's, or not
def test_lanes_give_evaluate_bit_for_bit(kind, nu_f):
    t, state, prm, iprm, verts, drv = _bodies(kind, nu_f, np.random.default_rng(7))
    n = len(t)
    ydot, mom = np.zeros((n, layout.NY)), np.zeros((n, NM))
    ydot_l, mom_l = np.zeros((n, layout.NY)), np.zeros((n, NM))
    energy, energy_l = np.zeros(n), np.zeros(n)
    _scalar(t, state, prm, iprm, verts, drv, ydot, mom, energy)
    _in_lanes(t, state, prm, iprm, drv, ydot_l, mom_l, energy_l)
    np.testing.assert_array_equal(mom_l[:, 0], mom[:, 0])  # dmin (<= 0: inadmissible)
    ok = mom[:, 0] > 0
    assert 0 < ok.sum() < n  # both kinds of lanes were there
    far = state[:, layout.Q_Y] > 2.0
    assert (ok & far).any()  # the trapezoidal rule was needed
    np.testing.assert_array_equal(mom_l[ok], mom[ok])
    np.testing.assert_array_equal(ydot_l[ok], ydot[ok])
    assert np.isfinite(ydot[ok]).all() and (ydot[ok] != 0).any()
    # the stored energy (stored_energy_lanes), the adhesion's term on and off by lane
    np.testing.assert_array_equal(energy_l[ok], energy[ok])
    assert np.isfinite(energy[ok]).all()


def test_a_prescribed_drive_is_reused_only_at_its_time_and_parameters():
    """R_DRIVE is kept for the time and drive row it was computed at (a step's last stage
    and its new state share the time); a lane whose time or drive differs recomputes it."""
    t, state, prm, iprm, verts, drv = _bodies("contraction_rate", 2, np.random.default_rng(3),
                                              n=LANES)
    block = np.zeros(N_ROWS * LANES)
    block[lanes.R_DRIVE_KEY * LANES:(lanes.R_DRIVE_KEY + 1) * LANES] = np.nan
    for lane in range(LANES):
        block[(R_Y + np.arange(layout.NY)) * LANES + lane] = state[lane]
        block[(R_P + np.arange(layout.NP)) * LANES + lane] = prm[lane]
        block[(R_D + np.arange(layout.ND)) * LANES + lane] = drv[lane]
        block[R_T * LANES + lane] = t[lane]

    def ydot_of(lane):
        return block[(R_YDOT + np.arange(layout.NY)) * LANES + lane].copy()

    def scalar(lane, t_lane, drv_lane):
        f = np.zeros(layout.NY)
        m = evaluate(t_lane, state[lane], prm[lane], iprm[lane], verts[lane], drv_lane, f)
        return f, m[0] > 0.0

    evaluate_lanes(block, iprm[0])
    ok = [lane for lane in range(LANES) if scalar(lane, t[lane], drv[lane])[1]]
    assert len(ok) >= 4
    for lane in ok:
        np.testing.assert_array_equal(ydot_of(lane), scalar(lane, t[lane], drv[lane])[0])
    block[lanes.R_DRIVE * LANES:(lanes.R_DRIVE + 8) * LANES] *= 1.01  # kept values: marked
    first, second, kept = ok[0], ok[1], ok[2:]
    drv_new = drv[first].copy()
    drv_new[layout.DR_X12] += 0.1
    block[(R_D + layout.DR_X12) * LANES + first] = drv_new[layout.DR_X12]  # a new drive
    block[R_T * LANES + second] += 1e-3  # a new time
    evaluate_lanes(block, iprm[0])
    np.testing.assert_array_equal(ydot_of(first), scalar(first, t[first], drv_new)[0])
    np.testing.assert_array_equal(ydot_of(second), scalar(second, t[second] + 1e-3,
                                                          drv[second])[0])
    for lane in kept:  # the same time and drive: the kept (marked) G and X
        assert (ydot_of(lane) != scalar(lane, t[lane], drv[lane])[0]).any()
