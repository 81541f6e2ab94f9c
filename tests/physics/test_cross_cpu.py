"""The physics gives the same bits on every x86-64 CPU.

numba compiles the core for the CPU it runs on.  Without fast-math LLVM may neither
reorder a sum nor fuse a multiply and an add, so wider vectors must not change a result;
this file holds that to a fingerprint: the SHA-256 of every state (float64) and reward of
seeded random episodes, single envs of three tasks and a native vector env of 40 bodies
(which steps in lanes).  The recorded digest was computed on one machine; the fast test
compares the host's, and the slow one compiles the core for other targets (a plain x86-64
without AVX, and AVX2 without AVX-512) in fresh caches.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from contractile_gym.machine import cpu_flags
from tests.physics.cpu_targets import NEEDS, TARGETS

ROOT = Path(__file__).resolve().parents[2]
# recorded with `python -c "from tests.physics.test_cross_cpu import fingerprint;
# print(fingerprint())"`; a change of the physics changes it (then record it anew)
RECORDED = "fe4f42371257916261fc6525941871f2000633271da779902ae71133769c8b26"
STEPS = 120
SINGLE = ("ContractileCrawl-v0", "ContractileJump-v0", "ContractileClimb-v0")
VECTOR = ("ContractileCrawl-v0", 40)


def fingerprint() -> str:
    """SHA-256 of the states and rewards of the seeded episodes (see the module)."""
    import gymnasium as gym

    import contractile_gym  # noqa: F401  (registers the tasks)

    digest = hashlib.sha256()
    rng = np.random.default_rng(2026)
    for env_id in SINGLE:
        env = gym.make(env_id)
        env.reset(seed=7)
        for _ in range(STEPS):
            action = rng.uniform(-1, 1, env.action_space.shape)
            _, reward, terminated, truncated, _ = env.step(action)
            digest.update(env.unwrapped.batch.state.tobytes())
            digest.update(np.float64(reward).tobytes())
            if terminated or truncated:
                env.reset()
        env.close()
    env_id, n = VECTOR
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    venv.reset(seed=11)
    for _ in range(STEPS):
        _, rewards, *_ = venv.step(rng.uniform(-1, 1, venv.action_space.shape))
        digest.update(venv.unwrapped.batch.state.tobytes())
        digest.update(np.asarray(rewards, dtype=np.float64).tobytes())
    venv.close()
    return digest.hexdigest()


def test_the_host_reproduces_the_recorded_fingerprint():
    assert fingerprint() == RECORDED


def _fingerprint_for(target: str | None, features: str | None, cache: Path) -> str:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "NUMBA_NUM_THREADS": "2",
           "CONTRACTILE_GYM_COMPILE_AHEAD": "0"}
    if target is not None:
        env["NUMBA_CPU_NAME"], env["NUMBA_CPU_FEATURES"] = target, features
    code = "from tests.physics.test_cross_cpu import fingerprint; print(fingerprint())"
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=1200, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout.strip().splitlines()[-1]


@pytest.mark.slow
@pytest.mark.parametrize("target", sorted(TARGETS))
def test_other_code_generation_targets_give_the_same_bits(target, tmp_path):
    """Each target the host can run and does not compile for itself (the fast test covers
    the host's own code): a few minutes each, compiling everything afresh."""
    needed = NEEDS.get(target)
    if needed and needed not in cpu_flags():
        pytest.skip(f"this CPU cannot run {target} code (no {needed})")
    widest = "skylake-avx512" if "avx512f" in cpu_flags() else "haswell"
    if target == widest:
        pytest.skip(f"{target} is this CPU's own instruction set: the fast test's")
    assert _fingerprint_for(target, TARGETS[target], tmp_path) == RECORDED
