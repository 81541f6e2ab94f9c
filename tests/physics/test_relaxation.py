"""Relaxation (integrator.relaxation, BodyBatch(energy_control="relaxation")): each step's
energy balance closed by construction.

Each accepted step is rescaled by the gamma near 1 at which
E(y + gamma D) - E(y) = gamma (dW - dD); the balance of a whole run then holds to the
round-off of its steps, whatever the tolerance, where the energy test holds it only to
its bound.  Everything else stays as the energy test's stepper has it: the same result
at width 1 and in lanes, bit for bit, and reruns identical.
"""

from __future__ import annotations

import numpy as np
import pytest

from contractile_gym.paper import fig4_friction_disk, fig9_crawler, soft_couple_disk
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.energy_balance import balance
from tests.physics.test_lane_stepper import _batch, _run


def _run_balance(model, state, t_end: float, tol: float, control: str,
                 dt: float = 0.01) -> tuple[float, BodyBatch]:
    batch = BodyBatch([model], state[None], tol=tol, energy_control=control)
    rows = [batch.observe()]
    while batch.t[0] < t_end - 1e-12:
        batch.advance(min(dt, t_end - batch.t[0]))
        rows.append(batch.observe())
    bal = balance(np.stack(rows))
    return float(np.abs(bal.residual_extreme[0]) / bal.scale[0]), batch


# (case, bound on the run's relative residual, and on it / the energy test's): ~1e3 steps
# closed to ~1e-14 each; the rigid disk's stiffest friction also takes steps below
# integrator.ENERGY_MIN_STEP, which are taken as they are when no gamma closes them
CLOSED = [(fig9_crawler, 1e-9, 1e-2), (soft_couple_disk, 1e-9, 1e-2),
          (fig4_friction_disk, 1e-5, 0.5)]


@pytest.mark.parametrize("case, bound, gain", CLOSED)
def test_the_balance_of_a_run_closes_at_a_loose_tolerance(case, bound, gain):
    model, state = case()
    rel_relaxed, batch = _run_balance(model, state, 0.5, 1e-2, "relaxation")
    rel_tested, _ = _run_balance(model, state, 0.5, 1e-2, "energy_test")
    assert batch.status[0] == layout.STATUS_OK
    assert rel_relaxed < bound, rel_relaxed
    assert rel_relaxed < gain * rel_tested, (rel_relaxed, rel_tested)
    assert batch.counters[0, 0] > 50  # it really stepped


def test_a_relaxed_run_is_accurate_to_its_tolerance():
    """Relaxation moves a step by O(h^p): the state stays within the tolerance's reach of a
    resolved run (the Fig. 9 crawler over 0.3 s, centroid within 1e-2 d0 at tol 1e-5)."""
    model, state = fig9_crawler()
    ref = BodyBatch([model], state[None], tol=1e-9)
    ref.advance(0.3)
    relaxed = BodyBatch([model], state[None], tol=1e-5, energy_control="relaxation")
    relaxed.advance(0.3)
    d0 = ref.prm[0, layout.P_D0]
    assert np.hypot(*(relaxed.state[0, :2] - ref.state[0, :2])) < 1e-2 * d0


@pytest.mark.parametrize("kind", ["couple", "rotating_contraction"])
def test_relaxed_lanes_step_each_body_as_the_scalar_stepper(kind):
    def relaxed(b: BodyBatch) -> BodyBatch:
        b.energy_control = "relaxation"
        return b
    lanes = _run(relaxed(_batch(19, kind)), "advance_lanes")
    scalar = _run(relaxed(_batch(19, kind)), "advance_serial")
    again = _run(relaxed(_batch(19, kind)), "advance_serial")
    for a, b, c in zip(lanes, scalar, again, strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(b, c)


def test_an_unknown_energy_control_is_refused():
    model, state = fig9_crawler()
    with pytest.raises(ValueError, match="energy_control must be one of"):
        BodyBatch([model], state[None], energy_control="none")
