"""The single environments: registration, spaces, checkers, determinism, bad input,
physics of the actions, the scripted gaits (solvability), pickling, rendering."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import math
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import contractile_gym  # noqa: F401
from contractile_gym.envs.crawl import CRAWL
from contractile_gym.envs.env_config import EnvConfig
from contractile_gym.envs.jump import JUMP
from contractile_gym.envs.single import ContractileEnv
from contractile_gym.paper import Fig8Couple, Fig9Gait
from contractile_gym.physics.model import layout

IDS = ["ContractileCrawl-v0", "ContractileJump-v0"]
MODES = ["contraction", "couple"]
DISK_REST = 1.29e-3  # a soft disk rests with its lowest point ~1.29 mm up (docs/physics.md)


def _stretch(g: np.ndarray) -> float:
    return float(np.linalg.svd(np.asarray(g, dtype=float).reshape(2, 2))[1][0])


def _g_of(obs: np.ndarray, include_x: bool = False) -> np.ndarray:
    k = 1 if include_x else 0
    return np.asarray(obs[k + 9:k + 13], dtype=float).reshape(2, 2)


# --- registration and spaces ---------------------------------------------------------
def test_registered_with_time_limits():
    crawl, jump = gym.spec(IDS[0]), gym.spec(IDS[1])
    assert crawl.max_episode_steps == 1000 and jump.max_episode_steps == 500
    assert crawl.vector_entry_point and jump.vector_entry_point
    env = gym.make(IDS[0])
    assert env.spec.max_episode_steps == 1000
    env.close()


@pytest.mark.slow
def test_make_with_module_prefix_needs_no_import():
    code = ("import gymnasium as gym; e = gym.make('contractile_gym:ContractileJump-v0'); "
            "o, _ = e.reset(seed=0); print(o.shape, e.spec.max_episode_steps)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, check=True)
    assert out.stdout.split() == ["(16,)", "500"]


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("mode", MODES)
def test_spaces(env_id, mode):
    env = gym.make(env_id, action_mode=mode)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3 if mode == "contraction" else 2,),
                                              np.float32)
    assert env.observation_space.shape == (16,) and env.observation_space.dtype == np.float32
    assert np.all(np.isfinite(env.observation_space.low))
    assert np.all(np.isfinite(env.observation_space.high))
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs in env.observation_space
    env2 = gym.make(env_id, action_mode=mode, exclude_current_positions_from_observation=False)
    obs2, _ = env2.reset(seed=0)
    assert obs2.shape == (17,) and obs2[0] == np.float32(info["x_position"])
    np.testing.assert_array_equal(obs2[1:], obs)


def test_default_modes_and_fps():
    crawl, jump = gym.make(IDS[0]).unwrapped, gym.make(IDS[1]).unwrapped
    assert crawl.config.action_mode == "contraction" and jump.config.action_mode == "couple"
    assert crawl.dt == pytest.approx(0.02) and crawl.metadata["render_fps"] == 50
    slow = gym.make(IDS[0], frame_dt=0.01, frame_skip=4).unwrapped
    assert slow.dt == pytest.approx(0.04) and slow.metadata["render_fps"] == 25


# --- checkers ----------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS + ["ContractileClimb-v0", "ContractileReach-v0"])
@pytest.mark.parametrize("mode", MODES)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id, mode):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, action_mode=mode)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)  # includes the render modes, through env.spec
        sb3_check_env(env.unwrapped)
        sb3_check_env(gym.make(env_id, action_mode=mode))
    assert [str(w.message) for w in caught] == []


def test_step_returns_python_types_and_info():
    for env_id, keys in ((IDS[0], {"reward_forward"}),
                         (IDS[1], {"reward_height", "reward_rise", "height"})):
        env = gym.make(env_id)
        env.reset(seed=1)
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
        assert type(reward) is float and type(term) is bool and type(trunc) is bool
        common = {"x_position", "y_position", "x_velocity", "y_velocity", "clearance", "power",
                  "energy", "reward_ctrl", "drive_scale", "time", "integration_failed",
                  "integrator_status"}
        assert common | keys <= set(info)
        assert info["integration_failed"] is False and info["integrator_status"] == 0
        assert all(isinstance(info[k], float) for k in common | keys
                   if k not in ("integration_failed", "integrator_status"))


# --- determinism and noise -------------------------------------------------------------
def _episode(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards, infos = [], []
    for a in actions:
        obs, r, _, _, info = env.step(a)
        out.append(obs)
        rewards.append(r)
        infos.append(info)
    return np.array(out), np.array(rewards), infos


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_gives_bit_identical_episode(env_id):
    env = gym.make(env_id)
    acts = np.random.default_rng(3).uniform(-1, 1, (40, env.action_space.shape[0]))
    o1, r1, i1 = _episode(env, 7, acts)
    o2, r2, i2 = _episode(gym.make(env_id), 7, acts)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    assert i1 == i2
    o3, _, _ = _episode(env, 8, acts[:1])
    assert not np.array_equal(o1[0], o3[0])
    # a reset forgets the history: the stepper's cache (step size, Jacobian) starts afresh
    o4, r4, i4 = _episode(env, 7, acts)
    np.testing.assert_array_equal(o1, o4)
    np.testing.assert_array_equal(r1, r4)
    assert i1 == i4


def test_reset_noise_is_small_and_switchable():
    quiet = gym.make(IDS[0], reset_noise_scale=0.0).unwrapped
    o0, info0 = quiet.reset(seed=0)
    o1, _ = quiet.reset(seed=1)
    np.testing.assert_array_equal(o0, o1)  # no noise: the resting state every time
    assert info0["clearance"] == pytest.approx(DISK_REST, rel=0.01)
    noisy = gym.make(IDS[0]).unwrapped
    o2, info2 = noisy.reset(seed=0)
    assert not np.array_equal(o0, o2)
    assert info2["clearance"] == pytest.approx(quiet.rest_clearance, rel=1e-9)
    assert np.max(np.abs(o2 - o0)) < 0.05


def test_rest_state_is_at_rest():
    env = gym.make(IDS[0], reset_noise_scale=0.0)
    env.reset(seed=0)
    for _ in range(50):
        _, r, _, _, info = env.step(np.zeros(3, np.float32))
    assert abs(info["x_position"]) < 1e-6 and abs(r) < 1e-4
    assert info["clearance"] == pytest.approx(DISK_REST, rel=0.01)
    sq = gym.make(IDS[0], shape="square", reset_noise_scale=0.0).unwrapped
    assert sq.rest_clearance == pytest.approx(0.002, rel=0.01)  # a flat face rests at d0


# --- bad input -----------------------------------------------------------------------
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_action_raises(bad):
    env = gym.make(IDS[0])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.array([0.0, bad, 0.0], np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(5, np.float32))


@pytest.mark.parametrize("mode", MODES)
def test_out_of_range_actions_are_clipped(mode):
    env = gym.make(IDS[0], action_mode=mode)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1, 1, (10, env.action_space.shape[0]))
    big = acts * 4.0
    o1, r1, _ = _episode(env, 0, np.clip(big, -1, 1))
    o2, r2, _ = _episode(env, 0, big)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)


@pytest.mark.parametrize(("kwarg", "value"), [
    ("action_mode", "torque"), ("shape", "triangle"), ("size", -1.0), ("density", 0.0),
    ("c1", float("nan")), ("mu", -1.0), ("mu_v", 0.0), ("d0", 0.0), ("nu_r", 1),
    ("nu_f", 2.5), ("beta_f_at_d0", -1.0), ("beta_d_at_d0", float("inf")), ("frame_dt", 0.0),
    ("frame_skip", 0), ("max_rate", -2.0), ("max_couple", 0.0), ("stretch_limit", 1.0),
    ("tol", 0.5), ("reset_noise_scale", -0.1), ("ctrl_cost_weight", -1.0),
    ("power_cost", "squared"), ("forward_direction", 0.5), ("gravity", 0.0),
    ("exclude_current_positions_from_observation", "yes"), ("max_substeps", 0),
])
def test_invalid_kwargs_are_refused_by_name(kwarg, value):
    with pytest.raises(ValueError, match=kwarg):
        gym.make(IDS[0], **{kwarg: value})


def test_kwargs_of_the_other_task_and_unknown_ones_are_refused():
    with pytest.raises(ValueError, match="forward_reward_weight"):
        gym.make(IDS[1], forward_reward_weight=2.0)
    with pytest.raises(ValueError, match="height_reward_weight"):
        gym.make(IDS[0], height_reward_weight=2.0)
    with pytest.raises(TypeError, match="not_a_kwarg"):
        gym.make(IDS[0], not_a_kwarg=1)
    with pytest.raises(ValueError, match="render_mode"):
        ContractileEnv(render_mode="ascii", task=CRAWL)


def test_defaults_are_resolved_per_mode():
    c = EnvConfig.for_task(CRAWL)
    assert (c.action_mode, c.mu_v, c.ctrl_cost_weight) == ("contraction", 1e2, 0.02)
    j = EnvConfig.for_task(JUMP)
    assert (j.action_mode, j.mu_v, j.ctrl_cost_weight) == ("couple", 1e6, 1e-4)
    assert j.max_couple == pytest.approx(j.max_rate * j.mu_v)
    assert c.model.contact.beta_f == pytest.approx(1.6e9 * 0.002**6)


# --- what the actions do ---------------------------------------------------------------
def test_contraction_mode_g_is_continuous_isochoric_and_bounded():
    env = gym.make(IDS[0], reset_noise_scale=0.0)
    obs, _ = env.reset(seed=0)
    u = env.unwrapped
    dt, xmax = u.dt, u.config.max_rate
    g = _g_of(obs)
    rng = np.random.default_rng(5)
    scales = []
    for k in range(80):
        a = np.array([1.0, 0.3, -0.2]) if k < 40 else rng.uniform(-1, 1, 3)
        obs, _, _, trunc, info = env.step(a.astype(np.float32))
        assert not trunc
        s = info["drive_scale"]
        scales.append(s)
        x = s * xmax * np.array([[a[0], a[1]], [a[2], -a[0]]])
        w, v = np.linalg.eig(dt * x)
        expected = np.real(v @ np.diag(np.exp(w)) @ np.linalg.inv(v)) @ g
        g = u.core.rows[0, layout.O_G:layout.O_G + 4].reshape(2, 2)
        np.testing.assert_allclose(g, expected, atol=1e-12)  # G(t_k+1) = exp(dt X) G(t_k)
        assert np.linalg.det(g) == pytest.approx(1.0, abs=1e-12)
        assert _stretch(g) <= u.config.stretch_limit * (1 + 1e-9)
    assert min(scales[:40]) < 0.5  # the constant push met the bound
    assert max(_stretch(_g_of(obs)), 0) > 1.0


def test_couple_mode_respects_the_stretch_bound():
    env = gym.make(IDS[1], reset_noise_scale=0.0)
    env.reset(seed=0)
    u = env.unwrapped
    worst = 0.0
    for _ in range(60):
        _, _, _, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        assert not trunc
        worst = max(worst, _stretch(u.core.rows[0, layout.O_G:layout.O_G + 4]))
    assert worst > 1.25  # it got there ...
    assert worst <= u.config.stretch_limit * 1.005  # ... and no further (elastic drift only)
    assert info["drive_scale"] < 0.2


@pytest.mark.parametrize("mode", MODES)
def test_power_and_control_cost(mode):
    env = gym.make(IDS[0], action_mode=mode)
    env.reset(seed=0)
    u = env.unwrapped
    work0 = u.core.rows[0, layout.O_WORK]
    weight = u.model.mass * 9.81
    for a in np.random.default_rng(2).uniform(-1, 1, (10, env.action_space.shape[0])):
        _, r, _, _, info = env.step(a.astype(np.float32))
        work1 = u.core.rows[0, layout.O_WORK]
        assert info["power"] == pytest.approx((work1 - work0) / u.dt, rel=1e-9)
        work0 = work1
        cost = u.config.ctrl_cost_weight * max(info["power"], 0.0) / weight
        assert info["reward_ctrl"] == pytest.approx(-cost, rel=1e-9, abs=1e-15)
        assert r == pytest.approx(info["reward_forward"] + info["reward_ctrl"], rel=1e-12)
    absolute = gym.make(IDS[0], action_mode=mode, power_cost="absolute")
    absolute.reset(seed=0)
    _, _, _, _, info = absolute.step(-np.ones(absolute.action_space.shape, np.float32))
    assert info["reward_ctrl"] == pytest.approx(
        -u.config.ctrl_cost_weight * abs(info["power"]) / weight, rel=1e-9)


def test_integrator_failure_truncates_with_a_flag_and_finite_values():
    env = gym.make(IDS[0], max_substeps=2)
    obs, _ = env.reset(seed=0)
    for _ in range(50):
        obs, r, term, trunc, info = env.step(np.ones(3, np.float32))
        if trunc:
            break
    assert trunc and not term
    assert info["integration_failed"] is True and info["integrator_status"] != 0
    assert "integrator_message" in info
    assert np.all(np.isfinite(obs)) and math.isfinite(r) and obs in env.observation_space
    env.reset(seed=0)  # a reset recovers
    assert env.unwrapped.batch.status[0] == 0


# --- solvable: the paper's open-loop gaits earn the task's reward ------------------------
def test_scripted_fig9_contraction_crawls():
    env = gym.make(IDS[0])
    u = env.unwrapped
    env.reset(seed=0)
    total, x = 0.0, 0.0
    for a in Fig9Gait(mirror=True).actions(230, u.dt, u.config.max_rate):  # 4 periods
        _, r, _, trunc, info = env.step(a)
        assert not trunc
        total += r
        x = info["x_position"]
    assert x > 0.25 and total > 5.0  # advances ~0.1 m/s to +x and is rewarded for it
    # the paper's own orientation goes to -x: rewarded when that is the forward direction
    env = gym.make(IDS[0], forward_direction=-1)
    env.reset(seed=0)
    total = sum(env.step(a)[1] for a in Fig9Gait().actions(230, u.dt, u.config.max_rate))
    assert total > 5.0


def test_scripted_fig9_without_friction_does_not_advance():
    env = gym.make(IDS[0], beta_f_at_d0=0.0, reset_noise_scale=0.0)
    u = env.unwrapped
    env.reset(seed=0)
    for a in Fig9Gait(mirror=True).actions(230, u.dt, u.config.max_rate):
        _, _, _, _, info = env.step(a)
    assert abs(info["x_position"]) < 0.02  # no friction, no crawl (docs/physics.md)


def test_scripted_fig8_couple_jumps():
    env = gym.make(IDS[1])
    u = env.unwrapped
    env.reset(seed=0)
    best, height_reward = 0.0, 0.0
    for a in Fig8Couple().actions(100, u.dt, u.config.max_couple, u.config.mu_v):  # Q0 = 0.95 mu_v
        _, r, _, trunc, info = env.step(a)
        assert not trunc
        best = max(best, info["clearance"])
        height_reward += info["reward_height"]
    assert best > 3.0 * u.rest_clearance  # leaves the floor (it reaches ~4 cm)
    assert height_reward > 1.0
    still = gym.make(IDS[1])
    still.reset(seed=0)
    idle = sum(still.step(np.zeros(2, np.float32))[4]["reward_height"] for _ in range(100))
    assert idle < 0.01 * height_reward


# --- pickling, subprocesses ---------------------------------------------------------------
def test_env_pickles_and_continues_identically():
    env = gym.make(IDS[1])
    env.reset(seed=4)
    env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    a = np.array([0.4, -0.3], np.float32)
    o1 = env.step(a)[0]
    o2 = clone.step(a)[0]
    np.testing.assert_array_equal(o1, o2)


@pytest.mark.slow
def test_runs_under_sb3_subprocvecenv():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # the default start method (forkserver or spawn): the factories travel pickled to fresh
    # interpreters, where the "module:" prefix imports contractile_gym (which registers)
    venv = SubprocVecEnv([
        lambda: gym.make("contractile_gym:ContractileCrawl-v0"),
        lambda: gym.make("contractile_gym:ContractileJump-v0", action_mode="contraction")])
    try:
        obs = venv.reset()
        assert obs.shape == (2, 16)
        for _ in range(5):
            obs, rew, dones, infos = venv.step(np.zeros((2, 3), np.float32))
        assert np.all(np.isfinite(obs)) and rew.shape == (2,)
    finally:
        venv.close()


# --- rendering ----------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
def test_rgb_array_frames(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=240, height=160)
    env.reset(seed=0)
    f0 = env.render()
    assert f0.shape == (160, 240, 3) and f0.dtype == np.uint8
    for _ in range(10):
        env.step(env.action_space.sample())
    f1 = env.render()
    assert f1.shape == f0.shape and not np.array_equal(f0, f1)
    env.close()


def test_camera_follows_a_crawler_that_moves_away():
    env = gym.make(IDS[0], render_mode="rgb_array", width=240, height=160,
                   pixels_per_meter=60.0)
    env.reset(seed=0)
    u = env.unwrapped
    first = env.render()
    u.batch.state[0, 0] += 20.0  # 20 m to the right: far outside the first view
    u.core.rows = u.batch.observe()
    frame = env.render()
    body = np.array([208, 84, 76])  # the soft body's fill colour
    near = np.all(np.abs(frame.astype(int) - body) < 30, axis=-1)
    assert near.sum() > 100  # the body is still in the picture
    assert not np.array_equal(first, frame)


def test_human_mode_opens_a_window_headless():
    env = gym.make(IDS[0], render_mode="human", width=160, height=120)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    assert env.render() is None
    env.close()
    env.close()  # closing twice is fine


def test_render_without_mode_warns_and_returns_none():
    env = gym.make(IDS[0]).unwrapped
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_observation_layout_matches_the_physics():
    env = gym.make(IDS[0], exclude_current_positions_from_observation=False)
    obs, _ = env.reset(seed=2)
    obs, _, _, _, info = env.step(env.action_space.sample())
    u = env.unwrapped
    row, y = u.core.rows[0], u.batch.state[0]
    expect = np.concatenate([[y[0], y[1]], row[layout.O_P:layout.O_P + 4],
                             row[layout.O_PDOT:layout.O_PDOT + 4],
                             row[layout.O_G:layout.O_G + 4],
                             [y[5], y[6], row[layout.O_MIN_DISTANCE]]])
    np.testing.assert_array_equal(obs, expect.astype(np.float32))
    assert layout.NT == 19 and info["clearance"] == row[layout.O_MIN_DISTANCE]


@pytest.mark.parametrize("env_id", IDS)
def test_info_carries_the_energy_balance(env_id):
    """energy - energy0 + energy_dissipated - actuator_work is the integrator's residual,
    as the core's own rows give it, in the single and the vector env alike."""
    env = gym.make(env_id)
    _, info0 = env.reset(seed=3)
    assert info0["energy_dissipated"] == 0.0 and info0["actuator_work"] == 0.0
    u = env.unwrapped
    rows = [u.batch.observe()[0]]
    rng = np.random.default_rng(0)
    for _ in range(60):
        _, _, _, _, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        rows.append(u.batch.observe()[0])
    rows = np.array(rows)
    e = (rows[:, layout.O_KINETIC] + rows[:, layout.O_GRAVITY] + rows[:, layout.O_ELASTIC]
         + rows[:, layout.O_CONTACT])
    work = rows[-1, layout.O_WORK] - rows[0, layout.O_WORK]
    diss = rows[-1, layout.O_DISSIPATED] - rows[0, layout.O_DISSIPATED]
    assert info["actuator_work"] == pytest.approx(work, rel=1e-12, abs=1e-12)
    assert info["energy_dissipated"] == pytest.approx(diss, rel=1e-12, abs=1e-12)
    assert info["energy"] == pytest.approx(e[-1], rel=1e-12)
    held = (rows[:, layout.O_KINETIC] + abs(rows[:, layout.O_GRAVITY] - rows[0, layout.O_GRAVITY])
            + rows[:, layout.O_ELASTIC] + abs(rows[:, layout.O_CONTACT]
                                              - rows[0, layout.O_CONTACT]))
    assert info["energy_scale"] == pytest.approx(held.max(), rel=1e-12)
    assert info["actuator_work"] != 0.0 and info["energy_dissipated"] > 0.0
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
    _, vinfo0 = venv.reset(seed=3)
    for key in ("energy_dissipated", "actuator_work", "energy_scale"):
        assert vinfo0[key].shape == (2,) and vinfo0[key][0] == info0[key]


def test_actuator_bounds_scale_the_contraction_down():
    bound = 3.5e4  # W per m: the tuned gaits never reach it, random actions do
    env = gym.make(IDS[0], max_power=bound, max_reactive_couple=4.5e4)
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    scales = []
    # ~5 % of random steps hit the bound, at places that move with any change of the core's
    # trajectories: enough steps that some do (the first is step 208 of this run)
    for _ in range(600):
        _, _, _, _, info = env.step(rng.uniform(-1, 1, 3))
        scales.append(info["power_scale"])
        assert 0.0 <= info["couple_scale"] <= 1.0
    assert min(scales) < 1.0 and max(scales) == 1.0
    free = gym.make(IDS[0])  # no bound: the factors are 1
    free.reset(seed=0)
    assert free.step(np.ones(3, np.float32))[4]["power_scale"] == 1.0
    with pytest.raises(ValueError, match="max_power applies to the contraction mode only"):
        gym.make(IDS[0], action_mode="couple", max_power=1e4)
