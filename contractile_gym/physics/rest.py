"""The resting state of a passive body on its support, found by settling it."""

from __future__ import annotations

import dataclasses

import numpy as np

from contractile_gym.physics import layout
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.params import BodyModel, Drive
from contractile_gym.physics.state import initial_state

SETTLE_SECONDS = 1.5  # damped settling time of the resting state
SETTLE_BETA_D_AT_D0 = 2.5e5  # Pa s/m, impact damping used only while settling (nu_d = 2)
SETTLE_TOL = 1e-7

_REST_CACHE: dict[bytes, np.ndarray] = {}


def rest_state(model: BodyModel) -> np.ndarray:
    """The state row of the body at rest on its support, G = I, all rates zero.

    Found by letting the passive body settle for SETTLE_SECONDS from a flat-face
    clearance of d0 with extra impact damping (which does not move the equilibrium),
    then zeroing the rates and the energy integrals.  Cached per parameter set.
    """
    prm, iprm, verts, _ = model.pack()
    key = prm.tobytes() + iprm.tobytes() + verts.tobytes()
    hit = _REST_CACHE.get(key)
    if hit is not None:
        return hit.copy()
    c = model.contact
    settle = dataclasses.replace(
        model, drive=Drive(kind="passive"),
        contact=dataclasses.replace(c, nu_d=2, beta_d=SETTLE_BETA_D_AT_D0 * c.d0**2))
    y0 = initial_state(settle, clearance=c.d0)
    batch = BodyBatch([settle], y0[None], tol=SETTLE_TOL)
    batch.advance(SETTLE_SECONDS)
    y = batch.state[0].copy()
    for i in (layout.V_X, layout.V_Y, layout.V_TH, layout.V_KA, layout.V_CH):
        y[i] = 0.0
    y[layout.Q_X] = 0.0
    y[layout.Z_DISSIPATED] = 0.0
    y[layout.Z_WORK] = 0.0
    _REST_CACHE[key] = y
    return y.copy()
