"""The start-up check that needs the compiled core: the energy stored in the contact layer.

It measures the start with a one-body :class:`BodyBatch`, so it sits above the model and
the solver (:mod:`limits` holds the checks that need no simulation).
"""

from __future__ import annotations

import math

import numpy as np

from contractile_gym.checks import ParameterError
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout

MAX_START_LAUNCH = 10.0


def _contact_energy(batch, state: np.ndarray) -> float:
    batch.state[0] = state
    return float(batch.observe()[0, layout.O_CONTACT])


def check_start(model, state: np.ndarray, source: str = "initial") -> None:
    """Refuse a start that stores more energy in the contact layer than would throw the
    body MAX_START_LAUNCH body sizes high (the repulsion grows like d^-nu_r: a body
    released deep inside the layer is shot off at an absurd speed and the integrator's
    energy balance breaks down)."""
    prm, _, _, _ = model.pack()
    size = model.shape.size
    g = float(np.hypot(*model.gravity))
    if g > 0:
        scale = model.mass * g * size
        unit = "m |g| size"
    else:
        scale = prm[layout.P_ALPHA_R] * model.contact.d0 ** (-model.contact.nu_r) * size**2
        unit = "alpha_r d0^-nu_r size^2"
    limit = MAX_START_LAUNCH * scale
    batch = BodyBatch([model], state[None])
    w0 = _contact_energy(batch, state)
    if math.isfinite(w0) and w0 <= limit:
        return
    n = np.asarray(model.support.normal)
    dmin = float(batch.observe()[0, layout.O_MIN_DISTANCE])
    # the clearance (same pose) at which the stored energy is the limit: bisection
    lo, hi = max(dmin, 0.0), max(dmin, model.contact.d0)
    moved = state.copy()
    for _ in range(200):
        moved[[layout.Q_X, layout.Q_Y]] = state[[layout.Q_X, layout.Q_Y]] + (hi - dmin) * n
        if _contact_energy(batch, moved) <= limit:
            break
        lo, hi = hi, 2.0 * hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        moved[[layout.Q_X, layout.Q_Y]] = state[[layout.Q_X, layout.Q_Y]] + (mid - dmin) * n
        if _contact_energy(batch, moved) <= limit:
            hi = mid
        else:
            lo = mid
    stored = f"{w0:.3g} J/m" if math.isfinite(w0) else "an unbounded energy"
    coefficient = f"contact.alpha_r {prm[layout.P_ALPHA_R]:.4g}"
    if model.contact.beta_r > 0:
        coefficient += f" + contact.beta_r {model.contact.beta_r:.4g}"
    how = (f"enough to throw it {w0 / (model.mass * g):.3g} m high" if g > 0 and
           math.isfinite(w0) else f"more than {MAX_START_LAUNCH:g} {unit}")
    raise ParameterError(
        f"{source}: the body starts with its nearest point {dmin:.3g} m from the support, deep "
        f"inside the contact layer (contact.d0 = {model.contact.d0:g} m): the repulsion "
        f"({coefficient} Pa m^nu_r) stores {stored}, {how} (at most {MAX_START_LAUNCH:g} "
        f"{unit} = {limit:.3g} J/m); start it with initial.clearance >= {hi:.3g} m in this pose")
