"""The paper's bodies and open-loop gaits, written once.

Everything that reproduces a run of the paper takes its values from here: the scenario
tests, the scripted actions of the environments, the baselines of the agents, the
benchmarks and the README's examples.  (The scenario YAML files in
``configs/scenarios/`` are the same runs written as data, with comments on every value
the paper leaves illegible.)

Bodies (a :class:`BodyModel` and its initial state row):

* :func:`fig4_friction_disk` - rigid disk thrown at 5 m/s, stiffest friction (Fig. 4);
* :func:`fig9_crawler` - soft disk driven by Fig. 9's rotating contraction;
* :func:`soft_couple_disk` - soft disk driven by an oscillating couple (Fig. 8 type);
* :func:`resting_square` - the rigid square of Fig. 3.

Gaits (:class:`Fig9Gait`, :class:`Fig8Couple`) give the drive law of the physics core
(``drive()``) and the same law as the actions of an environment (``actions(...)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.actuation import rate_between
from contractile_gym.physics.model.drives import prescribed_contraction
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material
from contractile_gym.physics.model.shapes import disk, square
from contractile_gym.physics.model.state import initial_state

D0 = 0.002  # m, the paper's contact length
FIG9_FRICTION_AT_D0 = 1.6e10  # Pa s/m, beta_f / d0^6 of Figs. 4 and 9
FIG9_CLEARANCE = 1.3e-3  # m, about where the Fig. 9 disk rests


# --------------------------------------------------------------------------- gaits
@dataclass(frozen=True)
class Fig9Gait:
    """Fig. 9's rotating contraction ``G(t) = R(a) diag(g, 1/g) R(a)^T``.

    ``g = 1 + (gamma0 - 1) sin(2 pi t / period)``, ``a = spin_ratio pi t / period``: the
    eigenvector turns at a constant rate.  The paper's body crawls to -x; ``mirror=True``
    turns the axis the other way, and the body crawls to +x.
    """

    period: float = 1.15  # s
    gamma0: float = 1.2
    spin_ratio: float = 0.87
    mirror: bool = False

    def drive(self, phase: float = 0.0) -> Drive:
        """The core's drive law (kind ``rotating_contraction``)."""
        sign = -1.0 if self.mirror else 1.0
        return Drive(kind="rotating_contraction", gamma0=self.gamma0,
                     omega=2.0 * math.pi / self.period, phase=phase,
                     spin=sign * self.spin_ratio * math.pi / self.period)

    def relaxed_shape(self, t: float) -> np.ndarray:
        """G(t) (2x2), from the core's own drive law."""
        g, _ = prescribed_contraction(float(t), layout.DRIVE_ROTATING_CONTRACTION,
                                      self.drive().pack())
        return np.array(g).reshape(2, 2)

    def rate(self, step: int, dt: float) -> np.ndarray:
        """The constant rate X (2x2, 1/s) that carries G from step to step + 1 exactly."""
        return rate_between(self.relaxed_shape(step * dt), self.relaxed_shape((step + 1) * dt),
                            dt)

    def actions(self, n_steps: int, dt: float, max_rate: float, start: int = 0) -> np.ndarray:
        """(n_steps, 3) float32 actions of the contraction mode (X / max_rate)."""
        out = np.empty((n_steps, 3), dtype=np.float32)
        for k in range(n_steps):
            x = self.rate(start + k, dt)
            out[k] = (x[0, 0] / max_rate, x[0, 1] / max_rate, x[1, 0] / max_rate)
        if np.abs(out).max() > 1.0:
            raise ValueError("max_rate is too small for this gait (an action exceeds 1)")
        return out


