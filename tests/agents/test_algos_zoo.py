"""SAC and TD3 in agent configs, and the zoo-format hyperparameter files."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from contractile_gym.agents.agent_config import AgentConfigError, parse_agent_config
from contractile_gym.agents.zoo import (
    config_from_zoo,
    load_zoo_config,
    read_zoo,
    zoo_file,
    zoo_from_config,
)

from contractile_gym.envs.registry import TASKS, register_builtin_tasks

register_builtin_tasks()
CRAWL = "ContractileCrawl-v0"


@pytest.mark.parametrize("data,match", [
    ({"algo": "a2c"}, "algo must be one of"),
    ({"algo": "sac", "ppo": {"n_steps": 8}}, "section 'ppo' does not belong to algo 'sac'"),
    ({"algo": "sac", "sac": {"n_steps": 8}}, "unknown key 'sac.n_steps'"),
    ({"algo": "sac", "sac": {"ent_coef": "automatic"}}, "sac.ent_coef"),
    ({"algo": "sac", "sac": {"gradient_steps": -2}}, "sac.gradient_steps must be an integer"),
    ({"algo": "td3", "td3": {"policy_delay": 0}}, "td3.policy_delay"),
    ({"algo": "td3", "td3": {"noise_type": "ornstein"}}, "td3.noise_type"),
])
def test_broken_off_policy_configs_are_refused(data, match):
    with pytest.raises(AgentConfigError, match=match):
        parse_agent_config({"env_id": CRAWL, **data})


def test_a_ppo_config_reads_back_without_algo_and_sac_keeps_it():
    ppo = parse_agent_config({"env_id": CRAWL, "ppo": {"n_steps": 8}})
    assert "algo" not in ppo.to_dict() and ppo.hyperparams == {"n_steps": 8}
    sac = parse_agent_config({"env_id": CRAWL, "algo": "sac", "sac": {"ent_coef": "auto_0.1"}})
    data = sac.to_dict()
    assert data["algo"] == "sac" and "ppo" not in data and "td3" not in data
    assert parse_agent_config(data) == sac


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_every_registered_task_has_valid_zoo_hyperparameters(algo):
    for env_id in TASKS:  # its own entry or the default one
        cfg = load_zoo_config(algo, env_id)
        assert cfg.algo == algo and cfg.env_id == env_id and cfg.hyperparams
        # the entry goes back to the zoo's format unchanged in substance
        again = config_from_zoo(algo, env_id, zoo_from_config(cfg))
        assert again == cfg


def test_zoo_files_name_the_task_default_action_modes():
    for algo in ("ppo", "sac", "td3"):
        data = yaml.safe_load(zoo_file(algo).read_text())  # the zoo reads it so
        for env_id in (CRAWL, "ContractileJump-v0"):
            assert data[env_id]["env_kwargs"]["action_mode"] == TASKS[env_id].default_action_mode
        assert "default" in data and "env_kwargs" not in data["default"]


@pytest.mark.parametrize("entry,match", [
    ({"policy_kwargs": "dict(net_arch=[64])"}, "policy_kwargs must be a YAML mapping"),
    ({"normalize": "dict(norm_obs=True)"}, "normalize must be true, false or a YAML mapping"),
    ({"env_wrapper": "gymnasium.wrappers.TimeLimit"}, "'env_wrapper' is not supported"),
    ({"learning_rate": "lin_3e-4"}, "ppo.learning_rate"),
])
def test_zoo_entries_our_trainer_cannot_take_are_refused(entry, match):
    with pytest.raises(AgentConfigError, match=match):
        config_from_zoo("ppo", CRAWL, {"n_timesteps": 1000, "policy": "MlpPolicy", **entry})


def test_a_zoo_file_without_the_task_or_a_default_is_refused(tmp_path):
    path = tmp_path / "ppo.yml"
    path.write_text("Other-v0: {n_timesteps: 10}\n")
    with pytest.raises(AgentConfigError, match="no entry 'ContractileCrawl-v0'"):
        read_zoo("ppo", CRAWL, path)


def test_zoo_normalize_uses_the_algorithm_gamma():
    cfg = config_from_zoo("ppo", CRAWL, {"normalize": True, "gamma": 0.95})
    assert cfg.normalize == {"norm_obs": True, "norm_reward": True, "gamma": 0.95}


def test_td3_noise_becomes_an_action_noise_object():
    from contractile_gym.agents.algos import algo_kwargs
    from stable_baselines3.common.noise import NormalActionNoise

    cfg = load_zoo_config("td3", CRAWL)
    kwargs = algo_kwargs(cfg, 3)
    assert isinstance(kwargs["action_noise"], NormalActionNoise)
    assert "noise_std" not in kwargs and "noise_type" not in kwargs
    assert np.allclose(kwargs["action_noise"]._sigma, 0.1)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_run_trains_and_evaluate_loads_the_same_policy(tmp_path, algo):
    """Our trainer runs SAC/TD3 and `evaluate` rebuilds their policy from the files
    without unpickling: its actions equal the trained model's."""
    import gymnasium as gym
    from contractile_gym.agents.benchmark import fit_budget
    from contractile_gym.agents.loading import load_agent
    from contractile_gym.agents.train import train
    from stable_baselines3 import SAC, TD3

    from contractile_gym.threads import set_threads

    set_threads(1)  # small networks: more threads only contend for the cores
    cfg = fit_budget(load_zoo_config(algo, CRAWL), 200).with_overrides(
        policy_kwargs={"net_arch": [32, 32]})
    run_dir = train(cfg, tmp_path / "run", progress=False)
    make_policy, env_id, env_kwargs, normalizer, _ = load_agent(str(run_dir))
    env = gym.make(env_id, **env_kwargs)
    policy = make_policy(env.unwrapped)
    model = {"sac": SAC, "td3": TD3}[algo].load(run_dir / "model.zip", device="cpu")  # ours
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        o = normalizer.normalize_obs(obs)
        mine, _ = policy.predict(o, deterministic=True)
        theirs, _ = model.predict(o, deterministic=True)
        assert np.allclose(mine, theirs)
        obs, *_ = env.step(mine)
    env.close()
