"""The task suite (its checkers: tests/envs/test_envs.py): the native vector env;
the incline; Climb (held by adhesion, climbs with its gait, falls without); Reach (a
target on either side, rewarded for approaching and for staying)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from contractile_gym.agents import baselines

import contractile_gym  # noqa: F401
from contractile_gym.envs.env_config import incline_gravity
from contractile_gym.envs.registry import TASKS
from contractile_gym.physics.model import layout

CLIMB, REACH, CRAWL = "ContractileClimb-v0", "ContractileReach-v0", "ContractileCrawl-v0"
NEW = [CLIMB, REACH]


def _run(env, policy, steps, seed=0):
    """Return, infos and whether it terminated, of ``steps`` steps of ``policy``."""
    obs, info = env.reset(seed=seed)
    infos, total = [info], 0.0
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(policy(obs))
        total += r
        infos.append(info)
        if term or trunc:
            return total, infos, term
    return total, infos, False


def _gait(name, env, **params):
    pol = baselines.OpenLoopPolicy(baselines.make_gait(name, params), env.unwrapped)
    return lambda obs: pol.predict(obs)[0]


# --- every task ------------------------------------------------------------------------
def test_every_task_is_registered_with_a_threshold_and_a_vector_entry_point():
    assert {CRAWL, "ContractileJump-v0", CLIMB, REACH} <= set(TASKS)
    for env_id, task in TASKS.items():
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == task.max_episode_steps
        assert spec.vector_entry_point is not None
        if env_id in (CRAWL, "ContractileJump-v0", CLIMB, REACH):
            assert spec.reward_threshold is not None and math.isfinite(spec.reward_threshold)


@pytest.mark.parametrize("env_id", NEW)
def test_native_vector_env_is_bit_identical_to_single_envs(env_id):
    n, steps = 3, 12
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    space = venv.single_action_space
    acts = np.random.default_rng(1).uniform(space.low, space.high, (steps, n, space.shape[0]))
    obs, _ = venv.reset(seed=5)
    vo, vr, vterm = [obs], [], []
    for a in acts:
        obs, r, term, _, _ = venv.step(a.astype(np.float32))
        vo.append(obs)
        vr.append(r)
        vterm.append(term)
        if term.any():  # then the lanes' next steps are resets
            break
    for i in range(n):
        env = gym.make(env_id)
        o, _ = env.reset(seed=5 + i)
        np.testing.assert_array_equal(o, vo[0][i])
        for k in range(len(vr)):
            o, r, term, _, _ = env.step(acts[k, i].astype(np.float32))
            np.testing.assert_array_equal(o, vo[k + 1][i])
            assert r == vr[k][i] and term == vterm[k][i]


# --- incline ------------------------------------------------------------------------------
def test_incline_turns_gravity_in_the_support_frame():
    assert incline_gravity(9.81, 0.0) == (0.0, -9.81)
    assert incline_gravity(9.81, 90.0) == (-9.81, 0.0)
    assert incline_gravity(9.81, 180.0) == (0.0, 9.81)
    gx, gy = incline_gravity(9.81, 30.0)
    assert gx == pytest.approx(-9.81 * 0.5) and gy == pytest.approx(-9.81 * math.sqrt(0.75))
    env = gym.make(CRAWL, incline=30.0).unwrapped
    assert env.model.support.normal == (0.0, 1.0)  # the support's frame
    assert env.model.gravity == (gx, gy)
    with pytest.raises(ValueError, match="incline"):
        gym.make(CRAWL, incline=200.0)


def test_incline_zero_is_the_level_task_bit_for_bit():
    a = np.random.default_rng(0).uniform(-1, 1, (10, 3)).astype(np.float32)
    runs = []
    for kw in ({}, {"incline": 0.0}):
        env = gym.make(CRAWL, **kw)
        o, _ = env.reset(seed=3)
        runs.append([o] + [env.step(x)[0] for x in a])
    np.testing.assert_array_equal(np.array(runs[0]), np.array(runs[1]))


def test_a_passive_body_rolls_downhill_and_starts_from_the_level_rest_state():
    level = gym.make(CRAWL, reset_noise_scale=0.0)
    hill = gym.make(CRAWL, incline=10.0, reset_noise_scale=0.0)
    o_level, _ = level.reset(seed=0)
    o_hill, _ = hill.reset(seed=0)
    np.testing.assert_array_equal(o_level, o_hill)  # same start: the level rest state
    _, infos, _ = _run(hill, lambda obs: np.zeros(3, np.float32), 50)
    assert infos[-1]["x_position"] < -0.01  # +x is uphill: it rolls towards -x
    assert infos[-1]["clearance"] < 0.01  # and stays on the support


# --- climb ------------------------------------------------------------------------------
def test_climb_spaces_and_adhesion_observation():
    env = gym.make(CLIMB)
    assert env.action_space.shape == (4,)
    np.testing.assert_array_equal(env.action_space.low, [-1, -1, -1, -1])
    assert env.observation_space.shape == (17,)
    obs, _ = env.reset(seed=0)
    assert obs[-1] == 1.0  # episodes start held at level 1
    obs, *_, info = env.step(np.array([0, 0, 0, -0.5], np.float32))  # level (a + 1) / 2
    assert obs[-1] == np.float32(0.25) and info["adhesion"] == 0.25
    assert env.unwrapped.batch.prm[0, layout.P_BETA_A] == pytest.approx(
        0.25 * env.unwrapped.config.adhesion_max)


def test_the_climbing_gait_climbs_and_falls_without_adhesion():
    env = gym.make(CLIMB)
    ret, infos, term = _run(env, _gait("climb-shear", env), 300)
    climbed = infos[-1]["x_position"] - infos[0]["x_position"]
    assert not term and climbed > 0.08  # measured +0.13 m in 6 s (docs/envs.md)
    assert max(i["clearance"] for i in infos) < 1e-3  # held all the way
    # the same gait with the adhesion off lets go: falling along the wall, then terminated
    _, infos, term = _run(env, _gait("climb-shear", env, adhesion=0.0), 300)
    assert term and infos[-1]["clearance"] > 2.5e-3
    assert infos[-1]["x_position"] - infos[0]["x_position"] < -0.02
    assert infos[-1]["x_velocity"] < 0.0


def test_holding_still_slides_slowly_and_letting_go_terminates():
    env = gym.make(CLIMB, reset_noise_scale=0.0)
    _, infos, term = _run(env, lambda obs: np.array([0, 0, 0, 1], np.float32), 100)  # level 1
    assert not term and -0.05 < infos[-1]["x_position"] - infos[0]["x_position"] < 0.0
    ret, infos, term = _run(env, lambda obs: np.array([0, 0, 0, -1], np.float32), 200)
    assert term and infos[-1]["reward_climb"] < 0.0  # released: it drifts out, falling


@pytest.mark.slow
def test_adhesion_switching_on_a_wall_keeps_the_energy_balance():
    """The issue's bar: residual at tol 1e-6 within 1e-5 of the energy scale on a run that
    switches the adhesion on and off while climbing a wall."""
    env = gym.make(CLIMB, tol=1e-6, reset_noise_scale=0.0)
    gait = _gait("climb-shear", env)
    step = [0]

    def policy(obs):
        a = gait(obs)
        a[3] = 1.0 if (step[0] // 10) % 2 == 0 else 0.2  # levels 1 and 0.6, every 0.2 s
        step[0] += 1
        return a

    _, infos, term = _run(env, policy, 100)
    assert not term
    e0 = infos[0]["energy"]
    switched = sum(1 for a, b in zip(infos[1:], infos[2:], strict=False)
                   if a["adhesion"] != b["adhesion"])
    assert switched >= 8
    for info in infos[1:]:
        residual = info["energy"] - e0 + info["energy_dissipated"] - info["actuator_work"]
        assert abs(residual) <= 1e-5 * info["energy_scale"]


# --- reach ------------------------------------------------------------------------------
def test_reach_targets_lie_on_both_sides_in_range_and_in_the_observation():
    env = gym.make(REACH)
    targets = []
    for seed in range(12):
        obs, _ = env.reset(seed=seed)
        _, _, _, _, info = env.step(np.zeros(3, np.float32))
        t = info["target"]
        assert 0.3 <= abs(t) <= 1.0
        assert info["distance_to_target"] == pytest.approx(abs(t - info["x_position"]))
        targets.append(t)
    obs, _ = env.reset(seed=0)
    assert obs[-1] == pytest.approx(targets[0], abs=2e-3)  # target - x, x ~ 0 at the start
    assert min(targets) < 0 < max(targets)
    assert env.reset(seed=4)[0][-1] == env.reset(seed=4)[0][-1]  # seeded


def test_reach_rewards_the_speed_towards_the_target_and_staying_there():
    # a target at the start: standing still earns the rest reward on every step
    env = gym.make(REACH, target_min=0.0, target_max=0.0, reset_noise_scale=0.0)
    ret, infos, _ = _run(env, lambda obs: np.zeros(3, np.float32), 50)
    assert all(i["reward_rest"] == 0.1 for i in infos[1:])
    assert ret == pytest.approx(50 * 0.1, abs=0.05)
    # far targets: the same +x gait earns on one side and pays on the other, so a policy
    # must find the target's side (and turn around when it overshoots)
    approaches = []
    for seed in range(8):
        env = gym.make(REACH)
        _, infos, _ = _run(env, _gait("fig9-tuned", env), 150, seed=seed)
        dt = env.unwrapped.dt
        expect = sum(np.sign(b["target"] - b["x_position"])
                     * (b["x_position"] - a["x_position"]) / dt
                     for a, b in zip(infos, infos[1:], strict=False))
        got = sum(i["reward_approach"] for i in infos[1:])
        assert got == pytest.approx(expect, rel=1e-9, abs=1e-9)
        approaches.append((np.sign(infos[-1]["target"]), got))
    assert {side for side, _ in approaches} == {-1.0, 1.0}
    assert min(g for _, g in approaches) < 0 < max(g for _, g in approaches)


# --- solvable: the scripted gait beats random actions -------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize(("env_id", "gait", "margin"), [
    (CRAWL, "fig9-tuned", 20.0), (CLIMB, "climb-shear", 50.0), (REACH, "reach-fig9", 50.0)])
def test_the_scripted_gait_beats_random_actions(env_id, gait, margin):
    """Over 300 steps and 3 seeds the scripted gait's mean return beats random actions'
    by ``margin`` (docs/envs.md "Task scores" has the full-episode numbers)."""
    params = TASKS[env_id].baselines[gait].params
    scripted, random = [], []
    for seed in range(3):
        env = gym.make(env_id)
        scripted.append(_run(env, _gait(gait, env, **params), 300, seed=seed)[0])
        draws = np.random.default_rng(seed).uniform(-1, 1, (300, *env.action_space.shape))
        actions = iter(draws.astype(np.float32))
        random.append(_run(env, lambda obs, a=actions: next(a), 300, seed=seed)[0])
    assert np.mean(scripted) > np.mean(random) + margin