@dataclass(frozen=True)
class Fig8Couple:
    """Fig. 8's pulsing couple ``Q = Q0 sin(2 pi t / period) (n n - tau tau)``, floor
    normal ``n = e_y``, so ``Q11 = -Q22 = -Q0 sin(2 pi t / period)``; ``Q0 = ratio mu_v``."""

    period: float = 0.4  # s
    ratio: float = 0.95  # Q0 / mu_v (1/s), the paper's value

    def drive(self, mu_v: float) -> Drive:
        """The core's drive law (kind ``couple``)."""
        return Drive(kind="couple", qa_a=-self.ratio * mu_v, omega=2.0 * math.pi / self.period)

    def q11(self, t: float | np.ndarray, mu_v: float) -> float | np.ndarray:
        """Q11 = -Q22 (Pa) at time t."""
        return -self.ratio * mu_v * np.sin(2.0 * math.pi * np.asarray(t) / self.period)

    def actions(self, n_steps: int, dt: float, max_couple: float, mu_v: float,
                start: int = 0) -> np.ndarray:
        """(n_steps, 2) float32 actions of the couple mode, Q held at its mid-step value."""
        q0 = self.ratio * mu_v
        if q0 > max_couple:
            raise ValueError(f"Q0 = {q0:g} Pa exceeds max_couple = {max_couple:g} Pa")
        t_mid = (start + np.arange(n_steps) + 0.5) * dt
        out = np.zeros((n_steps, 2), dtype=np.float32)
        out[:, 0] = self.q11(t_mid, mu_v) / max_couple
        return out


# --------------------------------------------------------------------------- bodies
def fig4_friction_disk() -> tuple[BodyModel, np.ndarray]:
    """Rigid disk dropped from 0.15 m at 5 m/s, stiffest friction of the paper (Fig. 4)."""
    model = BodyModel(
        shape=disk(1.0),
        material=Material(density=1e3, rigid=True),
        contact=Contact(d0=D0, nu_r=8, nu_d=4, beta_d=6.25e5 * D0**4, nu_f=6,
                        beta_f=FIG9_FRICTION_AT_D0 * D0**6),
    )
    return model, initial_state(model, clearance=0.15, velocity=(5.0, 0.0))


def fig9_crawler(beta_f_at_d0: float = FIG9_FRICTION_AT_D0, phase: float = 0.0,
                 clearance: float = FIG9_CLEARANCE) -> tuple[BodyModel, np.ndarray]:
    """Fig. 9's soft disk (Fig. 6's material, mu_v = 1e3 Pa s) with its rotating
    contraction, on a floor with viscous friction ``beta_f = beta_f_at_d0 d0^6``."""
    model = BodyModel(
        shape=disk(1.0),
        material=Material(density=400.0, c1=6e4, mu=100.0, mu_v=1e3),
        contact=Contact(d0=D0, nu_r=8, nu_f=6, beta_f=beta_f_at_d0 * D0**6),
        drive=Fig9Gait().drive(phase),
    )
    return model, initial_state(model, clearance=clearance)


def soft_couple_disk(beta_f_at_d0: float = FIG9_FRICTION_AT_D0) -> tuple[BodyModel, np.ndarray]:
    """Soft contractile disk on the floor, driven by an oscillating couple (Fig. 8 type:
    mu_v = 1e4 Pa s, Q0 = 1.5 mu_v, period 0.4 s)."""
    mu_v = 1e4
    model = BodyModel(
        shape=disk(1.0),
        material=Material(density=400, c1=6e4, mu=100.0, mu_v=mu_v),
        contact=Contact(d0=D0, nu_r=8, nu_d=2, beta_d=0.0, nu_f=6, beta_f=beta_f_at_d0 * D0**6),
        drive=Fig8Couple(ratio=1.5).drive(mu_v),
    )
    return model, initial_state(model, clearance=FIG9_CLEARANCE)


def resting_square(beta_d: float = 0.0) -> BodyModel:
    """Rigid square of the paper's Fig. 3 (edge 1 m), on a horizontal floor."""
    return BodyModel(
        shape=square(1.0),
        material=Material(density=1e3, rigid=True),
        contact=Contact(d0=D0, nu_r=8, nu_d=2, beta_d=beta_d),
    )
