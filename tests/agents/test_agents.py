"""Agents: config validation, the paper's gaits as policies, and the whole training loop."""

from __future__ import annotations

import json

import numpy as np
import pytest
from contractile_gym.agents.agent_config import (
    AgentConfigError,
    load_agent_config,
    parse_agent_config,
)
from contractile_gym.agents.baselines import OpenLoopPolicy
from contractile_gym.agents.episodes import evaluate_policy
from contractile_gym.agents.loading import load_agent

from contractile_gym.cli import main
from contractile_gym.envs.crawl import Fig9Gait
from contractile_gym.envs.jump import Fig8Couple


@pytest.mark.parametrize("name", ["ppo_crawl", "ppo_crawl_couple", "ppo_jump",
                                  "ppo_jump_contraction"])
def test_bundled_agent_configs_load(name):
    cfg = load_agent_config(f"configs/agents/{name}.yaml")
    assert cfg.env_id in ("ContractileCrawl-v0", "ContractileJump-v0")
    assert cfg.env_kwargs["action_mode"] in ("contraction", "couple")


@pytest.mark.parametrize("data,match", [
    ({"env_id": "ContractileCrawl-v0", "n_env": 4}, "unknown key 'n_env'"),
    ({"env_id": "ContractileCrawl-v0", "n_envs": 0}, "n_envs"),
    ({"env_id": "ContractileCrawl-v0", "ppo": {"lr": 1}}, "ppo.lr"),
    ({"env_id": "ContractileCrawl-v0", "n_envs": 3, "ppo": {"n_steps": 10, "batch_size": 7}},
     "batch_size"),
    ({"env_id": ""}, "env_id"),
    ({"env_id": "ContractileCrawl-v0", "total_timesteps": "many"}, "total_timesteps"),
])
def test_broken_agent_configs_are_refused(data, match):
    with pytest.raises(AgentConfigError, match=match):
        parse_agent_config(data)



@pytest.mark.parametrize("change,message", [
    ({"n_envs": 0}, "n_envs must be an integer >= 1, got 0"),
    ({"seed": 1.5}, "seed must be an integer >= 0, got 1.5"),
    ({"env_id": 3}, "env_id must be a non-empty string, got 3"),
    ({"policy": "CnnPolicy"}, "policy must be one of MlpPolicy, got 'CnnPolicy'"),
    ({"normalize": "yes"}, "normalize must be a mapping, got 'yes'"),
    ({"normalize": {"norm_obz": True}}, "unknown key 'normalize.norm_obz' (allowed: clip_obs,"),
    ({"ppo": {"learning_rate": "fast"}}, "ppo.learning_rate must be a number >= 0, got 'fast'"),
    ({"ppo": {"gamma": 10**400}}, "ppo.gamma is too large: an integer of about 401 digits"),
    ({"ppo": {"use_sde": 1}}, "ppo.use_sde must be true or false, got 1"),
    ({"ppo": {"n_epochs": 0}}, "ppo.n_epochs must be an integer >= 1, got 0"),
    ({"algo": "td3", "td3": {"noise_type": "ou"}}, "td3.noise_type must be one of normal, got"),
    ({"algo": "sac", "sac": {"ent_coef": "auto_x"}}, "sac.ent_coef must be a number, 'auto' or"),
])
def test_agent_config_messages_name_the_key_and_what_it_takes(change, message):
    with pytest.raises(AgentConfigError) as err:
        parse_agent_config({"env_id": "ContractileCrawl-v0", **change})
    assert message in str(err.value)


def test_agent_config_keeps_the_values_it_checks():
    cfg = parse_agent_config({"env_id": "ContractileCrawl-v0", "algo": "sac", "sac": {
        "ent_coef": "auto_0.1", "learning_rate": 3, "target_entropy": -2.5}})
    assert cfg.sac == {"ent_coef": "auto_0.1", "learning_rate": 3, "target_entropy": -2.5}
    assert type(cfg.sac["learning_rate"]) is int  # checked, not converted


def test_override_keeps_batch_size_a_divisor():
    cfg = load_agent_config("configs/agents/ppo_crawl.yaml").with_overrides(n_envs=6)
    assert (cfg.n_envs * cfg.ppo["n_steps"]) % cfg.ppo["batch_size"] == 0


