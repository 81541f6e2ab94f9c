"""The resting state of a passive body on its support, found by settling it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from contractile_gym.checks import ParameterError
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.params import BodyModel, Drive
from contractile_gym.physics.model.state import initial_state

SETTLE_SECONDS = 1.5  # settling is advanced in chunks of this length
SETTLE_MAX_SECONDS = 60.0  # budget: a body not at rest by then is refused
SETTLE_BETA_D_AT_D0 = 2.5e5  # Pa s/m, impact damping used only while settling (nu_d = 2)
SETTLE_TOL = 1e-7
# at rest: every velocity below this fraction of sqrt(|g| d0) (rates: of sqrt(|g| d0) / R)
# (the largest of PROBES samples PROBE_SECONDS apart after the end of a chunk, so that an
# oscillation caught at a turning point does not pass for rest): 1.4e-4 m/s for the
# environments' d0 = 2 mm
SETTLE_VELOCITY = 1e-3
PROBES, PROBE_SECONDS = 4, 0.05

_REST_CACHE: dict[bytes, np.ndarray] = {}


def rest_state(model: BodyModel) -> np.ndarray:
    """The state row of the body at rest on its support, G = I, all rates zero.

    Found by letting the passive body settle from a flat-face clearance of d0 with extra
    impact damping (which does not move the equilibrium; after the first chunk without
    viscous friction, which does not either but slows the approach), in chunks of
    SETTLE_SECONDS until every velocity is below SETTLE_VELOCITY sqrt(|g| d0) (rates:
    divided by the radius), then zeroing the rates and the energy integrals.  A soft
    body settles slowly (its slowest mode's time scale grows as c1 falls); one not at
    rest within SETTLE_MAX_SECONDS raises :class:`~checks.ParameterError`.  Cached per
    parameter set (without bound: for a few fixed bodies; :func:`settle` does not cache).
    """
    prm, iprm, verts, _ = model.pack()
    key = prm.tobytes() + iprm.tobytes() + verts.tobytes()
    hit = _REST_CACHE.get(key)
    if hit is None:
        hit = _REST_CACHE[key] = settle(model)
    return hit.copy()


def settle(model: BodyModel) -> np.ndarray:
    """:func:`rest_state` without its cache (randomized bodies keep their own, bounded)."""
    c = model.contact
    settle = dataclasses.replace(
        model, drive=Drive(kind="passive"),
        contact=dataclasses.replace(c, nu_d=2, beta_d=SETTLE_BETA_D_AT_D0 * c.d0**2))
    y0 = initial_state(settle, clearance=c.d0)
    batch = BodyBatch([settle], y0[None], tol=SETTLE_TOL)
    # after the first chunk, without viscous friction: it does not move the equilibrium
    # either, but it resists the spreading of a soft body's contact patch, and a body
    # that squashes under its weight then creeps for minutes instead of seconds
    frictionless = dataclasses.replace(settle, contact=dataclasses.replace(settle.contact,
                                                                           beta_f=0.0))
    g = float(np.hypot(*model.gravity))
    vref = math.sqrt(g * c.d0) if g > 0 else c.d0  # m/s (zero gravity: d0 per second)
    wref = vref / model.shape.radius

    def speed_of(y: np.ndarray) -> float:
        return max(float(np.hypot(y[layout.V_X], y[layout.V_Y])) / vref,
                   float(np.max(np.abs(y[[layout.V_TH, layout.V_KA, layout.V_CH]]))) / wref)

    elapsed, speed = 0.0, math.inf
    while True:
        batch.advance(SETTLE_SECONDS)
        elapsed += SETTLE_SECONDS
        y = batch.state[0].copy()
        # the largest speed over a short window after y (a copy is probed: y is kept)
        probe = BodyBatch(batch.models, y[None].copy(), t0=batch.t, tol=SETTLE_TOL)
        speed = speed_of(y)
        for _ in range(PROBES):
            probe.advance(PROBE_SECONDS)
            speed = max(speed, speed_of(probe.state[0]))
        if speed < SETTLE_VELOCITY:
            break
        if elapsed >= SETTLE_MAX_SECONDS:
            m = model.material
            raise ParameterError(
                f"the body did not come to rest on its support within {SETTLE_MAX_SECONDS:g} s "
                f"(velocity {speed:.2g} sqrt(|g| d0)) with body.c1 {m.c1:g} Pa, body.mu "
                f"{m.mu:g} Pa s, body.density {m.density:g} kg/m^3: a stiffer body settles "
                f"faster")
        if batch.models[0] is settle and c.beta_f > 0:
            batch = BodyBatch([frictionless], y[None], t0=batch.t, tol=SETTLE_TOL)
    for i in (layout.V_X, layout.V_Y, layout.V_TH, layout.V_KA, layout.V_CH):
        y[i] = 0.0
    y[layout.Q_X] = 0.0
    y[layout.Z_DISSIPATED] = 0.0
    y[layout.Z_WORK] = 0.0
    return y
