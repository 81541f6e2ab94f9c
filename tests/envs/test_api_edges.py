"""Gymnasium's contract at its edges, the same in the single and the native vector env:
a closed env refuses to be used, seeds are what ``Env.reset`` documents, unknown reset
options are refused."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ClosedEnvironmentError

import contractile_gym  # noqa: F401

CRAWL = "ContractileCrawl-v0"


def _single(**kw):
    return gym.make(CRAWL, **kw)


def _vector(n=2, **kw):
    return gym.make_vec(CRAWL, num_envs=n, vectorization_mode="vector_entry_point", **kw)


@pytest.mark.parametrize("make", [_single, _vector], ids=["single", "vector"])
def test_a_closed_env_refuses_step_reset_and_render(make):
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    env.close()
    with pytest.raises(ClosedEnvironmentError, match="step"):
        env.step(env.action_space.sample())
    with pytest.raises(ClosedEnvironmentError, match="reset"):
        env.reset()
    with pytest.raises(ClosedEnvironmentError, match="render"):
        env.render()
    env.close()  # closing twice is harmless


@pytest.mark.parametrize("make", [_single, _vector], ids=["single", "vector"])
@pytest.mark.parametrize("seed", [True, False, -1, 1.5, "0", np.bool_(True)])
def test_seeds_that_are_not_non_negative_integers_are_refused(make, seed):
    env = make()
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=seed)


@pytest.mark.parametrize("make", [_single, _vector], ids=["single", "vector"])
def test_a_numpy_integer_seed_is_the_same_as_the_python_int(make):
    a, _ = make().reset(seed=np.int64(5))
    b, _ = make().reset(seed=5)
    np.testing.assert_array_equal(a, b)


def test_vector_seed_lists_are_checked_entry_by_entry():
    venv = _vector(3)
    venv.reset(seed=[1, None, np.int32(2)])
    with pytest.raises(ValueError, match=r"seed\[1\]"):
        venv.reset(seed=[1, True, 2])
    with pytest.raises(ValueError, match="list of 2"):
        venv.reset(seed=[1, 2])


@pytest.mark.parametrize("make", [_single, _vector], ids=["single", "vector"])
def test_unknown_reset_options_are_refused(make):
    env = make()
    with pytest.raises(ValueError, match="unknown reset option 'noise'"):
        env.reset(options={"noise": 0.0})
    with pytest.raises(ValueError, match="options must be a dict"):
        env.reset(options=[("reset_mask", None)])
    env.reset(options={})  # empty is fine
