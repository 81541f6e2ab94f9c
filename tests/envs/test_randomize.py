"""The ``randomize`` keyword: bodies drawn per episode, per lane, seeded, in info."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from numba import njit

import contractile_gym  # noqa: F401
from contractile_gym.checks import ParameterError
from contractile_gym.envs import ContractileEnv, ContractileVectorEnv, Task
from contractile_gym.envs import randomize as rz
from contractile_gym.envs.env_config import BODY_KEYS, CONTACT_KEYS
from contractile_gym.envs.registry import register_task
from contractile_gym.physics.model import layout
from contractile_gym.yaml_reader import parse_yaml

CRAWL, JUMP = "ContractileCrawl-v0", "ContractileJump-v0"
# ranges that settle fast (a few ms per draw) but change the body visibly
SPEC = {"c1": [5.0e4, 1.2e5], "density": [300.0, 500.0], "beta_f_at_d0": [1.6e8, 1.6e9]}
NAMES = [f"randomized_{k}" for k in ("density", "c1", "beta_f_at_d0")]  # vocabulary order


def _draws(info, i=None):
    return {k: (info[k] if i is None else info[k][i]) for k in NAMES}


def test_the_vocabulary_is_the_body_and_contact_keywords_but_shape():
    assert set(rz.RANDOMIZABLE) == (set(BODY_KEYS) | set(CONTACT_KEYS)) - {"shape"}


def test_draws_lie_in_their_ranges_differ_across_resets_and_follow_the_seed():
    env = gym.make(CRAWL, randomize=SPEC)
    seen = []
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        d = _draws(info)
        assert all(isinstance(v, float) for v in d.values())
        assert 5e4 <= d["randomized_c1"] <= 1.2e5 and 300 <= d["randomized_density"] <= 500
        assert 1.6e8 <= d["randomized_beta_f_at_d0"] <= 1.6e9
        seen.append(d)
        _, _, _, _, step_info = env.step(env.action_space.sample())
        assert _draws(step_info) == d  # every step carries the episode's draws
    for k in NAMES:
        assert len({s[k] for s in seen}) == 4
    obs2, info2 = env.reset(seed=2)
    assert _draws(info2) == seen[2]
    again = gym.make(CRAWL, randomize=SPEC)
    obs3, info3 = again.reset(seed=2)
    np.testing.assert_array_equal(obs2, obs3)
    assert _draws(info3) == seen[2]
    _, info4 = again.reset()  # unseeded: the generator goes on
    assert _draws(info4) != seen[2]


def test_scales_uniform_log_uniform_and_integer():
    rng = np.random.default_rng(0)
    log = rz.parse_ranges({"beta_f_at_d0": [1e8, 1e10]})[0]
    uni = rz.parse_ranges({"beta_f_at_d0": {"low": 1e8, "high": 1e10, "log": False}})[0]
    dens = rz.parse_ranges({"density": [300, 500]})[0]
    nu = rz.parse_ranges({"nu_f": [4, 6]})[0]
    assert (log.scale, uni.scale, dens.scale, nu.scale) == (rz.LOG, rz.UNIFORM, rz.UNIFORM,
                                                            rz.INTEGER)
    x = np.array([log.draw(rng) for _ in range(4000)])
    assert abs(np.median(np.log10(x)) - 9.0) < 0.1  # log-uniform: median at the log middle
    y = np.array([uni.draw(rng) for _ in range(4000)])
    assert abs(np.median(y) - 5.05e9) < 0.3e9
    ints = {nu.draw(rng) for _ in range(200)}
    assert ints == {4, 5, 6}
    edge = rz.parse_ranges({"c1": [1e12, 1e12]})[0]  # exp(log(x)) may miss x: clipped
    assert edge.draw(rng) == 1e12


@pytest.mark.parametrize("incline", [0.0, 20.0])
def test_a_draw_is_the_body_of_the_same_keywords_bit_for_bit(incline):
    """Every quantity derived from the model (mass and weight in the cost, calibrated
    alpha_r, rest state, settled on the level support, and clearance, noise scales)
    follows the draw: an episode of a drawn body is that of an env made with the drawn
    values as keywords."""
    rnd = gym.make(CRAWL, incline=incline,
                   randomize={**SPEC, "size": [0.8, 1.2], "d0": [1.5e-3, 3e-3]})
    acts = np.random.default_rng(3).uniform(-1, 1, (6, 3))
    runs, costs = [], []
    for seed in (0, 1):
        obs, info = rnd.reset(seed=seed)
        values = {k.removeprefix("randomized_"): v for k, v in info.items()
                  if k.startswith("randomized_")}
        fixed = gym.make(CRAWL, incline=incline, **values)
        # the same noise: the drawn env draws the body first, then the noise
        rng = np.random.default_rng(seed)
        for r in rnd.unwrapped.config.ranges:
            r.draw(rng)
        fixed.unwrapped.np_random = rng
        np.testing.assert_array_equal(fixed.reset()[0], obs)
        assert rnd.unwrapped.rest_clearance == fixed.unwrapped.rest_clearance
        np.testing.assert_array_equal(rnd.unwrapped.batch.prm, fixed.unwrapped.batch.prm)
        out = []
        for a in acts:
            o1, r1, _, _, i1 = rnd.step(a)
            o2, r2, _, _, i2 = fixed.step(a)
            np.testing.assert_array_equal(o1, o2)
            assert r1 == r2 and i1["reward_ctrl"] == i2["reward_ctrl"]
            out.append(o1)
            costs.append(i1["reward_ctrl"])
        runs.append(np.array(out))
    assert min(costs) < 0.0  # the cost (divided by the drawn weight) was exercised
    assert not np.array_equal(runs[0], runs[1])


def test_density_changes_the_weight_and_the_energy():
    env = gym.make(JUMP, randomize={"density": [300.0, 500.0]}, reset_noise_scale=0.0)
    rows = []
    for seed in range(3):
        _, info = env.reset(seed=seed)
        rho = info["randomized_density"]
        core = env.unwrapped.core
        assert env.unwrapped.batch.prm[0, layout.P_RHO] == rho
        assert core.weights[0] == pytest.approx(rho * math.pi * 0.25 * 9.81, rel=1e-12)
        rows.append((rho, info["energy"]))
    # at rest the energy is the gravity energy m g y (+ a small contact part): ~ density
    (r0, e0), (r1, e1), _ = rows
    assert r0 != r1 and e1 / e0 == pytest.approx(r1 / r0, rel=1e-3)


def test_vector_lanes_are_single_envs_with_the_same_seeds():
    n, steps, limit = 9, 10, 4  # 9: the threaded kernel; autoresets redraw
    venv = gym.make_vec(CRAWL, num_envs=n, vectorization_mode="vector_entry_point",
                        max_episode_steps=limit, randomize=SPEC)
    acts = np.random.default_rng(1).uniform(-1, 1, (steps, n, 3))
    obs, info = venv.reset(seed=20)
    assert info["randomized_c1"].shape == (n,) and info["_randomized_c1"].all()
    vo, vd = [obs], [np.array([info[k] for k in NAMES])]
    for a in acts:
        obs, _, _, _, info = venv.step(a)
        vo.append(obs)
        vd.append(np.array([info[k] for k in NAMES]))
    vo, vd = np.array(vo), np.array(vd)
    assert len(set(vd[:, 1, :].ravel())) > n  # every lane and episode its own body
    for i in (0, 4, 8):
        env = gym.make(CRAWL, max_episode_steps=limit, randomize=SPEC)
        o, inf = env.reset(seed=20 + i)
        so, sd = [o], [[inf[k] for k in NAMES]]
        pending = False
        for a in acts[:, i]:
            if pending:
                o, inf = env.reset()
                pending = False
            else:
                o, _, term, trunc, inf = env.step(a)
                pending = term or trunc
            so.append(o)
            sd.append([inf[k] for k in NAMES])
        np.testing.assert_array_equal(np.array(so), vo[:, i])  # bit for bit
        np.testing.assert_array_equal(np.array(sd), vd[:, :, i])


def test_same_step_final_info_has_the_ended_episodes_draws():
    venv = gym.make_vec(CRAWL, num_envs=2, vectorization_mode="vector_entry_point",
                        max_episode_steps=2, autoreset_mode="SameStep", randomize=SPEC)
    _, info0 = venv.reset(seed=0)
    venv.step(np.zeros((2, 3)))
    _, _, _, trunc, info = venv.step(np.zeros((2, 3)))
    assert trunc.all()
    np.testing.assert_array_equal(info["final_info"]["randomized_c1"], info0["randomized_c1"])
    assert not np.array_equal(venv.unwrapped.core.draws[:, 1], info0["randomized_c1"])
    from contractile_gym.envs.sb3 import ContractileSB3VecEnv

    sb3 = ContractileSB3VecEnv(CRAWL, num_envs=2, randomize=SPEC)  # flat keys for Monitor
    sb3.reset()
    infos = sb3.step(np.zeros((2, 3)))[3]
    assert infos[1]["randomized_c1"] == sb3.venv.core.draws[1, 1]


def test_the_cache_serves_reruns_and_is_bounded(monkeypatch):
    env = gym.make(CRAWL, randomize=SPEC)
    r = env.unwrapped.core.randomizer
    env.reset(seed=0)
    env.reset(seed=0)
    assert (r.misses, r.hits) == (1, 1)
    monkeypatch.setattr(rz, "CACHE_SIZE", 2)
    for seed in (1, 2, 3):
        env.reset(seed=seed)
    assert len(r._cache) == 2
    env.reset(seed=0)  # evicted: settled again
    assert r.misses == 5


def test_integer_and_size_draws_and_rendering():
    env = gym.make(CRAWL, render_mode="rgb_array", width=64, height=48,
                   randomize={"nu_f": [4, 6], "size": [0.6, 1.4]})
    sizes = set()
    for seed in range(3):
        _, info = env.reset(seed=seed)
        assert info["randomized_nu_f"] in (4.0, 5.0, 6.0)
        assert env.unwrapped.model.shape.size == info["randomized_size"]
        assert env.unwrapped.batch.iprm[0, layout.I_NU_F] == info["randomized_nu_f"]
        sizes.add(info["randomized_size"])
        assert env.render().shape == (48, 64, 3)
    assert len(sizes) == 3


def test_yaml_ranges_and_the_empty_spec():
    spec = parse_yaml("randomize: {c1: [3e4, 1.2e5], beta_f_at_d0: {low: 1.6e8, high: 1.6e10,"
                      " log: true}}")["randomize"]
    env = gym.make(CRAWL, **{"randomize": spec})
    assert [r.name for r in env.unwrapped.config.ranges] == ["c1", "beta_f_at_d0"]
    plain = gym.make(CRAWL, randomize={})
    _, info = plain.reset(seed=0)
    assert not any(k.startswith("randomized_") for k in info)


@pytest.mark.parametrize(("spec", "match"), [
    ({"colour": [0, 1]}, r"randomize: 'colour' cannot be randomized; the keys that can: size, "
                         r"density, c1"),
    ({"shape": ["disk", "square"]}, "'shape' cannot be randomized"),
    ([("c1", 1)], "randomize must be a mapping"),
    ({"c1": [2e5, 1e5]}, r"randomize.c1: low must be <= high"),
    ({"c1": [1e4, math.inf]}, r"randomize.c1.high must be finite"),
    ({"c1": [1e4, float("nan")]}, r"randomize.c1.high must be finite"),
    ({"c1": 5e4}, r"randomize.c1 must be a list \[low, high\]"),
    ({"c1": [1e4, 2e4, 3e4]}, r"randomize.c1 must be a list"),
    ({"c1": ["1e4", 2e4]}, r"randomize.c1.low must be a number"),
    ({"c1": {"low": 1e4, "hi": 2e4}}, r"randomize.c1 must be \[low, high\] or"),
    ({"c1": [1e4, 1e13]}, r"randomize.c1: its high end 1e\+13 is not a valid c1: body.c1 must "
                          r"be <= 1e\+12"),
    ({"density": [0.0, 500.0]}, r"randomize.density: its low end 0 is not a valid density"),
    ({"mu": [0.0, 100.0]}, r"randomize.mu is drawn log-uniformly, so low must be > 0"),
    ({"nu_f": [4.0, 6]}, r"randomize.nu_f.low must be an integer"),
    ({"nu_f": {"low": 4, "high": 6, "log": True}}, r"randomize.nu_f: an exponent"),
    ({"nu_r": [1, 8]}, r"randomize.nu_r: its low end 1 is not a valid nu_r: contact.nu_r"),
    ({"d0": [1e-3, 0.09], "size": [0.5, 1.0]},
     r"randomize: the draw \{size: 0.5, d0: 0.09\} \(a corner of the ranges\) is not a valid "
     r"body: contact.d0 must lie in"),
    ({"c1": [6e4, 1e11]}, r"randomize.c1: its high end 1e\+11 is not a valid c1: .*more than "
                          r"20000"),
])
def test_bad_ranges_raise_naming_the_key(spec, match):
    with pytest.raises(ParameterError, match=match):
        gym.make(CRAWL, randomize=spec)


def test_mu_may_start_at_zero_on_a_uniform_scale():
    env = gym.make(CRAWL, randomize={"mu": {"low": 0.0, "high": 100.0, "log": False}})
    _, info = env.reset(seed=0)
    assert 0.0 <= info["randomized_mu"] <= 100.0


@pytest.mark.parametrize(("env_id", "mode"), [(CRAWL, "contraction"), (JUMP, "couple")])
def test_both_env_checkers_pass_with_randomize(env_id, mode):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, action_mode=mode, randomize=SPEC)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(gym.make(env_id, action_mode=mode, randomize=SPEC), warn=True)
    assert env.observation_space == gym.make(env_id, action_mode=mode).observation_space


# --- a task with the adhesion channel: the level-1 adhesion follows the drawn body -------
@njit(cache=True)
def _hold_reward(step, active, params, task_state, task_terms, obs, terminated):
    for b in range(step.shape[0]):
        if active[b]:
            step[b].reward = step[b].reward_ctrl


HOLD = Task(name="hold", env_id="ContractileToyHold-v0", max_episode_steps=5,
            default_action_mode="contraction", reward=_hold_reward, adhesion_channel=True,
            defaults={"nu_a": 6, "beta_a_over_alpha_r": 1.0e5})


class _HoldEnv(ContractileEnv):
    task = HOLD


class _HoldVectorEnv(ContractileVectorEnv):
    task = HOLD


register_task(HOLD, _HoldEnv, _HoldVectorEnv)
ADHESION = {"beta_a_over_alpha_r": [5.0e4, 1.5e5], "density": [300.0, 500.0]}


def test_the_adhesion_level_scales_the_drawn_adhesion():
    env = gym.make(HOLD.env_id, randomize=ADHESION)
    for seed in (0, 1):
        _, info = env.reset(seed=seed)
        u = env.unwrapped
        full = u.model.contact.beta_a  # beta_a_over_alpha_r x the drawn alpha_r
        assert full == pytest.approx(info["randomized_beta_a_over_alpha_r"] * u.model.alpha_r,
                                     rel=1e-12)
        assert u.core.adhesion_max[0] == full == u.batch.prm[0, layout.P_BETA_A]  # starts at 1
        env.step(np.array([0.0, 0.0, 0.0, 0.0]))  # level (a + 1) / 2 = 0.5
        assert u.batch.prm[0, layout.P_BETA_A] == 0.5 * full
    venv = gym.make_vec(HOLD.env_id, num_envs=3, vectorization_mode="vector_entry_point",
                        randomize=ADHESION)
    vo, _ = venv.reset(seed=7)
    acts = np.random.default_rng(2).uniform(0, 1, (4, 3, 4))  # < 5: no autoreset
    vs = [venv.step(a)[0] for a in acts]
    single = gym.make(HOLD.env_id, randomize=ADHESION)
    so, _ = single.reset(seed=8)
    np.testing.assert_array_equal(so, vo[1])
    for a, v in zip(acts, vs, strict=True):
        np.testing.assert_array_equal(single.step(a[1])[0], v[1])
