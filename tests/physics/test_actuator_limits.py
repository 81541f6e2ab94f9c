"""Actuator bounds of the contraction mode (physics/model/actuation.py: apply_commands).

A bound on the reactive couple |Q|_F or on the actuator power |vol Q . X| at the start of
the control interval scales the commanded rate by the largest s in [0, 1] that meets it.
Checked on the realised couple and power of the observation rows (layout.O_Q, O_POWER)
right after the drive rows are written, i.e. at the start of the interval.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from contractile_gym.paper import fig9_crawler
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import actuation, layout
from contractile_gym.physics.model.params import Drive

DT = 0.02
MAX_RATE = 2.0
FROB2 = actuation.frob2_limit(1.3)
N = 24


def moving_batch(seed=1, warmup=20):
    """N crawler bodies (Fig. 9's soft disk, contraction-rate drive) after ``warmup``
    intervals of random commands, so that P, dP/dt and G differ from body to body."""
    model = dataclasses.replace(fig9_crawler()[0], drive=Drive(kind="contraction_rate"))
    y = fig9_crawler()[1]
    batch = BodyBatch([model] * N, np.stack([y] * N), tol=1e-4)
    rng = np.random.default_rng(seed)
    scale = np.ones(N)
    for _ in range(warmup):
        apply(batch, rng.uniform(-1, 1, (N, 3)), scale)
        batch.advance(DT)
    return batch, rng


def apply(batch, cmd, scale, frob2=FROB2, **bounds):
    actuation.apply_commands(cmd, np.ones(len(batch), bool), actuation.COMMAND_CONTRACTION,
                             batch.t, batch.state, batch.prm, batch.drive, MAX_RATE, frob2, DT,
                             scale, **bounds)


def start_values(batch):
    """(|Q|_F, power, X) at the start of the interval (the drive rows just written)."""
    o = batch.observe()
    q = np.linalg.norm(o[:, layout.O_Q:layout.O_Q + 4], axis=1)
    x = batch.drive[:, [layout.DR_X11, layout.DR_X12, layout.DR_X21]].copy()
    return q, o[:, layout.O_POWER], x


def commanded(batch, cmd, frob2=FROB2, **bounds):
    """Apply ``cmd`` to a copy of the drive rows; (|Q|, power, X, scale, factors)."""
    saved = batch.drive.copy()
    scale = np.zeros(len(batch))
    factors = np.full((len(batch), actuation.NFACTORS), np.nan)
    apply(batch, cmd, scale, frob2, factors_out=factors, **bounds)
    q, p, x = start_values(batch)
    batch.drive[:] = saved
    return q, p, x, scale, factors


def test_no_bound_is_bit_for_bit_the_unbounded_command():
    batch, rng = moving_batch()
    cmd = rng.uniform(-1.2, 1.2, (N, 3))
    ref_drive, ref_scale = batch.drive.copy(), np.zeros(N)
    actuation.apply_commands(cmd, np.ones(N, bool), actuation.COMMAND_CONTRACTION, batch.t,
                             batch.state, batch.prm, ref_drive, MAX_RATE, FROB2, DT, ref_scale)
    for bounds in ({}, dict(couple_max=np.inf), dict(couple_max=np.inf, power_max=np.inf)):
        drive, scale = batch.drive.copy(), np.zeros(N)
        factors = np.zeros((N, actuation.NFACTORS))
        actuation.apply_commands(cmd, np.ones(N, bool), actuation.COMMAND_CONTRACTION, batch.t,
                                 batch.state, batch.prm, drive, MAX_RATE, FROB2, DT, scale,
                                 factors_out=factors, **bounds)
        np.testing.assert_array_equal(drive, ref_drive)
        np.testing.assert_array_equal(scale, ref_scale)
        np.testing.assert_array_equal(factors[:, actuation.FACTOR_STRETCH], ref_scale)
        np.testing.assert_array_equal(factors[:, 1:], 1.0)
    # couple mode ignores the bounds (its couple is bounded by max_couple)
    couple_drive = np.zeros((N, layout.ND))
    outs = []
    for bounds in ({}, dict(couple_max=10.0, power_max=10.0)):
        drive, scale = couple_drive.copy(), np.zeros(N)
        actuation.apply_commands(cmd[:, :2], np.ones(N, bool), actuation.COMMAND_COUPLE,
                                 batch.t, batch.state, batch.prm, drive, 2e3, FROB2, DT, scale,
                                 **bounds)
        outs.append((drive, scale))
    np.testing.assert_array_equal(outs[0][0], outs[1][0])
    np.testing.assert_array_equal(outs[0][1], outs[1][1])


def test_bounds_must_be_positive():
    batch, rng = moving_batch(warmup=0)
    for bounds in (dict(couple_max=0.0), dict(power_max=-1.0), dict(couple_max=np.nan)):
        with pytest.raises(ValueError, match="must be > 0"):
            apply(batch, np.zeros((N, 3)), np.zeros(N), **bounds)


@pytest.mark.parametrize("which", ["couple", "power"])
def test_bound_is_met_at_the_start_of_the_interval_by_the_largest_factor(which):
    batch, rng = moving_batch()
    cmd = rng.uniform(-1, 1, (N, 3))
    # the stretch bound off here (G is near it after the warm-up), so the bound under
    # test acts alone; the combination is checked below
    inf = np.inf
    q0, p0, _, _, _ = commanded(batch, np.zeros((N, 3)), inf)  # s = 0: the elastic couple
    qf, pf, x1, s1, _ = commanded(batch, cmd, inf)  # the full command, s = 1
    assert np.all(s1 == 1.0)
    key = "couple_max" if which == "couple" else "power_max"
    col = actuation.FACTOR_COUPLE if which == "couple" else actuation.FACTOR_POWER
    # |Q| is mostly the elastic couple |Q(0)|, so each body gets its own bound: halfway
    # from |Q(0)| to |Q(1)|, or half of |P(1)|; every fourth body a bound it meets anyway
    full = qf if which == "couple" else np.abs(pf)
    start = q0 if which == "couple" else np.zeros(N)
    bounds = np.where(full > start, 0.5 * (start + full), 0.0)
    bounds[::4] = 2.0 * full[::4]
    bounds[bounds == 0.0] = 2.0 * full[bounds == 0.0]
    exceeded = full > bounds
    assert exceeded.sum() >= N // 3
    value, x, s, f = np.zeros(N), np.zeros((N, 3)), np.zeros(N), np.zeros((N, 3))
    for b in range(N):
        qb, pb, xb, sb, fb = commanded(batch, cmd, inf, **{key: float(bounds[b])})
        value[b] = qb[b] if which == "couple" else abs(pb[b])
        x[b], s[b], f[b] = xb[b], sb[b], fb[b]
    # the realised value meets the bound: at it where the command exceeded it
    assert np.all(value <= bounds * (1 + 1e-9)), (value / bounds).max()
    np.testing.assert_allclose(value[exceeded], bounds[exceeded], rtol=1e-9)
    assert np.all(f[exceeded, col] < 1.0) and np.all(f[~exceeded, col] == 1.0)
    np.testing.assert_array_equal(s, f[:, col])
    # the direction is kept: X = s X(s = 1) = s max_rate clip(cmd)
    np.testing.assert_allclose(x, s[:, None] * x1, rtol=1e-14)
    np.testing.assert_allclose(x, s[:, None] * MAX_RATE * np.clip(cmd, -1, 1), rtol=1e-14)
    # the largest such factor: 1e-6 more breaks the bound
    q2, p2, _, _, _ = commanded(batch, cmd * np.minimum(1.0, s * (1 + 1e-6))[:, None], inf)
    value2 = q2 if which == "couple" else np.abs(p2)
    assert np.all(value2[exceeded] > bounds[exceeded])


def test_both_bounds_together_and_a_body_past_the_couple_bound():
    batch, rng = moving_batch(seed=5)
    cmd = rng.uniform(-1, 1, (N, 3))
    q0, _, _, _, _ = commanded(batch, np.zeros((N, 3)))
    q1, p1, _, _, _ = commanded(batch, cmd)
    qmax, pmax = float(np.percentile(q1, 40)), float(np.percentile(np.abs(p1), 60))
    q, p, x, s, f = commanded(batch, cmd, couple_max=qmax, power_max=pmax)
    assert np.all(q <= np.maximum(qmax, q0) * (1 + 1e-9))
    assert np.all(np.abs(p) <= pmax * (1 + 1e-9))
    for col in (actuation.FACTOR_COUPLE, actuation.FACTOR_POWER, actuation.FACTOR_STRETCH):
        assert (f[:, col] < 1).any()
    # each factor is that of its bound alone; the final one is their min
    _, _, _, s_stretch, _ = commanded(batch, cmd)
    np.testing.assert_array_equal(f[:, actuation.FACTOR_STRETCH], s_stretch)
    np.testing.assert_array_equal(s, f.min(axis=1))
    # a bound below the elastic couple |Q(0)|: the command may only lower |Q| (|Q(s)| is
    # convex in s: a factor in (0, 1) returns it to |Q(0)|, 0 when it would rise at once)
    low = float(q0.min()) * 0.5
    q, p, x, s, f = commanded(batch, cmd, np.inf, couple_max=low)
    assert np.all(q <= q0 * (1 + 1e-9))
    fc = f[:, actuation.FACTOR_COUPLE]
    mid, zero = (fc > 0) & (fc < 1), fc == 0
    assert mid.sum() >= 2 and zero.sum() >= 2
    np.testing.assert_allclose(q[mid], q0[mid], rtol=1e-9)
    q3, _, _, _, _ = commanded(batch, cmd * 1e-3, np.inf)
    assert np.all(q3[zero] > q0[zero])
