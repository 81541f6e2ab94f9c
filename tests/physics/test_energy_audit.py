"""Energy audit: the balance residual of env episodes, and the step control that holds it.

r = Delta(K + U + Phi + W) - Delta W_act + Delta D against the mechanical energy scale
(contractile_gym.physics.model.energy_balance).  Bounds (the audit's, benchmarks/energy_audit.py):
r / scale <= 1e-3 (no pattern creates energy) and |r| / scale <= 1e-2.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.energy_balance import balance, energy_scale, muv_dissipation
from contractile_gym.physics.solver.integrator import (
    COUNT_ACCEPTED,
    COUNT_ENERGY_LIMITED,
    COUNT_ENERGY_REJECTED,
    COUNT_REJECTED,
)
from contractile_gym.scenarios import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from energy_audit import actions_of, run_pattern  # noqa: E402

CREATED = 1e-3
LOST = 1e-2


# --------------------------------------------------------------------------- the function
def _rows(k, u, phi, w, diss, work):
    rows = np.zeros((len(k), layout.NO))
    rows[:, layout.O_KINETIC] = k
    rows[:, layout.O_GRAVITY] = u
    rows[:, layout.O_ELASTIC] = phi
    rows[:, layout.O_CONTACT] = w
    rows[:, layout.O_DISSIPATED] = diss
    rows[:, layout.O_WORK] = work
    return rows


def test_balance_of_synthetic_rows():
    # E: 100 -> 130 (gravity +20, kinetic +5, elastic +5), work 50, dissipation 25: r = +5
    rows = _rows(k=[0.0, 40.0, 5.0], u=[100.0, 90.0, 120.0], phi=[0.0, 2.0, 5.0],
                 w=[3.0, -1.0, 3.0], diss=[10.0, 20.0, 35.0], work=[0.0, 30.0, 50.0])
    bal = balance(rows)
    assert bal.energy_change == pytest.approx(30.0)
    assert bal.work == pytest.approx(50.0)
    assert bal.dissipated == pytest.approx(25.0)
    assert bal.residual == pytest.approx(5.0)
    # scale: max_t K + |U - U0| + Phi + |W - W0| = max(0, 40+10+2+4, 5+20+5+0) = 56
    assert bal.scale == pytest.approx(56.0)
    assert bal.relative == pytest.approx(5.0 / 56.0)
    # r(t) = 0, (131 - 103) - 30 + 10 = +8, +5: the extreme is +8
    assert bal.residual_extreme == pytest.approx(8.0)
    # a batch axis gives the same per body
    both = balance(np.stack([rows, rows], axis=1))
    np.testing.assert_allclose(both.residual, [5.0, 5.0])
    np.testing.assert_allclose(energy_scale(np.stack([rows, rows], axis=1)), [56.0, 56.0])


def test_muv_part_is_exact_for_a_held_contraction_rate():
    """Contraction mode, X = max_rate [[0, 1], [0, 0]] held: M = vol mu_v |X|^2 T, and it
    is part of both the work and the dissipation (so Delta D >= M)."""
    steps = 10
    venv = gym.make_vec("ContractileCrawl-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        action_mode="contraction")
    env = venv.unwrapped
    venv.reset(seed=0)
    rows = [env.batch.observe()]
    for _ in range(steps):
        venv.step(np.tile([0.0, 1.0, 0.0], (2, 1)))
        rows.append(env.batch.observe())
    rows = np.stack(rows)
    prm = env.batch.prm
    assert np.all(env.core.scale == 1.0)  # the stretch bound did not scale the rate
    m = muv_dissipation(rows, prm, env.batch.iprm, env.dt)
    rate = env.config.max_rate
    expected = prm[:, layout.P_VOL] * prm[:, layout.P_MUV] * rate**2 * steps * env.dt
    np.testing.assert_allclose(m, expected, rtol=1e-9)
    bal = balance(rows, muv=m)
    assert np.all(bal.dissipated > m)
    assert np.all(bal.work > 0.5 * m)
    venv.close()


def test_bad_rows_are_refused():
    with pytest.raises(ValueError):
        balance(np.zeros((3, 5)))


# --------------------------------------------------------------------------- step control
def _fig9_integrals(tol: float, offset: float, t_end: float, mu_v: float | None = None):
    """(dissipation, work) gained over t_end by Fig. 9 without friction, the running
    integrals starting at ``offset`` J (optionally with another mu_v)."""
    cfg = load_scenario("fig9_frictionless")
    model = cfg.model
    if mu_v is not None:
        model = dataclasses.replace(model, material=dataclasses.replace(model.material,
                                                                        mu_v=mu_v))
    y0 = cfg.state0.copy()
    y0[layout.Z_DISSIPATED] = offset
    y0[layout.Z_WORK] = offset
    batch = BodyBatch([model], y0[None], tol=tol)
    batch.advance(t_end)
    y = batch.state[0]
    return y[layout.Z_DISSIPATED] - offset, y[layout.Z_WORK] - offset


def test_energy_integrals_are_controlled_per_step_not_by_their_total():
    """Fig. 9 without friction over 0.25 s (before its trajectory becomes sensitive to the
    tolerance), tol 1e-3 against a tol 1e-9 reference: the dissipation within 0.1 J
    (2.6e-4 of 387.6 J) and the work within 0.2 J, whether the running integrals start at
    0 or at 1e6 J (the error weight of the integrals must not grow with their total)."""
    ref_d, ref_w = _fig9_integrals(1e-9, 0.0, 0.25)
    assert ref_d == pytest.approx(387.618, abs=0.01)  # the converged value
    for offset in (0.0, 1e6):
        d, w = _fig9_integrals(1e-3, offset, 0.25)
        assert abs(d - ref_d) < 0.1, (offset, d, ref_d)
        assert abs(w - ref_w) < 0.2, (offset, w, ref_w)


def test_net_work_is_held_when_mu_v_dominates():
    """mu_v = 1e6 Pa s (the couple mode's): work and dissipation are each ~3.7e5 J over
    0.25 s, 250 x the mechanical energy, and only their difference (-70.58 J) enters the
    balance.  At tol 1e-3 it is within 0.15 J of the tol 1e-9 reference (it was 0.30 J
    off when the integrals were weighted by their totals)."""
    ref_d, ref_w = _fig9_integrals(1e-9, 0.0, 0.25, mu_v=1e6)
    assert ref_d > 3e5 and ref_w - ref_d == pytest.approx(-70.58, abs=0.01)
    d, w = _fig9_integrals(1e-3, 0.0, 0.25, mu_v=1e6)
    assert abs((w - d) - (ref_w - ref_d)) < 0.15, (w - d, ref_w - ref_d)


def test_counters_say_which_test_set_the_steps():
    """Fig. 9 without friction over 0.25 s: at tol 1e-3 the energy test sets the size of
    nearly every step (97 % when measured) and rejects most of the rejected ones; at tol
    1e-9 the ordinary error test holds the balance by itself (the bound is ~ sqrt(tol))."""
    cfg = load_scenario("fig9_frictionless")
    share = {}
    for tol in (1e-3, 1e-9):
        batch = BodyBatch([cfg.model], cfg.state0[None], tol=tol)
        batch.advance(0.25)
        c = batch.counters[0]
        assert 0 <= c[COUNT_ENERGY_LIMITED] <= c[COUNT_ACCEPTED], c
        assert 0 <= c[COUNT_ENERGY_REJECTED] <= c[COUNT_REJECTED], c
        share[tol] = (c[COUNT_ENERGY_LIMITED] / c[COUNT_ACCEPTED],
                      c[COUNT_ENERGY_REJECTED] / max(c[COUNT_REJECTED], 1))
    assert share[1e-3][0] > 0.8 and share[1e-3][1] > 0.5, share
    assert share[1e-9][0] < 0.01 and share[1e-9][1] < 0.2, share


# --------------------------------------------------------------------------- reduced audit
FAST_CASES = [
    # (task, mode, pattern): the worst patterns of the audit before the step control
    ("crawl", "contraction", "bang1-i0"),
    ("crawl", "contraction", "random"),
    ("crawl", "contraction", "bang10-i0"),
    ("crawl", "couple", "bang2-i0"),
    ("jump", "couple", "bang5-i0"),
    # Climb: the adhesions made and released (its last channel) and random; Reach
    ("climb", "contraction", "bang5-i3"),
    ("climb", "couple", "random"),
    ("reach", "contraction", "random"),
]


@pytest.mark.parametrize("task, mode, pattern", FAST_CASES)
def test_reduced_audit(task, mode, pattern):
    """3 episodes of 150 steps (3 s) at the default tolerance."""
    r = run_pattern(task, mode, pattern, episodes=3, steps=150, tol=None, seed=0)
    assert r["failed"] == 0
    rel = np.array(r["relative"])
    assert np.all(rel <= CREATED), rel
    assert np.all(rel >= -LOST), rel


SLOW_CASES = [(t, m, p) for t in ("crawl", "jump") for m in ("contraction", "couple")
              for p in ("random", "bang1-i0", "bang2-i0", "bang5-i0", "bang10-all",
                        "const+i1", "const-1")]
# Reach and Climb (its adhesions switched on their own too): their worst patterns
SLOW_CASES += [("reach", "contraction", p) for p in ("random", "bang1-i0", "bang5-i0",
                                                     "const-1")]
SLOW_CASES += [("climb", "contraction", p) for p in ("random", "bang10-i3")]
SLOW_CASES += [("reach", "couple", "random"), ("climb", "couple", "random")]
# Known: adhesions made and released every step lose up to 7.5e-2 of Climb's energy scale
# over an episode (benchmarks/README.md, energy audit): numerical loss beyond the 1e-2
# bound, though never creation.  Strict, so that a fix shows.
SLOW_CASES += [pytest.param("climb", "contraction", "bang1-i3", marks=pytest.mark.xfail(
    strict=True, reason="adhesion switched every step loses more than 1e-2 of E"))]


@pytest.mark.slow
@pytest.mark.parametrize("task, mode, pattern", SLOW_CASES)
def test_full_length_audit(task, mode, pattern):
    """4 full episodes (500 jump / 1000 the others' steps) of each worst pattern."""
    r = run_pattern(task, mode, pattern, episodes=4, steps=None, tol=None, seed=1)
    assert r["failed"] == 0
    rel = np.array(r["relative"])
    assert np.all(rel <= CREATED), rel
    assert np.all(rel >= -LOST), rel


def test_patterns_are_what_they_say():
    rng = np.random.default_rng(0)
    a = np.stack([actions_of("bang2-i0", k, 1, 3, rng)[0] for k in range(6)])
    np.testing.assert_array_equal(a[:, 0], [1, 1, -1, -1, 1, 1])
    assert np.all(a[:, 1:] == 0)
    np.testing.assert_array_equal(actions_of("const+i1", 0, 2, 3, rng), [[0, 1, 0]] * 2)
    np.testing.assert_array_equal(actions_of("const-1", 0, 1, 2, rng), [[-1, -1]])
    assert math.isclose(np.abs(actions_of("random", 0, 100, 3, rng)).max(), 1.0, abs_tol=0.05)
