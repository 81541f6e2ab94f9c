"""Controllable adhesion (physics/batch.py: BodyBatch.set_adhesion, docs/physics.md).

Changing beta_a at a fixed state changes the contact potential by
dW = -(beta_a_new - beta_a_old) int d^(1 - nu_a) dA / (nu_a - 1); set_adhesion books it as
external work, so K + U + Phi + W - work + dissipated is unchanged by a switch and the
energy balance of a run that switches adhesion on and off stays at the integrator's error.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from contractile_gym.paper import D0, FIG9_FRICTION_AT_D0
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import boundary_moments, support_frame
from contractile_gym.physics.model.kinematics import matrix_of
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material, Support
from contractile_gym.physics.model.shapes import calibrated_alpha_r, disk, square
from contractile_gym.physics.model.state import initial_state
from contractile_gym.physics.solver import jacobian

RHO = 400.0  # Fig. 6/9's soft body
ALPHA_R = calibrated_alpha_r(RHO, 1.0, 9.81, D0, 8)
WALL = Support(normal=(1.0, 0.0))  # a wall on the body's left, gravity along it


def wall_disk(beta_a_over_alpha_r, beta_r_over_alpha_r, beta_d_at_d0=2.5e6, drive=None,
              beta_a_initial=None):
    """Soft disk on a vertical wall, gravity (0, -9.81) along it; friction of Fig. 9,
    impact damping nu_d = 2.  Returns (model, beta_a_max)."""
    beta_a_max = beta_a_over_alpha_r * ALPHA_R
    model = BodyModel(
        shape=disk(1.0),
        material=Material(density=RHO, c1=6e4, mu=100.0, mu_v=1e3),
        contact=Contact(d0=D0, nu_r=8, beta_r=beta_r_over_alpha_r * ALPHA_R,
                        beta_a=beta_a_max if beta_a_initial is None else beta_a_initial,
                        nu_a=6, nu_d=2, beta_d=beta_d_at_d0 * D0**2, nu_f=6,
                        beta_f=FIG9_FRICTION_AT_D0 * D0**6),
        support=WALL, gravity=(0.0, -9.81), drive=drive or Drive())
    return model, beta_a_max


def energy_rows(rows):
    mech = (rows[:, layout.O_KINETIC] + rows[:, layout.O_GRAVITY] + rows[:, layout.O_ELASTIC]
            + rows[:, layout.O_CONTACT])
    return mech, rows[:, layout.O_WORK], rows[:, layout.O_DISSIPATED]


def adhesion_integral(batch, b):
    """int d^(1 - nu_a) dA of body b, straight from the boundary moments."""
    y = batch.state[b]
    pm = matrix_of(y[layout.Q_TH], y[layout.Q_KA], y[layout.Q_CH])
    _, _, dc, a = support_frame(batch.prm[b], (y[layout.Q_X], y[layout.Q_Y]), pm)
    k = int(batch.iprm[b, layout.I_NU_A]) - 1
    return boundary_moments(batch.prm[b], batch.iprm[b], batch.verts[b], dc, a[0], a[1], k)[0]


def test_switch_at_fixed_state_changes_w_by_exactly_the_booked_work():
    # three bodies: soft disk on the wall, soft disk tilted and sheared, rigid square on
    # a ceiling (Fig. 5a's contact), each near its support
    disk_model, ba = wall_disk(4e7, 40.0)
    sq = BodyModel(shape=square(1.0), material=Material(density=1e3, rigid=True),
                   contact=Contact(d0=D0, nu_r=8, beta_r=4 * 2.5099e-18, nu_a=6,
                                   beta_a=4e6 * 2.5099e-18),
                   support=Support(point=(0.0, 1.0), normal=(0.0, -1.0)))
    models = [disk_model, disk_model, sq]
    states = np.stack([
        initial_state(disk_model, clearance=0.9e-3),
        initial_state(disk_model, clearance=1.5e-3, angle=0.3, kappa=0.05, chi=0.97,
                      velocity=(0.01, -0.2), angular_velocity=0.4),
        initial_state(sq, clearance=1.1e-3, angle=0.002),
    ])
    batch = BodyBatch(models, states)
    levels = [np.array([0.0, 0.3, 1.0]), np.array([1.0, 0.0, 0.25]), 0.7 * ba]
    for new in levels:
        before = batch.observe()
        old = batch.prm[:, layout.P_BETA_A].copy()
        integrals = np.array([adhesion_integral(batch, b) for b in range(3)])
        new_abs = new * np.array([ba, ba, sq.contact.beta_a]) if np.ndim(new) else new
        dw = batch.set_adhesion(new_abs)
        after = batch.observe()
        np.testing.assert_array_equal(batch.prm[:, layout.P_BETA_A],
                                      np.broadcast_to(new_abs, (3,)))
        expected = -(batch.prm[:, layout.P_BETA_A] - old) * integrals / 5.0  # nu_a - 1 = 5
        mech0, work0, diss0 = energy_rows(before)
        mech1, work1, diss1 = energy_rows(after)
        changed = np.abs(expected) > 0
        assert changed.sum() >= 2
        # the jump of W equals the closed form and the booked work, to round-off
        np.testing.assert_allclose(dw[changed], expected[changed], rtol=1e-12)
        np.testing.assert_allclose(after[:, layout.O_CONTACT] - before[:, layout.O_CONTACT],
                                   expected, rtol=1e-12, atol=1e-14 * np.abs(before[:, 3]).max())
        np.testing.assert_allclose(work1 - work0, expected, rtol=1e-12,
                                   atol=1e-14 * np.abs(before[:, 3]).max())
        # so the balance K + U + Phi + W - work + dissipated does not move
        jump = (mech1 - work1 + diss1) - (mech0 - work0 + diss0)
        assert np.all(np.abs(jump) <= 1e-12 * np.maximum(np.abs(expected), 1.0)), jump
        # the state itself is untouched
        np.testing.assert_array_equal(after[:, :layout.O_CONTACT], before[:, :layout.O_CONTACT])


def test_set_adhesion_selects_bodies_and_checks_its_input():
    model, ba = wall_disk(4e7, 40.0)
    y = initial_state(model, clearance=1e-3)
    batch = BodyBatch([model] * 4, np.stack([y] * 4))
    dw = batch.set_adhesion(0.0, bodies=[1, 3])
    assert dw.shape == (2,) and np.all(dw > 0)  # releasing adhesion raises W
    np.testing.assert_array_equal(batch.prm[:, layout.P_BETA_A], [ba, 0.0, ba, 0.0])
    batch.set_adhesion(np.array([0.5, 0.25]) * ba, bodies=np.array([True, False, True, False]))
    np.testing.assert_array_equal(batch.prm[:, layout.P_BETA_A], [0.5 * ba, 0, 0.25 * ba, 0])
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="finite and >= 0"):
            batch.set_adhesion(bad)
    # a body whose attraction would outrange its repulsion is refused
    m8 = BodyModel(shape=disk(1.0), contact=Contact(d0=D0, nu_r=6, nu_a=6))
    b8 = BodyBatch([m8], initial_state(m8, clearance=1e-3)[None])
    b8.set_adhesion(0.0)  # allowed: no attraction
    with pytest.raises(ValueError, match="nu_a < nu_r"):
        b8.set_adhesion(1e-12)


def test_unchanged_adhesion_leaves_a_run_bit_for_bit_the_same():
    # the smooth Jacobian cache is contact-free, so set_adhesion need not refresh it
    assert layout.P_BETA_A in jacobian.CONTACT_COEFFICIENTS
    model, ba = wall_disk(4e7, 40.0)
    y = initial_state(model, clearance=1e-3)
    a = BodyBatch([model], y[None], tol=1e-5)
    b = BodyBatch([model], y[None], tol=1e-5)
    for _ in range(10):
        a.advance(0.01)
        b.advance(0.01)
        b.set_adhesion(ba)  # same value: no work, nothing changes
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.counters, b.counters)


def wall_run(model, beta_a_max, period, t_end, tol, dt=0.01):
    """Adhesion switched between beta_a_max and 0 every ``period`` s (starting on); the
    observation rows every dt and the adhesion state of each row."""
    batch = BodyBatch([model], initial_state(model, clearance=1.0e-3)[None], tol=tol)
    rows, on_rows = [batch.observe()[0]], [True]
    on = True
    every = round(period / dt)
    k = 0
    while batch.t[0] < t_end - 1e-12:
        batch.advance(dt)
        k += 1
        if k % every == 0:
            on = not on
            batch.set_adhesion(beta_a_max if on else 0.0)
        rows.append(batch.observe()[0])
        on_rows.append(on)
    return np.array(rows), np.array(on_rows), batch


def relative_residual(o):
    """As tests/physics/test_energy_balance.py: the residual over the largest term."""
    mech, work, diss = energy_rows(o)
    work = work - work[0]
    diss = diss - diss[0]
    residual = (mech - mech[0]) - work + diss
    variation = (o[:, layout.O_KINETIC] + np.abs(o[:, layout.O_GRAVITY] - o[0, layout.O_GRAVITY])
                 + o[:, layout.O_ELASTIC] + np.abs(o[:, layout.O_CONTACT] - o[0, layout.O_CONTACT]))
    scale = max(variation.max(), np.abs(work).max(), diss.max())
    return np.abs(residual).max() / scale, scale


GAIT_ON_WALL = Drive(kind="rotating_contraction", gamma0=1.2, omega=2 * math.pi / 1.15,
                     axis0=math.pi / 2, spin=0.87 * math.pi / 1.15)  # Fig. 9's, axis turned


@pytest.mark.parametrize("drive", [None, GAIT_ON_WALL], ids=["passive", "fig9_gait"])
def test_energy_balance_of_a_disk_switching_adhesion_on_a_wall(drive):
    # Moderate adhesion (face equilibrium sqrt(41/4e7) = 1.0 mm) and strong impact
    # damping, so that after each release the body stays within a few mm and the next
    # switch-on pulls it back: every switch does work.  (The disk rolls down the wall,
    # about 1 m/s; measured residuals: 1.5e-7 passive, 8.6e-7 driven.)
    model, ba = wall_disk(4e7, 40.0, drive=drive)
    o, on, batch = wall_run(model, ba, period=0.3, t_end=3.0, tol=1e-6)
    rel, scale = relative_residual(o)
    assert rel < 1e-5, rel
    d = o[:, layout.O_MIN_DISTANCE]
    assert d.min() > 0.0
    switches = np.flatnonzero(np.diff(on.astype(int)))  # row i -> i + 1 switched
    assert len(switches) == 10
    booked = np.diff(o[:, layout.O_WORK])[switches]
    assert np.abs(booked).min() > 0.5  # J/m: every switch books a real amount of work
    assert booked[0] > 100.0  # the first release: W rises by the well's depth
    if drive is None:  # periodic: each release lets go, each switch-on re-attaches
        for s0, s1 in zip(switches[:-1], switches[1:], strict=True):
            seg = d[s0 + 1:s1 + 1]
            if on[s0 + 1]:
                assert seg[-1] < 1.0e-3, (s0, seg[-1])
            else:
                assert seg[-1] > 2e-3, (s0, seg[-1])
    else:
        assert np.abs(o[:, layout.O_WORK]).max() > 1e3  # actuator and switches did work


def test_strong_adhesion_holds_a_disk_on_the_wall_and_without_it_it_falls():
    # deep well (face equilibrium sqrt(5/4e8) = 0.11 mm): the disk rolls down < 1 mm in 1 s
    # (measured: 0.31 mm, rolling at 0.31 mm/s, its nearest point steady at 0.103 mm)
    model, ba = wall_disk(4e8, 4.0)
    y = initial_state(model, clearance=0.2e-3)
    on = BodyBatch([model], y[None], tol=1e-6)
    on.advance(1.0)
    drop_on = y[layout.Q_Y] - on.state[0, layout.Q_Y]
    assert 0.0 < drop_on < 1e-3, drop_on
    assert on.observe()[0, layout.O_MIN_DISTANCE] < 0.15e-3  # still stuck
    # the same body with no attraction, started 1.3 mm off the wall: repulsion pushes it
    # out to ~2.8 mm, where friction is weak, and it rolls down (measured: 1.59 m in 1 s;
    # a disk rolling without resistance: g t^2 / 3 = 3.3 m, free fall 4.9 m)
    off_model, _ = wall_disk(4e8, 4.0, beta_a_initial=0.0)
    y_off = initial_state(off_model, clearance=1.3e-3)
    off = BodyBatch([off_model], y_off[None], tol=1e-6)
    off.advance(1.0)
    drop_off = y_off[layout.Q_Y] - off.state[0, layout.Q_Y]
    assert drop_off > 1.0 and drop_off > 1e3 * drop_on, (drop_off, drop_on)
    assert off.observe()[0, layout.O_MIN_DISTANCE] > 2e-3  # m: let go of the wall


def _held_on_wall(beta_a_over_alpha_r=4e8, beta_r_over_alpha_r=40.0):
    """The deep-well disk of the Climb task, settled against the wall for 0.3 s."""
    model, ba = wall_disk(beta_a_over_alpha_r, beta_r_over_alpha_r, beta_d_at_d0=0.0)
    batch = BodyBatch([model], initial_state(model, clearance=0.4e-3)[None], tol=1e-6)
    batch.advance(0.3)
    return batch, ba


def test_a_ramped_release_lets_the_body_follow_and_a_jump_throws_it_off():
    # release 70 % of a deep well (Climb's 4e8 alpha_r) over one 0.02 s control step:
    # in one jump, the freed repulsion throws the body off the wall; spread over ten
    # pieces it stays within a millimetre (measured in the Climb env: 0.64 m against
    # 0.33-0.54 mm for a release to level 0.3)
    jump, ba = _held_on_wall()
    ramp, _ = _held_on_wall()
    jump.set_adhesion(0.3 * ba)
    jump.advance(0.02)
    ramp.ramp_adhesion(np.array([0.3 * ba]), np.array([True]), 0.02)
    assert ramp.status[0] == layout.STATUS_OK and jump.status[0] == layout.STATUS_OK
    assert ramp.t[0] == pytest.approx(jump.t[0], abs=1e-12)
    assert ramp.prm[0, layout.P_BETA_A] == pytest.approx(0.3 * ba, rel=1e-12)
    d_jump = jump.observe()[0, layout.O_MIN_DISTANCE]
    d_ramp = ramp.observe()[0, layout.O_MIN_DISTANCE]
    assert d_ramp < 1e-3 < 10 * d_ramp < d_jump, (d_ramp, d_jump)


def test_a_ramp_books_each_piece_and_keeps_the_balance():
    batch, ba = _held_on_wall()
    o0 = batch.observe()
    for level in (0.3, 1.0, 0.6, 1.0):
        batch.ramp_adhesion(np.array([level * ba]), np.array([True]), 0.02)
    rows = np.concatenate([o0, batch.observe()])
    mech, work, diss = energy_rows(rows)
    residual = (mech[1] - mech[0]) - (work[1] - work[0]) + (diss[1] - diss[0])
    assert abs(work[1] - work[0]) > 1e3  # J/m: the releases did real work
    assert abs(residual) < 1e-5 * np.abs(mech).max(), residual
    # a body outside the mask keeps its beta_a and is only advanced
    two = BodyBatch([batch.models[0]] * 2, np.repeat(batch.state[:1], 2, axis=0), tol=1e-6)
    two.ramp_adhesion(np.array([0.5 * ba, 0.5 * ba]), np.array([True, False]), 0.02)
    assert two.prm[1, layout.P_BETA_A] == batch.prm[0, layout.P_BETA_A]
    assert two.prm[0, layout.P_BETA_A] == pytest.approx(0.5 * ba, rel=1e-12)
