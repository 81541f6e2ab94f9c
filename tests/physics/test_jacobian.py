"""The implicit stepper's Jacobian (physics/solver/jacobian.py) against finite differences.

The contact part is compared with central differences of the full right-hand side
minus those of the contact-free one; the smooth part with central differences of the
contact-free right-hand side.  The contact part leaves out, on purpose, the change of
the tangents and of the mass matrix with q times the contact wrench (smooth terms of
order |M_c| / K_e); they are far below the stiff entries, hence the block-relative
tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.boundary_integrals import circle_moments, circle_moments3
from contractile_gym.physics.model.contact import contact_moments
from contractile_gym.physics.model.dynamics import body_matrices, rhs
from contractile_gym.physics.model.params import BodyModel, Contact, Material, Support
from contractile_gym.physics.model.shapes import disk, square
from contractile_gym.physics.model.state import initial_state
from contractile_gym.physics.solver.jacobian import contact_free, contact_jacobian, smooth_jacobian

D0 = 0.002
CONTACT_FIELDS = (layout.P_ALPHA_R, layout.P_BETA_R, layout.P_BETA_A, layout.P_BETA_D,
                  layout.P_BETA_F)


@pytest.mark.parametrize("dmin,rho", [(1e-5, 2.0), (1e-3, 1.0), (0.3, 1.0), (1.0, 1.0)])
@pytest.mark.parametrize("k", [1, 2, 3, 5, 9])
def test_circle_moments3_against_quadrature(dmin, rho, k):
    got = circle_moments3(dmin, rho, k)

    def ref(n):
        def f(p):
            u = 1.0 - math.cos(p)
            return u**n * (dmin + rho * u) ** -k
        width = math.sqrt(dmin / rho)  # of the peak at phi = 0
        breaks = [p for p in (width, 10 * width, 100 * width) if p < math.pi]
        return 2.0 * quad(f, 0.0, math.pi, epsabs=0.0, epsrel=1e-12, limit=500,
                          points=breaks)[0]

    for n in range(4):
        assert got[n] == pytest.approx(ref(n), rel=1e-9), n
    np.testing.assert_allclose(got[:3], circle_moments(dmin, rho, k), rtol=1e-10)


def test_circle_moments3_refuses_its_invalid_range():
    with pytest.raises(ValueError, match="dmin <= rho"):
        circle_moments3(2.0, 1.0, 4)
    with pytest.raises(ValueError, match="k must be"):
        circle_moments3(0.1, 1.0, 0)


def _all_fields() -> Contact:
    """Every field on, each with its own exponent (adhesion, damping, friction)."""
    return Contact(d0=D0, nu_r=8, beta_r=2e-18, beta_a=1e-14, nu_a=6, nu_d=4,
                   beta_d=6.25e5 * D0**4, nu_f=6, beta_f=1.6e10 * D0**6)


def _case(name: str) -> tuple[BodyModel, np.ndarray]:
    tilted = Support(point=(0.0, 0.0), normal=(math.sin(0.3), math.cos(0.3)))
    moving = dict(velocity=(0.4, -0.2), angular_velocity=0.7)
    if name == "soft disk, near":  # analytic moment derivatives
        model = BodyModel(shape=disk(1.0), material=Material(density=400, c1=6e4, mu=100.0),
                          contact=_all_fields(), support=tilted)
        y = initial_state(model, clearance=1.2e-3, kappa=0.08, chi=0.93, kappa_rate=0.3,
                          chi_rate=-0.2, **moving)
    elif name == "soft square":
        model = BodyModel(shape=square(1.0), material=Material(density=400, c1=6e4, mu=50.0),
                          contact=_all_fields(), support=tilted)
        y = initial_state(model, clearance=1.5e-3, angle=0.2, kappa=-0.05, chi=1.1,
                          kappa_rate=0.2, **moving)
    elif name == "rigid disk":
        model = BodyModel(shape=disk(1.0), material=Material(density=1e3, rigid=True),
                          contact=_all_fields())
        y = initial_state(model, clearance=1.3e-3, **moving)
    else:  # rigid square on an edge
        model = BodyModel(shape=square(1.0), material=Material(density=1e3, rigid=True),
                          contact=_all_fields(), support=tilted)
        y = initial_state(model, clearance=1.0e-3, angle=0.05, **moving)
    return model, y


CASES = ["soft disk, near", "soft square", "rigid disk", "rigid square"]


def _packed(model: BodyModel):
    prm, iprm, verts, drv = model.pack()
    return prm, iprm, verts, drv


def _without_contact(prm: np.ndarray) -> np.ndarray:
    free = prm.copy()
    free[list(CONTACT_FIELDS)] = 0.0
    return free


def _central_jacobian(y, prm, iprm, verts, drv, ndof) -> np.ndarray:
    """d(accelerations)/d(q, qdot) by central differences, (ndof, 2 ndof)."""
    def accel(z):
        f = np.zeros(layout.NY)
        assert rhs(0.3, z, prm, iprm, verts, drv, f) > 0.0
        return f[layout.V_X:layout.V_X + ndof].copy()

    jac = np.zeros((ndof, 2 * ndof))
    cols = [layout.Q_X + i for i in range(ndof)] + [layout.V_X + i for i in range(ndof)]
    for j, c in enumerate(cols):
        h = 1e-6 * max(abs(y[c]), 1.0) if c >= layout.V_X else 1e-9 * max(abs(y[c]), 1.0)
        yp, ym = y.copy(), y.copy()
        yp[c] += h
        ym[c] -= h
        jac[:, j] = (accel(yp) - accel(ym)) / (2 * h)
    return jac


@pytest.mark.parametrize("name", CASES)
def test_contact_jacobian_matches_finite_differences(name):
    model, y = _case(name)
    prm, iprm, verts, drv = _packed(model)
    ndof = 3 if model.material.rigid else 5
    reference = (_central_jacobian(y, prm, iprm, verts, drv, ndof)
                 - _central_jacobian(y, _without_contact(prm), iprm, verts, drv, ndof))
    pm = body_matrices(y, ndof == 3)[2]
    moments = contact_moments(prm, iprm, verts, (y[layout.Q_X], y[layout.Q_Y]), pm)
    assert moments[0] > 0.0
    jac = np.zeros((ndof, 2 * ndof))
    assert contact_jacobian(y, prm, iprm, verts, moments, ndof, jac)
    for block in (slice(0, ndof), slice(ndof, 2 * ndof)):  # position, velocity columns
        scale = np.abs(reference[:, block]).max()
        assert scale > 0.0
        err = np.abs(jac[:, block] - reference[:, block]).max() / scale
        assert err < 2e-3, (name, block, err)


def test_disk_jacobian_is_continuous_where_it_switches_to_finite_differences():
    """A disk's moments are differentiated analytically while dmin <= rho = R |P^T n|, by
    finite differences beyond (where the contact is weak and not stiff): both agree."""
    model = BodyModel(shape=disk(0.2), material=Material(density=400, c1=6e4, mu=100.0),
                      contact=_all_fields())
    prm, iprm, verts, drv = _packed(model)
    jacs = []
    for side in (-1.0, 1.0):
        radius = prm[layout.P_RADIUS]  # disk(0.2) has diameter 0.2
        y = initial_state(model, clearance=radius * (1.0 + side * 5e-7), velocity=(0.3, -0.1))
        pm = body_matrices(y, False)[2]
        moments = contact_moments(prm, iprm, verts, (y[layout.Q_X], y[layout.Q_Y]), pm)
        normal = prm[[layout.P_NX, layout.P_NY]]
        rho = prm[layout.P_RADIUS] * np.hypot(*(np.array(pm).reshape(2, 2).T @ normal))
        assert (moments[0] <= rho) == (side < 0)
        jac = np.zeros((5, 10))
        assert contact_jacobian(y, prm, iprm, verts, moments, 5, jac)
        jacs.append(jac)
    for block in (slice(0, 5), slice(5, 10)):
        scale = np.abs(jacs[0][:, block]).max()
        assert scale > 0.0
        assert np.abs(jacs[1][:, block] - jacs[0][:, block]).max() < 1e-4 * scale


@pytest.mark.parametrize("name", ["soft disk, near", "soft square"])
def test_smooth_jacobian_matches_finite_differences(name):
    model, y = _case(name)
    prm, iprm, verts, drv = _packed(model)
    ndof = 5
    free = _without_contact(prm)
    made = np.full_like(prm, np.nan)
    contact_free(prm, made)
    np.testing.assert_array_equal(made, free)
    reference = _central_jacobian(y, free, iprm, verts, drv, ndof)
    f0 = np.zeros(layout.NY)
    assert rhs(0.3, y, free, iprm, verts, drv, f0) > 0.0
    jac = np.full((ndof, 2 * ndof), np.nan)
    smooth_jacobian(0.3, y, f0, free, iprm, verts, drv, ndof, np.empty(layout.NY),
                    np.zeros(layout.NY),
                    jac)
    scale = np.abs(reference).max()
    assert scale > 0.0
    np.testing.assert_allclose(jac, reference, rtol=0, atol=1e-5 * scale)


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("lift", [0.0, 2e-3, 1e-2, 5e-2, 0.3])
def test_contact_weight_bounds_what_the_contact_part_adds_to_the_step_matrix(name, lift):
    """The stepper drops the contact part where contact_weight says it is negligible, so
    the estimate must not fall below the part's true row sums (from contact to flight)."""
    from contractile_gym.physics.solver.integrator import matrix_weight
    from contractile_gym.physics.solver.plane_scales import contact_weight

    model, y = _case(name)
    y = y.copy()
    y[layout.Q_X] += lift * model.support.normal[0]
    y[layout.Q_Y] += lift * model.support.normal[1]
    prm, iprm, verts, drv = _packed(model)
    ndof = 3 if model.material.rigid else 5
    pm = body_matrices(y, ndof == 3)[2]
    moments = contact_moments(prm, iprm, verts, (y[layout.Q_X], y[layout.Q_Y]), pm)
    jac = np.zeros((ndof, 2 * ndof))
    assert contact_jacobian(y, prm, iprm, verts, moments, ndof, jac)
    for hg in (1e-7, 1e-5, 1e-3):
        true = matrix_weight(jac, hg, ndof)
        assert true > 0.0
        assert contact_weight(y, prm, iprm, moments, hg) >= true, (name, lift, hg)
