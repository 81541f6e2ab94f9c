"""The native vector environment and the SB3 VecEnv adapter over it."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numba
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorEnv

import contractile_gym  # noqa: F401
from contractile_gym.envs.crawl import CRAWL
from contractile_gym.envs.jump import JUMP
from contractile_gym.envs.sb3 import ContractileSB3VecEnv
from contractile_gym.envs.vector import ContractileVectorEnv
from contractile_gym.physics.batch import LANES_MIN_PER_THREAD
from contractile_gym.physics.model import layout

IDS = ["ContractileCrawl-v0", "ContractileJump-v0"]


def _native(env_id, n, **kw):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)


def test_make_vec_gives_the_native_env():
    venv = _native(IDS[0], 4)
    assert isinstance(venv, VectorEnv) and isinstance(venv.unwrapped, ContractileVectorEnv)
    assert venv.unwrapped.task is CRAWL
    assert venv.num_envs == 4 and len(venv.unwrapped.batch) == 4
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.unwrapped.max_episode_steps == 1000  # from the registered spec
    assert venv.observation_space.shape == (4, 16) and venv.action_space.shape == (4, 3)
    assert venv.single_action_space == gym.make(IDS[0]).action_space
    jump = _native(IDS[1], 2)
    assert jump.unwrapped.task is JUMP and jump.action_space.shape == (2, 2)
    assert jump.unwrapped.max_episode_steps == 500
    obs, info = jump.reset(seed=0)
    assert obs.shape == (2, 16) and obs.dtype == np.float32 and obs in jump.observation_space
    assert info["clearance"].shape == (2,) and info["_clearance"].all()


def _single_episodes(env_id, seed, actions, max_steps, **kw):
    """What N single envs do under the NEXT_STEP convention, for comparison."""
    env = gym.make(env_id, max_episode_steps=max_steps, **kw)
    obs, _ = env.reset(seed=seed)
    out, rews, truncs = [obs], [], []
    pending = False
    for a in actions:
        if pending:
            obs, _ = env.reset()
            r, trunc, pending = 0.0, False, False
        else:
            obs, r, term, trunc, _ = env.step(a)
            pending = term or trunc
        out.append(obs)
        rews.append(r)
        truncs.append(trunc)
    return np.array(out), np.array(rews), np.array(truncs)


# threaded (from 2 bodies, with 2 numba threads), and in lanes (LANES_MIN_PER_THREAD
# bodies a thread, one more than fills them); serial against threaded:
# tests/physics/test_dissipation_and_batch.py
LANE_BATCH = LANES_MIN_PER_THREAD * numba.get_num_threads() + 1


@pytest.mark.parametrize(("env_id", "n"), [(IDS[0], 3), (IDS[1], 9), (IDS[0], LANE_BATCH),
                                           (IDS[1], LANE_BATCH)])
def test_same_trajectories_as_single_envs(env_id, n):
    venv = _native(env_id, n, max_episode_steps=7)
    assert (venv.unwrapped.batch.stepping_kernel() == "advance_lanes") == (n == LANE_BATCH)
    dim = venv.single_action_space.shape[0]
    acts = np.random.default_rng(0).uniform(-1.2, 1.2, (20, n, dim))
    obs, _ = venv.reset(seed=10)
    vo, vr, vt = [obs], [], []
    for a in acts:
        obs, r, term, trunc, _ = venv.step(a)
        assert not term.any()
        vo.append(obs)
        vr.append(r)
        vt.append(trunc)
    vo, vr, vt = np.array(vo), np.array(vr), np.array(vt)
    assert vt.sum() == 2 * n  # two time-limit truncations per env in 20 steps
    for i in range(n):
        so, sr, st = _single_episodes(env_id, 10 + i, acts[:, i], 7)
        np.testing.assert_array_equal(so, vo[:, i])  # bit for bit
        np.testing.assert_array_equal(sr, vr[:, i])
        np.testing.assert_array_equal(st, vt[:, i])


def test_per_env_seeds_and_reseeding():
    venv = _native(IDS[0], 3)
    o1, _ = venv.reset(seed=[5, 6, 7])
    o2, _ = venv.reset(seed=5)
    np.testing.assert_array_equal(o1, o2)
    assert not np.array_equal(o1[0], o1[1])
    o3, _ = venv.reset()  # unseeded: continues each env's generator
    assert not np.array_equal(o1, o3)
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2])


def test_same_step_autoreset_reports_the_final_observation():
    venv = _native(IDS[0], 2, max_episode_steps=3, autoreset_mode="SameStep")
    assert venv.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    venv.reset(seed=0)
    a = np.zeros((2, 3))
    for _ in range(2):
        obs, _, _, trunc, info = venv.step(a)
        assert not trunc.any() and "final_obs" not in info
    obs, r, term, trunc, info = venv.step(a)
    assert trunc.all() and info["_final_obs"].all()
    ref = gym.make(IDS[0])
    ref.reset(seed=0)
    for _ in range(3):
        last = ref.step(np.zeros(3))[0]
    np.testing.assert_array_equal(info["final_obs"][0], last)
    np.testing.assert_array_equal(obs[0], ref.reset()[0])  # already the next episode's start
    assert info["final_info"]["x_position"].shape == (2,)


def test_disabled_autoreset_and_reset_mask():
    venv = _native(IDS[1], 3, max_episode_steps=2, autoreset_mode=AutoresetMode.DISABLED)
    o0, _ = venv.reset(seed=1)
    a = np.full((3, 2), 0.5)
    venv.step(a)
    obs, _, _, trunc, _ = venv.step(a)
    assert trunc.all()
    obs2, _ = venv.reset(options={"reset_mask": np.array([True, False, False])})
    np.testing.assert_array_equal(obs2[1:], obs[1:])  # untouched
    assert not np.array_equal(obs2[0], obs[0])


def test_vector_bad_actions():
    venv = _native(IDS[0], 2)
    venv.reset(seed=0)
    bad = np.zeros((2, 3))
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="NaN or inf"):
        venv.step(bad)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 3)))


def test_vector_failure_truncates_only_that_env():
    venv = ContractileVectorEnv(2, task=CRAWL, max_substeps=3)
    venv.reset(seed=0)
    a = np.array([[1.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    for _ in range(30):
        obs, r, term, trunc, info = venv.step(a)
        if info["integration_failed"].any():
            break
    assert info["integration_failed"][0] and trunc[0]
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(r))


def test_vector_rgb_array():
    venv = ContractileVectorEnv(2, task=CRAWL, render_mode="rgb_array", width=120,
                                height=80)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 3)))
    frames = venv.render()
    assert len(frames) == 2 and frames[0].shape == (80, 120, 3)
    venv.close()


# --- SB3 ------------------------------------------------------------------------------
def test_sb3_adapter_steps_and_marks_time_limits():
    venv = ContractileSB3VecEnv("ContractileJump-v0", num_envs=3, max_episode_steps=4)
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (3, 16)
    for k in range(4):
        obs, rew, dones, infos = venv.step(np.zeros((3, 2), np.float32))
        assert rew.dtype == np.float32 and len(infos) == 3
        assert dones.all() == (k == 3)
    assert infos[0]["TimeLimit.truncated"] is True
    assert infos[0]["terminal_observation"].shape == (16,)
    assert isinstance(infos[1]["clearance"], float)
    assert venv.get_attr("dt") == [pytest.approx(0.02)] * 3
    venv.close()


def test_ppo_learns_on_the_native_vector_env():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    venv = VecMonitor(ContractileSB3VecEnv("ContractileCrawl-v0", num_envs=4,
                                           max_episode_steps=50))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0,
                device="cpu")
    model.learn(total_timesteps=512)
    assert model.num_timesteps >= 512
    assert len(model.ep_info_buffer) > 0  # episodes ended and were counted
    venv.close()


def test_a_failing_body_truncates_only_that_body():
    venv = ContractileVectorEnv(3, task="ContractileCrawl-v0")
    ref = ContractileVectorEnv(3, task="ContractileCrawl-v0")
    venv.reset(seed=0)
    ref.reset(seed=0)
    batch = venv.batch
    batch.state[1, layout.Q_CH] = -1.0  # an impossible stretch (chi <= 0): the core refuses it
    before = batch.state[1].copy()
    a = np.full((3, 3), 0.3)
    obs, r, term, trunc, info = venv.step(a)
    ref_obs = ref.step(a)[0]
    assert trunc.tolist() == [False, True, False]
    assert info["integration_failed"].tolist() == [False, True, False]
    np.testing.assert_array_equal(batch.state[1], before)  # stopped at its last good state
    np.testing.assert_array_equal(obs[[0, 2]], ref_obs[[0, 2]])  # the others went on
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(r))