@pytest.mark.slow
def test_fig9_gait_reproduces_the_paper_shape_and_crawls_forward():
    res = evaluate_policy(lambda env: OpenLoopPolicy(Fig9Gait(), env), "ContractileCrawl-v0",
                          {"action_mode": "contraction"}, episodes=1, max_steps=150)
    assert res.episodes[0].distance > 0.1  # mirror=True crawls towards +x
    assert np.isfinite(res.episodes[0].cost_of_transport)


def test_fig8_couple_lifts_the_body():
    res = evaluate_policy(lambda env: OpenLoopPolicy(Fig8Couple(), env), "ContractileJump-v0",
                          {"action_mode": "couple"}, episodes=1, max_steps=100)
    assert res.episodes[0].peak_clearance > 3 * 1.3e-3


def test_baseline_spec_loads_from_config():
    make_policy, env_id, env_kwargs, normalizer, label = load_agent("baseline:fig9-tuned")
    assert env_id == "ContractileCrawl-v0" and env_kwargs["action_mode"] == "contraction"
    assert normalizer is None and label == "baseline:fig9-tuned"


@pytest.mark.slow
def test_train_save_load_evaluate_loop(tmp_path, capsys):
    """The whole loop on a tiny budget: train -> save -> load -> evaluate -> curve."""
    run = tmp_path / "run"
    assert main(["train", "configs/agents/ppo_crawl.yaml", "--timesteps", "2048", "--n-envs",
                 "8", "--out", str(run), "--no-progress"]) == 0
    for f in ("model.zip", "vecnormalize.pkl", "config.yaml", "progress.csv", "summary.json"):
        assert (run / f).exists(), f
    summary = json.loads((run / "summary.json").read_text())
    assert summary["timesteps"] >= 2048
    capsys.readouterr()
    curve = tmp_path / "curve.png"
    assert main(["evaluate", str(run), "--episodes", "1", "--max-steps", "20", "--json",
                 "--plot", str(curve)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["env_id"] == "ContractileCrawl-v0"
    assert set(out["summary"]) >= {"distance", "cost_of_transport", "episode_return"}
    assert curve.stat().st_size > 1000


def test_baselines_are_compared_at_the_controllers_tolerance():
    from contractile_gym.agents.loading import same_tolerance

    base = {"action_mode": "contraction"}
    assert same_tolerance(base, {"action_mode": "couple", "tol": 1e-4}) == {
        "action_mode": "contraction", "tol": 1e-4}
    assert same_tolerance(base, {"action_mode": "couple"}) == base
    assert "tol" not in base  # not modified in place


def test_learning_curve_says_when_no_episode_has_finished():
    from contractile_gym.agents.curves import learning_curve_figure

    empty = learning_curve_figure([{"time/total_timesteps": "2048", "rollout/ep_rew_mean": ""}])
    texts = [t.get_text() for t in empty.axes[0].texts]
    assert any("no episode has finished yet" in t and "2,048" in t for t in texts)
    rows = [{"time/total_timesteps": str(k * 1_000_000), "rollout/ep_rew_mean": str(k)}
            for k in range(1, 6)]
    fig = learning_curve_figure(rows)
    fig.canvas.draw()
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels() if t.get_text()]
    assert labels and all(len(t) <= 6 for t in labels)  # "2 M", not "2000000"
    assert not fig.axes[0].texts


@pytest.mark.parametrize(("batch", "rollout", "fitted"), [(64, 2048, 64), (100, 2048, 64),
                                                          (5000, 2048, 2048), (64, 2 * 7, 14),
                                                          (6, 35, 5)])
def test_ppo_batch_is_fitted_to_the_largest_divisor_of_the_rollout(batch, rollout, fitted):
    from contractile_gym.agents.agent_config import fit_ppo_batch

    assert fit_ppo_batch(batch, rollout) == fitted


def test_cost_of_transport_uses_the_episodes_own_weight_under_randomize():

    make_policy, env_id, env_kwargs, normalizer, label = load_agent("baseline:fig9-tuned")
    heavy = {**env_kwargs, "randomize": {"density": [1600.0, 1600.0]}}  # 4x the standard 400
    res = evaluate_policy(make_policy, env_id, heavy, episodes=1, max_steps=60)
    ep = res.episodes[0]
    assert ep.energy > 0 and ep.distance != 0
    weight = ep.energy / (ep.cost_of_transport * abs(ep.distance))
    import gymnasium as gym

    base_weight = gym.make(env_id, **env_kwargs).unwrapped.config.weight
    assert weight == pytest.approx(4.0 * base_weight, rel=1e-9)
