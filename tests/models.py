"""Bodies of the paper used by several physics tests (docs/physics.md, The paper's runs)."""

from __future__ import annotations

import math

import numpy as np

from contractile_gym.physics.params import BodyModel, Contact, Drive, Material
from contractile_gym.physics.shapes import disk, square
from contractile_gym.physics.state import initial_state

D0 = 0.002


def fig4_friction_disk() -> tuple[BodyModel, np.ndarray]:
    """Rigid disk dropped from 0.15 m at 5 m/s, stiffest friction of the paper (Fig. 4 right)."""
    model = BodyModel(
        shape=disk(1.0),
        material=Material(density=1e3, rigid=True),
        contact=Contact(d0=D0, nu_r=8, nu_d=4, beta_d=6.25e5 * D0**4, nu_f=6,
                        beta_f=1.6e10 * D0**6),
    )
    return model, initial_state(model, clearance=0.15, velocity=(5.0, 0.0))


def soft_couple_disk(beta_f_at_d0: float = 1.6e10) -> tuple[BodyModel, np.ndarray]:
    """Soft contractile disk on the floor, driven by an oscillating couple (Fig. 8 type)."""
    model = BodyModel(
        shape=disk(1.0),
        material=Material(density=400, c1=6e4, mu=100.0, mu_v=1e4),
        contact=Contact(d0=D0, nu_r=8, nu_d=2, beta_d=0.0, nu_f=6, beta_f=beta_f_at_d0 * D0**6),
        drive=Drive(kind="couple", qa_a=-1.5e4, omega=2 * math.pi / 0.4),
    )
    return model, initial_state(model, clearance=1.3e-3)


def fig9_crawler(beta_f_at_d0: float = 1.6e10) -> tuple[BodyModel, np.ndarray]:
    """Soft disk driven by the Fig. 9 contraction (oscillating eigenvalue, rotating axes)."""
    period = 1.15
    model = BodyModel(
        shape=disk(1.0),
        material=Material(density=400, c1=6e4, mu=100.0, mu_v=1e3),
        contact=Contact(d0=D0, nu_r=8, nu_f=6, beta_f=beta_f_at_d0 * D0**6),
        drive=Drive(kind="rotating_contraction", gamma0=1.2, omega=2 * math.pi / period,
                    spin=0.87 * math.pi / period),
    )
    return model, initial_state(model, clearance=1.3e-3)


def resting_square(beta_d: float = 0.0) -> BodyModel:
    """Rigid square of the paper's Fig. 3 (edge 1 m), on a horizontal floor."""
    return BodyModel(
        shape=square(1.0),
        material=Material(density=1e3, rigid=True),
        contact=Contact(d0=D0, nu_r=8, nu_d=2, beta_d=beta_d),
    )
