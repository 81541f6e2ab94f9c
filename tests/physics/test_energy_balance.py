"""Energy balance (docs/physics.md, Energy balance): the first measure of a correct integrator.

Residual = Delta(K + U + Phi + W) - int (P_ext - D) dt, relative to the run's energy
scale (the largest term of the balance).  Bar of the issue: 1e-5 over 2 s.
"""

from __future__ import annotations

import numpy as np
import pytest

from contractile_gym.paper import fig4_friction_disk, fig9_crawler, soft_couple_disk
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout


def run_balance(model, state, t_end, tol, dt=0.01):
    batch = BodyBatch([model], state[None], tol=tol)
    rows = [batch.observe()[0]]
    while batch.t[0] < t_end - 1e-12:
        batch.advance(min(dt, t_end - batch.t[0]))
        rows.append(batch.observe()[0])
    o = np.array(rows)
    mech = (o[:, layout.O_KINETIC] + o[:, layout.O_GRAVITY] + o[:, layout.O_ELASTIC]
            + o[:, layout.O_CONTACT])
    work = o[:, layout.O_WORK] - o[0, layout.O_WORK]
    diss = o[:, layout.O_DISSIPATED] - o[0, layout.O_DISSIPATED]
    residual = (mech - mech[0]) - work + diss
    variation = (o[:, layout.O_KINETIC] + np.abs(o[:, layout.O_GRAVITY] - o[0, layout.O_GRAVITY])
                 + o[:, layout.O_ELASTIC] + np.abs(o[:, layout.O_CONTACT] - o[0, layout.O_CONTACT]))
    scale = max(variation.max(), np.abs(work).max(), diss.max())
    return np.abs(residual).max() / scale, o, batch


def test_rigid_disk_with_stiffest_friction():
    model, state = fig4_friction_disk()
    rel, o, batch = run_balance(model, state, 2.0, tol=1e-6)
    assert rel < 1e-5, rel
    assert o[:, layout.O_DISSIPATED].max() > 1e3  # friction and damping really acted (J)
    assert o[:, layout.O_MIN_DISTANCE].min() > 0.0


@pytest.mark.parametrize("case", [soft_couple_disk, fig9_crawler])
def test_soft_contractile_run(case):
    model, state = case()
    rel, o, batch = run_balance(model, state, 2.0, tol=1e-6)
    assert rel < 1e-5, rel
    assert np.abs(o[:, layout.O_WORK]).max() > 1.0  # the actuator did work


def test_energy_bound_per_step_grows_as_sqrt_h_with_the_stated_values():
    """plane_scales.energy_step_tolerance: for the envs' disk at tol 1e-3 a step may create
    0.33 W x h at h = 0.25 ms and 1.7 W x h at 10 us (its docstring, docs/speed_history.md)."""
    import math

    from contractile_gym.physics.model.params import BodyModel, Contact, Material
    from contractile_gym.physics.model.shapes import disk
    from contractile_gym.physics.solver.plane_scales import energy_step_tolerance

    # the envs' disk: R = 0.5 m, 400 kg/m^3 (m = 314 kg/m), d0 = 2 mm, g = 9.81
    model = BodyModel(shape=disk(1.0), material=Material(density=400, c1=6e4, mu=100.0),
                      contact=Contact(d0=0.002))
    prm = model.pack()[0]
    assert prm[layout.P_MASS] == pytest.approx(100.0 * math.pi)
    c = energy_step_tolerance(prm, 1e-3)
    assert c * math.sqrt(2.5e-4) / 2.5e-4 == pytest.approx(0.33, rel=0.02)
    assert c * math.sqrt(1e-5) / 1e-5 == pytest.approx(1.65, rel=0.02)
    # sqrt(tol x 1e-3): 10x tighter tol, sqrt(10)x smaller bound
    assert energy_step_tolerance(prm, 1e-4) == pytest.approx(c / math.sqrt(10.0), rel=1e-12)
