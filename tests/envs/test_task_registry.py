"""A task is one module: a new one defined here, in a single file, becomes an environment
(``gym.make``, the native vector env, both env checkers, the SB3 adapter)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from numba import njit

import contractile_gym  # noqa: F401
from contractile_gym.envs import ContractileEnv, ContractileVectorEnv, Task, TaskKeyword
from contractile_gym.envs.registry import TASKS, get_task, register_task
from contractile_gym.physics.model import layout

# --- the whole toy task: reward the centre's upward speed ------------------------------


@njit(cache=True)
def _stand_tall_reward(terms, active, params, task_state, task_terms, obs, terminated):
    for b in range(terms.shape[0]):
        if active[b]:
            r = params[0] * terms[b, layout.T_Y_VELOCITY]
            task_terms[b, 0] = r
            terms[b, layout.T_REWARD] = r + terms[b, layout.T_REWARD_CTRL]


TOY = Task(name="toy", env_id="ContractileToyStandTall-v0", max_episode_steps=7,
           default_action_mode="couple", reward=_stand_tall_reward,
           term_names=("reward_up",),
           keywords={"up_weight": TaskKeyword(2.0, "reward per m/s of upward speed")})


class ToyEnv(ContractileEnv):
    task = TOY


class ToyVectorEnv(ContractileVectorEnv):
    task = TOY


register_task(TOY, ToyEnv, ToyVectorEnv)
# -----------------------------------------------------------------------------------------


def test_the_toy_task_is_registered_everywhere():
    assert get_task(TOY.env_id) is TOY and TASKS[TOY.env_id] is TOY
    assert gym.spec(TOY.env_id).max_episode_steps == 7
    env = gym.make(TOY.env_id, up_weight=3.0, reset_noise_scale=0.0)
    obs, _ = env.reset(seed=0)
    assert env.action_space.shape == (2,)  # its default mode is the couple
    steps = 0
    while True:
        obs, r, term, trunc, info = env.step(np.array([-1.0, 0.0], np.float32))
        steps += 1
        # the reward is the task's own: 3 * upward speed - control cost
        assert r == pytest.approx(3.0 * info["y_velocity"] + info["reward_ctrl"], abs=1e-12)
        assert info["reward_up"] == pytest.approx(3.0 * info["y_velocity"], abs=1e-12)
        if term or trunc:
            break
    assert steps == 7  # the registered episode length


def test_the_toy_task_refuses_other_tasks_keywords():
    with pytest.raises(ValueError, match="forward_reward_weight"):
        gym.make(TOY.env_id, forward_reward_weight=1.0)
    with pytest.raises(ValueError, match="up_weight"):
        gym.make(TOY.env_id, up_weight=-1.0)


def test_the_toy_task_vectorises_and_passes_both_checkers():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    from contractile_gym.envs.sb3 import ContractileSB3VecEnv

    check_env(gym.make(TOY.env_id).unwrapped, skip_render_check=True)
    sb3_check_env(gym.make(TOY.env_id), warn=True)
    venv = gym.make_vec(TOY.env_id, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, ToyVectorEnv)
    obs, _ = venv.reset(seed=4)
    actions = np.tile([0.5, -0.2], (3, 1)).astype(np.float32)
    obs_v, rew_v, _, _, info_v = venv.step(actions)
    single = gym.make(TOY.env_id)
    single.reset(seed=5)  # sub-env 1 is seeded with seed + 1
    obs_s, rew_s, _, _, info_s = single.step(actions[1])
    np.testing.assert_array_equal(obs_v[1], obs_s)
    assert rew_v[1] == rew_s and info_v["reward_up"][1] == info_s["reward_up"]
    sb3 = ContractileSB3VecEnv(TOY.env_id, num_envs=2)
    assert sb3.venv.max_episode_steps == 7
    sb3.reset()


def test_builtin_ids_are_the_shipped_tasks_only():
    from contractile_gym.envs.registry import builtin_env_ids

    assert builtin_env_ids() == ["ContractileClimb-v0", "ContractileCrawl-v0",
                                 "ContractileJump-v0", "ContractileReach-v0"]
    assert TOY.env_id in TASKS  # registered above, but not shipped
