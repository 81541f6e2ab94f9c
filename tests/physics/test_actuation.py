"""Actuation (physics/model/actuation.py) and the closed-form logarithm it uses."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from contractile_gym.paper import Fig9Gait
from contractile_gym.physics.model import actuation, layout
from contractile_gym.physics.model.linalg2 import log_unimodular


@pytest.mark.parametrize("size", [1e-7, 1e-3, 0.3, 1.5, 3.0])
def test_log_unimodular_inverts_the_exponential(size):
    rng = np.random.default_rng(3)
    for _ in range(50):
        a, b, c = rng.normal(size=3) * size
        x = np.array([[a, b], [c, -a]])
        if -np.linalg.det(x) < -(np.pi * 0.95) ** 2:  # rotations past pi have another log
            continue
        m = expm(x)
        got = np.array(log_unimodular(tuple(m.ravel()))).reshape(2, 2)
        assert np.abs(got - x).max() <= 1e-12 * max(1.0, np.abs(x).max()) * 50


def test_log_unimodular_refuses_a_negative_eigenvalue():
    assert np.isnan(log_unimodular((-2.0, 0.0, 0.0, -0.5))).all()
    with pytest.raises(ValueError, match="negative eigenvalue"):
        actuation.rate_between(np.eye(2), np.diag([-2.0, -0.5]), 0.02)


def test_rate_between_carries_the_fig9_shape_exactly():
    gait, dt = Fig9Gait(), 0.02
    for k in (0, 7, 40):
        x = gait.rate(k, dt)
        assert abs(np.trace(x)) < 1e-14
        np.testing.assert_allclose(expm(dt * x) @ gait.relaxed_shape(k * dt),
                                   gait.relaxed_shape((k + 1) * dt), atol=1e-13)


def test_stretch_bound_scales_a_contraction_down_to_the_limit():
    limit = 1.3
    frob2 = actuation.frob2_limit(limit)
    n = 1
    drive = np.zeros((n, layout.ND))
    drive[0, [layout.DR_G11, layout.DR_G22]] = 1.25, 1 / 1.25  # near the bound already
    scale = np.zeros(n)
    cmd = np.array([[1.0, 0.0, 0.0]])  # stretch further along x at max_rate
    actuation.apply_commands(cmd, np.ones(n, bool), actuation.COMMAND_CONTRACTION,
                             np.zeros(n), np.zeros((n, layout.NY)), np.zeros((n, layout.NP)),
                             drive, 2.0, frob2, 0.02, scale)
    assert 0.0 < scale[0] < 1.0
    x11 = drive[0, layout.DR_X11]
    g_end = np.exp(0.02 * x11) * 1.25  # diagonal: G11 grows as exp(t X11)
    assert g_end == pytest.approx(limit, rel=1e-9)
