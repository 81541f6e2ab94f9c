"""2x2 helpers of physics/model/linalg2.py: the exact exponential of a traceless matrix."""

from __future__ import annotations

import math
import platform

import numpy as np
import pytest
from numba import njit
from scipy.linalg import expm

from contractile_gym.physics.model.linalg2 import cosh_sinh_small, expm_traceless


@njit(error_model="numpy")
def _mismatches(r):
    """How many r give other bits than math.cosh / math.sinh."""
    bad = 0
    for x in r:
        c, s = cosh_sinh_small(x)
        bad += (c != math.cosh(x)) + (s != math.sinh(x))
    return bad


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc",
                    reason="the formulas are those of glibc's (fdlibm's) cosh and sinh")
def test_cosh_and_sinh_from_one_expm1_are_the_library_bits():
    rng = np.random.default_rng(0)
    lo, hi = 2.0**-28, 0.5 * math.log(2.0)
    r = np.concatenate([
        np.exp(rng.uniform(math.log(lo), math.log(hi), 400_000)),  # every scale
        rng.uniform(1e-4, 0.1, 400_000),  # the range expm_traceless uses it in
        np.nextafter(hi, 0.0) - np.arange(200) * 1e-17, lo + np.arange(200) * 1e-24,
    ])
    assert _mismatches(r) == 0


@pytest.mark.parametrize("x, s", [
    ((2.0, 1.0, 3.0), 0.3),  # det < 0, delta = 0.63: the exp branch
    ((0.02, 0.5, 0.1), 0.1),  # delta = 5.0e-4: cosh and sinh from expm1
    ((0.5, -3.0, 2.0), 0.2),  # det > 0: cos and sin
    ((1e-3, 2e-3, 1e-3), 0.05),  # |delta| < 1e-8: the Taylor series
    ((0.3, 0.0, 0.0), -0.4),  # a negative time
])
def test_exp_of_a_traceless_matrix_is_scipys(x, s):
    a, b, c = x
    m = np.array([[a, b], [c, -a]])
    got = np.array(expm_traceless((a, b, c, -a), s)).reshape(2, 2)
    np.testing.assert_allclose(got, expm(s * m), rtol=1e-14, atol=1e-15)
    assert np.linalg.det(got) == pytest.approx(1.0, abs=1e-14)  # traceless: det exp = 1
