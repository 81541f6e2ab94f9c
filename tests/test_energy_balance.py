"""Energy balance (PHYSICS.md sect. 7): the first measure of a correct integrator.

Residual = Delta(K + U + Phi + W) - int (P_ext - D) dt, relative to the run's energy
scale (the largest term of the balance).  Bar of the issue: 1e-5 over 2 s.
"""

from __future__ import annotations

import numpy as np
import pytest

from contractile_gym.physics import energy as E
from contractile_gym.physics.system import BodyBatch
from tests.models import fig4_friction_disk, fig9_crawler, soft_couple_disk


def run_balance(model, state, t_end, tol, dt=0.01):
    batch = BodyBatch([model], state[None], tol=tol)
    rows = [batch.observe()[0]]
    while batch.t[0] < t_end - 1e-12:
        batch.advance(min(dt, t_end - batch.t[0]))
        rows.append(batch.observe()[0])
    o = np.array(rows)
    mech = o[:, E.O_KINETIC] + o[:, E.O_GRAVITY] + o[:, E.O_ELASTIC] + o[:, E.O_CONTACT]
    work = o[:, E.O_WORK] - o[0, E.O_WORK]
    diss = o[:, E.O_DISSIPATED] - o[0, E.O_DISSIPATED]
    residual = (mech - mech[0]) - work + diss
    variation = (o[:, E.O_KINETIC] + np.abs(o[:, E.O_GRAVITY] - o[0, E.O_GRAVITY])
                 + o[:, E.O_ELASTIC] + np.abs(o[:, E.O_CONTACT] - o[0, E.O_CONTACT]))
    scale = max(variation.max(), np.abs(work).max(), diss.max())
    return np.abs(residual).max() / scale, o, batch


def test_rigid_disk_with_stiffest_friction():
    model, state = fig4_friction_disk()
    rel, o, batch = run_balance(model, state, 2.0, tol=1e-6)
    assert rel < 1e-5, rel
    assert o[:, E.O_DISSIPATED].max() > 1e3  # friction and damping really acted (J)
    assert o[:, E.O_MIN_DISTANCE].min() > 0.0


@pytest.mark.parametrize("case", [soft_couple_disk, fig9_crawler])
def test_soft_contractile_run(case):
    model, state = case()
    rel, o, batch = run_balance(model, state, 2.0, tol=1e-6)
    assert rel < 1e-5, rel
    assert np.abs(o[:, E.O_WORK]).max() > 1.0  # the actuator did work
