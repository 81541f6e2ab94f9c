"""Exact checks (docs/physics.md, What the tests check): equilibrium, contact and shear
frequencies, tangential momentum, constraints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from contractile_gym.paper import D0, resting_square, soft_couple_disk
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import boundary_moments
from contractile_gym.physics.model.params import BodyModel, Contact, Material, Support
from contractile_gym.physics.model.shapes import disk, square
from contractile_gym.physics.model.state import initial_state, nearest_distance


def sample(batch, t_end, dt, column):
    ts, vals = [], []
    while batch.t[0] < t_end - 1e-12:
        batch.advance(dt)
        ts.append(batch.t[0])
        vals.append(batch.state[0, column])
    return np.array(ts), np.array(vals)


def zero_crossing_frequency(ts, x):
    """Angular frequency from the linearly interpolated zero crossings of x."""
    s = np.sign(x)
    i = np.flatnonzero(s[1:] != s[:-1])
    tz = ts[i] - x[i] * (ts[i + 1] - ts[i]) / (x[i + 1] - x[i])
    return math.pi / np.mean(np.diff(tz))


def test_square_released_flat_settles_at_d0():
    model = resting_square(beta_d=1.0)  # the paper's Fig. 3 damping
    y = initial_state(model, clearance=1.5 * D0)
    batch = BodyBatch([model], y[None], tol=1e-8)
    batch.advance(3.0)
    pm = np.eye(2)
    gap = nearest_distance(model, batch.state[0, :2], pm)
    assert gap == pytest.approx(D0, rel=1e-6)
    assert abs(batch.state[0, layout.V_Y]) < 1e-9


def test_square_vertical_oscillation_frequency():
    model = resting_square(beta_d=0.0)
    y = initial_state(model, clearance=D0 * (1 + 1e-4))
    batch = BodyBatch([model], y[None], tol=1e-10)
    ts, yc = sample(batch, 0.3, 2e-4, layout.Q_Y)
    omega = zero_crossing_frequency(ts, yc - (0.5 + D0))
    # exact linear stiffness: nu_r alpha_r int d^-(nu_r+1) dA over every face
    prm, iprm, verts, _ = model.pack()
    m9 = boundary_moments(prm, iprm, verts, 0.5 + D0, 0.0, 1.0, 9)[0]
    omega_exact = math.sqrt(8 * prm[layout.P_ALPHA_R] * m9 / prm[layout.P_MASS])
    assert omega == pytest.approx(omega_exact, rel=2e-3)
    assert omega == pytest.approx(math.sqrt(8 * 9.81 / D0), rel=1e-2)  # leading order


@pytest.mark.parametrize("shape", [disk(1.0), square(1.0)])
@pytest.mark.parametrize("mode", ["kappa", "chi"])
def test_free_shear_mode_frequency_and_decay(shape, mode):
    """Free soft body (no gravity, support far away): one shear mode.

    Linearising phi = c1 (|F|^2 - 2) about F = I gives Phi = 4 c1 vol kappa^2 and
    K = K_e kappa'^2 / 2, hence omega^2 = 8 c1 vol / K_e (16 c1/(rho R^2) for the disk,
    48 c1/(rho L^2) for the square).  The estimate 4 c1 vol / K_e would be a factor 2
    off (it takes the shear modulus as c1 instead of 2 c1); the decay rate
    mu vol / K_e agrees.
    """
    rho, c1, mu = 400.0, 6e4, 5.0
    model = BodyModel(shape=shape, material=Material(density=rho, c1=c1, mu=mu),
                      gravity=(0.0, 0.0), contact=Contact(alpha_r=1e-18))
    amp = 1e-4
    kw = {"kappa": amp} if mode == "kappa" else {"chi": 1.0 + amp}
    y = initial_state(model, position=(0.0, 50.0), **kw)
    batch = BodyBatch([model], y[None], tol=1e-10)
    col = layout.Q_KA if mode == "kappa" else layout.Q_CH
    ts, x = sample(batch, 1.0, 2e-4, col)
    x = x - (0.0 if mode == "kappa" else 1.0)
    vol = shape.area
    ke = rho * np.trace(shape.second_moment())
    omega0 = math.sqrt(8 * c1 * vol / ke)
    decay = mu * vol / ke
    omega_d = zero_crossing_frequency(ts, x)
    assert omega_d == pytest.approx(math.sqrt(omega0**2 - decay**2), rel=5e-3)
    # decay: amplitude envelope from the extrema, log-linear fit
    i = np.flatnonzero((np.abs(x[1:-1]) >= np.abs(x[:-2])) & (np.abs(x[1:-1]) >= np.abs(x[2:])))
    rate = -np.polyfit(ts[i + 1], np.log(np.abs(x[i + 1])), 1)[0]
    assert rate == pytest.approx(decay, rel=2e-2)


def test_frictionless_contact_conserves_tangential_momentum():
    """A soft, spinning disk bouncing on a tilted, frictionless, damped support.

    Gravity is normal to the support, so every force on the body is along n."""
    a = 0.4
    n = (math.sin(a), math.cos(a))
    g = 9.81
    model = BodyModel(shape=disk(1.0), material=Material(density=400, c1=6e4, mu=100),
                      support=Support(normal=n), gravity=(-g * n[0], -g * n[1]),
                      contact=Contact(nu_d=2, beta_d=1e-1 * D0**2))
    tau = np.array([-n[1], n[0]])
    y = initial_state(model, clearance=0.05, velocity=tuple(3.0 * tau), angular_velocity=2.0,
                      kappa=0.05)
    batch = BodyBatch([model], y[None], tol=1e-6)
    p_start = batch.state[0, [layout.V_X, layout.V_Y]] @ tau
    bounced = False
    for _ in range(100):
        batch.advance(0.01)
        bounced |= batch.observe()[0, 7] < 2 * D0
        p = batch.state[0, [layout.V_X, layout.V_Y]] @ tau
        assert abs(p - p_start) <= 1e-12 * abs(p_start)
    assert bounced


def test_constraints_hold_to_round_off_over_1e5_steps():
    model, y = soft_couple_disk()
    batch = BodyBatch([model], y[None], tol=1e-8)
    worst_p = worst_g = g_travel = 0.0
    while batch.counters[0, 0] < 100_000:
        batch.advance(0.05)
        o = batch.observe()[0]
        worst_p = max(worst_p, abs(np.linalg.det(o[8:12].reshape(2, 2)) - 1))
        worst_g = max(worst_g, abs(np.linalg.det(o[16:20].reshape(2, 2)) - 1))
        g_travel = max(g_travel, abs(batch.state[0, layout.G_CH] - 1))
    assert worst_p < 1e-10 and worst_g < 1e-10
    assert g_travel > 1e-2  # G really evolved


def test_rigid_body_stays_rigid():
    model = resting_square(beta_d=1.0)
    y = initial_state(model, clearance=0.2, angle=0.3, angular_velocity=3.0)
    batch = BodyBatch([model], y[None], tol=1e-6)
    for _ in range(50):
        batch.advance(0.02)
        pm = batch.observe()[0, 8:12].reshape(2, 2)
        assert np.abs(pm.T @ pm - np.eye(2)).max() < 1e-14
    assert batch.state[0, layout.Q_KA] == 0.0 and batch.state[0, layout.Q_CH] == 1.0
