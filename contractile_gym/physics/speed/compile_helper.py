"""The compile-ahead helper process (started by compile_ahead.py): it steps a small batch
with each stepping kernel it is named, which compiles the kernel into numba's cache for
the argument types every batch passes, and prints the kernel's name once it is cached."""

from __future__ import annotations

import sys

import numpy as np

from contractile_gym.physics.batch import PARALLEL_MIN_BODIES, BodyBatch
from contractile_gym.physics.model.params import BodyModel, Contact
from contractile_gym.physics.model.state import initial_state

BODIES = {"advance_serial": 1, "advance_parallel": PARALLEL_MIN_BODIES,
          "advance_lanes": PARALLEL_MIN_BODIES}  # per kernel
STEP_S = 1e-5  # what the batch is advanced by: enough to call the kernel


def step_batch(name: str, duration: float = STEP_S) -> None:
    """Advance a batch of default bodies by ``duration`` with kernel ``name``."""
    model = BodyModel(contact=Contact(alpha_r=1.0))  # given: its calibration compiles more
    n = BODIES[name]
    batch = BodyBatch([model] * n, np.tile(initial_state(model, position=(0.0, 1.0)), (n, 1)))
    batch._step_with(name, duration)


def main(names: list[str]) -> int:
    """Compile each kernel named (a key of BODIES) and print its name once it is cached."""
    for name in names:
        if name not in BODIES:
            print(f"unknown kernel {name!r}", file=sys.stderr)
            return 2
        step_batch(name)
        print(name, flush=True)
    return 0
