"""Dissipative laws, convergence under tolerance, batch consistency, refused input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contractile_gym.paper import fig4_friction_disk, fig9_crawler, soft_couple_disk
from contractile_gym.physics.batch import BodyBatch, IntegrationError
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import contact_wrench
from contractile_gym.physics.model.kinematics import matrix_of
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material
from contractile_gym.physics.model.shapes import disk, square

finite = st.floats(-10, 10, allow_nan=False)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(d=st.floats(1e-5, 1.0), beta_d=st.floats(0, 1e3), beta_f=st.floats(0, 1e3),
       nu_d=st.integers(1, 8), nu_f=st.integers(1, 8), vx=finite, vy=finite,
       nx=st.floats(-1, 1), ny=st.floats(-1, 1))
def test_each_dissipative_traction_does_negative_work(d, beta_d, beta_f, nu_d, nu_f, vx, vy, nx,
                                                      ny):
    """Pointwise law (32): -q . v >= 0 for damping (35) and friction (36)."""
    norm = math.hypot(nx, ny)
    if norm < 1e-3:
        return
    n = np.array([nx, ny]) / norm
    v = np.array([vx, vy])
    q_damp = -beta_d * d**-nu_d * np.outer(n, n) @ v
    q_fric = -beta_f * d**-nu_f * (np.eye(2) - np.outer(n, n)) @ v
    # >= 0 up to the round-off of the products (relative to coefficient * |v|^2)
    for q, coefficient in ((q_damp, beta_d * d**-nu_d), (q_fric, beta_f * d**-nu_f)):
        assert -q @ v >= -1e-12 * coefficient * (v @ v) - 1e-300


@settings(max_examples=100, deadline=None, derandomize=True)
@given(shape=st.sampled_from(["disk", "square"]), gap=st.floats(1e-4, 0.5),
       theta=st.floats(-math.pi, math.pi), kappa=st.floats(-0.3, 0.3), chi=st.floats(0.7, 1.4),
       rates=st.lists(finite, min_size=6, max_size=6))
def test_integrated_dissipation_matches_power_of_dissipative_forces(shape, gap, theta, kappa,
                                                                    chi, rates):
    """D = -(f_diss . v0 + M_diss . dP/dt) >= 0 for the whole boundary."""
    model = BodyModel(shape=disk(1.0) if shape == "disk" else square(1.0), material=Material(),
                      contact=Contact(beta_d=2e-6, nu_d=3, beta_f=3e-7, nu_f=5))
    prm, iprm, verts, _ = model.pack()
    pm = matrix_of(theta, kappa, chi)
    a = np.array(pm).reshape(2, 2).T @ np.array([0.0, 1.0])
    depth = (0.5 * np.hypot(*a) if shape == "disk" else -np.min(model.shape.vertices @ a))
    p0 = (0.0, gap + depth)
    v0 = (rates[0], rates[1])
    pd = tuple(rates[2:])
    f, mt, dissipation, _ = contact_wrench(prm, iprm, verts, p0, pm, v0, pd)
    f_c, mt_c, zero, _ = contact_wrench(prm, iprm, verts, p0, pm, (0.0, 0.0), (0.0,) * 4)
    assert zero == 0.0
    power = sum((f[i] - f_c[i]) * v0[i] for i in range(2)) + sum(
        (mt[i] - mt_c[i]) * pd[i] for i in range(4))
    scale = abs(dissipation) + 1e-300
    assert dissipation >= -1e-12 * scale
    assert -power == pytest.approx(dissipation, rel=1e-8, abs=1e-12 * (abs(power) + 1e-300))


def _run(model, state, t_end, tol):
    batch = BodyBatch([model], state[None], tol=tol)
    batch.advance(t_end)
    return batch.state[0].copy()


@pytest.mark.parametrize("case", [fig4_friction_disk, soft_couple_disk])
def test_halving_tolerance_changes_trajectory_less_than_error_estimate(case):
    """The stated global error bound (plane_scales.global_error_estimate) holds."""
    from contractile_gym.physics.solver.plane_scales import global_error_estimate

    model, state = case()
    tol = 1e-6
    a = _run(model, state, 1.0, tol)
    b = _run(model, state, 1.0, tol / 2)
    est = global_error_estimate(model.pack()[0], np.maximum(abs(a), abs(b)), tol, 1.0)
    for idx in range(layout.Z_DISSIPATED):
        assert abs(a[idx] - b[idx]) < est[idx], (idx, abs(a[idx] - b[idx]), est[idx])


@pytest.mark.slow
def test_batch_equals_single_bodies():
    cases = [fig4_friction_disk(), soft_couple_disk(), fig9_crawler(), soft_couple_disk(1e8)]
    cases = cases * 3  # 12 bodies: the parallel kernel
    models = [c[0] for c in cases]
    states = np.stack([c[1] for c in cases])
    states[:, layout.V_X] += np.linspace(0, 0.1, len(cases))
    batch = BodyBatch(models, states, tol=1e-6)
    for _ in range(10):
        batch.advance(0.02)
    for i, (m, _) in enumerate(cases):
        single = BodyBatch([m], states[i : i + 1], tol=1e-6)
        for _ in range(10):
            single.advance(0.02)
        np.testing.assert_allclose(batch.state[i], single.state[0], rtol=1e-12, atol=1e-12)


def test_serial_and_threaded_kernels_agree_bit_for_bit():
    """A batch of 3 is threaded with 2 numba threads, serial with 1: the same bits."""
    import numba

    from contractile_gym.physics import batch as batch_module

    assert batch_module.PARALLEL_MIN_BODIES <= 3
    cases = [fig9_crawler(), soft_couple_disk(), fig4_friction_disk()]
    models = [c[0] for c in cases]
    states = np.stack([c[1] for c in cases])
    threads = numba.get_num_threads()
    runs = []
    try:
        for n in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
            numba.set_num_threads(n)
            b = BodyBatch(models, states.copy())
            for _ in range(5):
                b.advance(0.02)
            runs.append((b.state.copy(), b.observe(), b.counters.copy()))
    finally:
        numba.set_num_threads(threads)
    for serial, threaded in zip(runs[0], runs[1], strict=True):
        np.testing.assert_array_equal(serial, threaded)
    assert runs[0][2][:, 0].min() > 0  # every body took steps


def test_non_finite_state_is_refused_not_propagated():
    model, state = soft_couple_disk()
    state = state.copy()
    state[layout.V_X] = np.nan
    batch = BodyBatch([model], state[None])
    with pytest.raises(IntegrationError, match="non-finite"):
        batch.advance(0.02)
    assert np.isnan(batch.state[0, layout.V_X]) and batch.t[0] == 0.0  # left where it was


@pytest.mark.parametrize("build,match", [
    (lambda: Material(density=0.0), "body.density"),
    (lambda: Material(c1=float("nan")), "body.c1"),
    (lambda: Contact(nu_r=1), "contact.nu_r"),
    (lambda: Contact(d0=0.0), "contact.d0"),
    (lambda: Contact(beta_f=-1.0), "contact.beta_f"),
    (lambda: Contact(nu_d=2.5), "contact.nu_d"),
    (lambda: BodyModel(material=Material(rigid=True), drive=Drive(kind="couple")), "rigid"),
    (lambda: Drive(kind="rotating_contraction", gamma0=2.5), "drive.gamma0"),
])
def test_refused_values(build, match):
    with pytest.raises(ValueError, match=match):
        build()


def test_division_by_zero_inside_the_kernel_is_a_status_not_an_exception():
    """A degenerate relaxed shape (chi_G = 0 makes G singular) must come back as a status:
    the kernels use numpy's error model, so x / 0 is inf and the step is refused."""
    model, state = soft_couple_disk()
    state = state.copy()
    state[layout.G_CH] = 0.0
    batch = BodyBatch([model] * 8, np.stack([state] * 8))  # the threaded kernel too
    status = batch.advance(0.02, raise_on_failure=False)
    assert np.all(status == layout.STATUS_BAD_INPUT)
    assert np.all(batch.t == 0.0)


def test_observation_columns_have_names():
    model, state = fig9_crawler()
    batch = BodyBatch([model] * 3, np.stack([state] * 3))
    batch.advance(0.05)
    rows, named = batch.observe(), batch.observe_named()
    assert set(named) == set(layout.OBSERVATION_COLUMNS)
    np.testing.assert_array_equal(named["energy_kinetic"], rows[:, layout.O_KINETIC])
    np.testing.assert_array_equal(named["P"][:, 1, 0], rows[:, layout.O_P + 2])
    assert named["contact_force"].shape == (3, 2) and np.all(named["contact_force"][:, 1] > 0)
    covered = sorted(c for col, n in layout.OBSERVATION_COLUMNS.values()
                     for c in range(col, col + n))
    assert covered == list(range(layout.NO))  # every column has exactly one name
