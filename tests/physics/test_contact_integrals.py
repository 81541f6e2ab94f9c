"""Total contact force and moment tensor against adaptive quadrature (issue: 1e-8 relative).

The reference integrates the tractions (docs/physics.md, Contact fields) point by point
along the boundary with scipy.integrate.quad, split at the point nearest the support.
"""

from __future__ import annotations

import math
import warnings
import zlib

import numpy as np
import pytest
from scipy.integrate import IntegrationWarning, quad

from contractile_gym.physics.model.contact import contact_wrench
from contractile_gym.physics.model.kinematics import matrix_of
from contractile_gym.physics.model.params import BodyModel, Contact, Material
from contractile_gym.physics.model.shapes import disk, square

D0 = 0.002
CONTACT = Contact(d0=D0, nu_r=8, alpha_r=2.5e-18, beta_r=1e-18, beta_a=3e-15, nu_a=6,
                  beta_d=1e-5, nu_d=4, beta_f=1e-6, nu_f=6)


def _traction(model, prm, p0, pm, v0, pd, r):
    """q(x) at reference point r (docs/physics.md, Contact fields, table)."""
    c = model.contact
    n = np.asarray(model.support.normal)
    d = (p0 + pm @ r - np.asarray(model.support.point)) @ n
    v = v0 + pd @ r
    vn = v @ n
    qn = ((prm[15] + c.beta_r) * d**-c.nu_r - c.beta_a * d**-c.nu_a
          - c.beta_d * d**-c.nu_d * vn)
    return qn * n - c.beta_f * d ** -c.nu_f * (v - vn * n)


def _reference(model, prm, p0, pm, v0, pd):
    """(f, M) by quadrature, 6 components, each integrand split at the nearest point."""
    def integrate(fun, a, b, points):
        pts = [p for p in points if a < p < b]
        with warnings.catch_warnings():  # quad reports reaching round-off: that is the aim
            warnings.simplefilter("ignore", IntegrationWarning)
            val, _ = quad(fun, a, b, points=pts or None, epsabs=0.0, epsrel=1e-13, limit=2000)
        return val

    out = np.zeros(6)
    n = np.asarray(model.support.normal)
    if model.shape.kind == "disk":
        rad = model.shape.radius
        a = pm.T @ n
        psi = math.atan2(-a[1], -a[0])  # angle of the nearest point
        for comp in range(6):
            def fun(phi, comp=comp):
                r = rad * np.array([math.cos(phi + psi), math.sin(phi + psi)])
                q = _traction(model, prm, p0, pm, v0, pd, r)
                vals = (q[0], q[1], q[0] * r[0], q[0] * r[1], q[1] * r[0], q[1] * r[1])
                return vals[comp] * rad
            # a graded split around the peak at phi = 0 (width ~ sqrt(d / R))
            pts = sorted({s * w for w in (1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.5) for s in (-1, 1)})
            out[comp] = integrate(fun, -math.pi, math.pi, pts)
        return out
    verts = model.shape.vertices
    for i in range(len(verts)):
        ra, rb = verts[i], verts[(i + 1) % len(verts)]
        length = float(np.hypot(*(rb - ra)))
        for comp in range(6):
            def fun(s, comp=comp, ra=ra, rb=rb, length=length):
                r = ra + s * (rb - ra)
                q = _traction(model, prm, p0, pm, v0, pd, r)
                vals = (q[0], q[1], q[0] * r[0], q[0] * r[1], q[1] * r[0], q[1] * r[1])
                return vals[comp] * length
            pts = [w for w in (1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1)] + [1 - w for w in
                                                                     (1e-6, 1e-4, 1e-2, 0.1)]
            out[comp] += integrate(fun, 0.0, 1.0, pts)
    return out


CASES = [
    (shape, dmin, theta)
    for shape in ("disk", "square")
    for dmin in (D0 / 10, D0, 10 * D0, 0.1, 1.0, 10.0)
    for theta in (0.0, 1e-9, 0.3, math.pi / 4, 2.0)
]


@pytest.mark.parametrize("shape,dmin,theta", CASES)
def test_force_and_moment_match_quadrature(shape, dmin, theta):
    model = BodyModel(shape=disk(1.0) if shape == "disk" else square(1.0),
                      material=Material(), contact=CONTACT)
    prm = model.pack()[0]
    rng = np.random.default_rng(zlib.crc32(repr((shape, dmin, theta)).encode()))
    pm = np.array(matrix_of(theta, 0.15, 1.1)).reshape(2, 2)  # a sheared, stretched body
    pd = rng.normal(size=(2, 2))
    v0 = rng.normal(size=2)
    # place the body so that its nearest boundary point is at dmin
    n = np.array([0.0, 1.0])
    a = pm.T @ n
    depth = (0.5 * np.hypot(*a) if shape == "disk"
             else -np.min(model.shape.vertices @ a))
    p0 = np.array([0.3, dmin + depth])
    f, mt, _, got_dmin = contact_wrench(*model.pack()[:3], (p0[0], p0[1]),
                                        tuple(pm.ravel()), (v0[0], v0[1]), tuple(pd.ravel()))
    assert got_dmin == pytest.approx(dmin, rel=1e-12)
    ref = _reference(model, prm, p0, pm, v0, pd)
    f_ref, m_ref = ref[:2], ref[2:]
    assert np.linalg.norm(np.array(f) - f_ref) <= 1e-8 * np.linalg.norm(f_ref)
    assert np.linalg.norm(np.array(mt) - m_ref) <= 1e-8 * np.linalg.norm(m_ref)
