"""The stepper in lanes (physics/speed/lane_stepper.py) against the scalar stepper, bit for bit.

Each body of a batch stepped in lanes must end with the state, clock, step size,
counters and Jacobian age that the scalar kernel gives it: bodies that differ in their
parameters, drives and states, more bodies than lanes (lanes refilled), any number of
lanes a worker, and bodies that cannot go on.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from contractile_gym.physics import batch as batch_module
from contractile_gym.physics.batch import BodyBatch, kernel_name
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material
from contractile_gym.physics.model.shapes import disk, square
from contractile_gym.physics.model.state import initial_state
from contractile_gym.physics.solver.bodies import PLANE
from contractile_gym.physics.speed import compile_ahead
from contractile_gym.physics.speed.lane_stepper import LANES, advance_lanes, lanes_fit

COUPLE = dict(kind="couple", qc_a=1e3, qa_a=1.5e4, omega=2 * np.pi / 0.4)


def _batch(n: int, kind: str = "couple", seed: int = 0) -> BodyBatch:
    """n soft disks on a frictional floor: varied density, drive, fields and start."""
    rng = np.random.default_rng(seed)
    models, states = [], []
    for i in range(n):
        if kind == "couple":
            drive = Drive(**dict(COUPLE, phase=rng.uniform(0, 6), qa_b=rng.uniform(-5e3, 5e3)))
        else:
            drive = Drive(kind="rotating_contraction", gamma0=1.2 + 0.1 * rng.uniform(),
                          omega=2 * np.pi / 0.4, phase=rng.uniform(0, 6), spin=0.5)
        model = BodyModel(
            shape=disk(0.5),
            material=Material(density=300.0 + 20 * i, mu=100.0, mu_v=1e4),
            contact=Contact(d0=0.002, nu_r=8, nu_f=6, beta_f=1.6e9 * 0.002**6 * (i % 3),
                            nu_d=2, beta_d=0.0 if i % 2 else 100.0 * 0.002**2),
            drive=drive,
        )
        models.append(model)
        states.append(initial_state(model, clearance=(0.002, 0.01, 0.3)[i % 3],
                                    velocity=(rng.normal(), -abs(rng.normal()))))
    return BodyBatch(models, np.stack(states))


def _run(batch: BodyBatch, kernel: str, calls: int = 6, dt: float = 0.02) -> list:
    for _ in range(calls):
        assert batch._step_with(kernel, dt) == 0
    return [batch.state, batch.t, batch.h, batch.status, batch.counters, batch.jac_age,
            batch.jac_smooth]


@pytest.mark.parametrize("kind", ["couple", "rotating_contraction"])
def test_lanes_step_each_body_as_the_scalar_stepper(kind):
    n = 2 * LANES + 3  # refilled lanes, and a last block not full
    lanes = _run(_batch(n, kind), "advance_lanes")
    scalar = _run(_batch(n, kind), "advance_serial")
    for a, b in zip(lanes, scalar, strict=True):
        np.testing.assert_array_equal(a, b)
    assert (scalar[4][:, 0] > 20).all()  # every body took steps


@pytest.mark.parametrize("fill, reverse", [(1, False), (3, True), (LANES, False),
                                           (LANES, True)])
def test_any_lane_count_and_claim_order_give_the_same_bits(fill, reverse):
    batch, reference = _batch(11), _batch(11)
    _run(reference, "advance_serial", calls=2)
    b = batch
    order = np.arange(11, dtype=np.int64)[::-1 if reverse else 1].copy()
    for _ in range(2):
        b._t_end[:] = b.t + 0.02
        assert advance_lanes(PLANE, b.t, b._t_end, b.state, b.prm, b.iprm, b.verts, b.drive,
                             b.tol, 0, b.h, b.status, b.counters, b.max_steps, b.jac_smooth,
                             b.jac_age, order, fill) == 0
    np.testing.assert_array_equal(batch.state, reference.state)
    np.testing.assert_array_equal(batch.counters, reference.counters)


def test_bodies_that_cannot_go_on_get_the_scalar_status():
    def prepare(b: BodyBatch) -> BodyBatch:
        b.state[1, layout.V_X] = np.nan  # bad input
        b.max_steps = 30  # some bodies exhaust their step budget
        return b

    lanes, scalar = prepare(_batch(12)), prepare(_batch(12))
    assert lanes._step_with("advance_lanes", 0.05) == scalar._step_with("advance_serial", 0.05)
    np.testing.assert_array_equal(lanes.status, scalar.status)
    assert lanes.status[1] == layout.STATUS_BAD_INPUT
    assert (lanes.status == layout.STATUS_TOO_MANY_STEPS).any()
    np.testing.assert_array_equal(lanes.state[1], scalar.state[1])  # left as it was
    np.testing.assert_array_equal(lanes.state, scalar.state)
    np.testing.assert_array_equal(lanes.t, scalar.t)


def test_only_batches_of_soft_disks_sharing_their_integer_parameters_take_lanes():
    soft = BodyModel(shape=disk(1.0)).pack()[1]
    assert lanes_fit(np.stack([soft, soft]))
    assert not lanes_fit(soft[None])  # one body: the serial kernel
    assert not lanes_fit(np.stack([soft, BodyModel(shape=square(1.0)).pack()[1]]))
    assert not lanes_fit(np.stack([soft] * 2 + [BodyModel(
        material=Material(rigid=True)).pack()[1]]))
    other_drive = BodyModel(shape=disk(1.0), drive=Drive(**COUPLE)).pack()[1]
    assert not lanes_fit(np.stack([soft, other_drive]))
    many = batch_module.LANES_MIN_PER_THREAD * numba.get_num_threads()
    assert kernel_name(many, np.stack([soft] * many)) == "advance_lanes"
    assert kernel_name(many, np.stack([soft] * many), lanes=False) != "advance_lanes"
    assert kernel_name(many - 1, np.stack([soft] * (many - 1))) != "advance_lanes"  # too few
    assert kernel_name(1, soft[None]) == "advance_serial"


def test_the_batch_steps_without_lanes_while_they_compile(monkeypatch):
    used = []
    n = batch_module.LANES_MIN_PER_THREAD * numba.get_num_threads()
    batch = _batch(n)
    assert batch.stepping_kernel() == "advance_lanes"
    threads = batch.governor.next_threads()  # the count of the calls below
    monkeypatch.setattr(batch, "_step_with", lambda name, d, t=None: used.append(name) or 0)
    monkeypatch.setattr(compile_ahead, "busy", lambda name: True)
    batch.advance(0.01)
    monkeypatch.setattr(compile_ahead, "busy", lambda name: False)
    batch.advance(0.01)
    assert used == [kernel_name(n, batch.iprm, lanes=False, threads=threads), "advance_lanes"]
    assert batch_module.KERNELS[used[1]] is advance_lanes
