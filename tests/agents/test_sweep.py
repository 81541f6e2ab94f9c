"""Sweeps: the config's up-front checks, the missing-Ray error, and a tiny Ray Tune run."""

from __future__ import annotations

import json

import pytest
import yaml
from contractile_gym.agents import sweep
from contractile_gym.agents.agent_config import load_agent_config
from contractile_gym.agents.sweep_config import (
    SweepConfigError,
    load_sweep_config,
    parse_sweep_config,
)

from contractile_gym import resources
from contractile_gym.cli import main

BUNDLED = resources.configs_dir("sweeps") / "ppo_crawl.yaml"


def _bundled() -> dict:
    return yaml.safe_load(BUNDLED.read_text())


def test_bundled_sweep_config_is_valid():
    cfg = load_sweep_config(BUNDLED)
    assert cfg.algo == "ppo" and cfg.trials >= 2 and cfg.space
    assert cfg.base_config().total_timesteps == cfg.timesteps


@pytest.mark.parametrize("change,match", [
    ({"trails": 3}, "unknown key 'trails'"),
    ({"trials": 0}, r"trials must be an integer in \[1, 1000\], got 0"),
    ({"trials": 1000, "timesteps": 100_000_000}, "trials x timesteps"),
    ({"timesteps": 10**9}, "timesteps must be an integer"),
    ({"env_id": "ContractileFly-v0"}, "'ContractileFly-v0' is not a contractile_gym"),
    ({"space": {"lr": {"uniform": [0, 1]}}}, "space.lr is not a ppo hyperparameter"),
    ({"space": {"gamma": {"uniform": [1, 0]}}}, "space.gamma.uniform must be"),
    ({"space": {"gamma": {"normal": [0, 1]}}}, "space.gamma must be one distribution"),
    ({"space": {"n_epochs": {"randint": [0, 5]}}}, "space.n_epochs: the value 0"),
    ({"space": {"learning_rate": {"loguniform": [0, 1]}}}, "0 < low < high"),
    ({"space": {"policy_kwargs.activation_fn": {"choice": ["x"]}}}, "policy_kwargs keys"),
    ({"metric": "task_metric"}, "needs scheduler fifo"),
    ({"scheduler": "hyperband"}, "scheduler must be one of"),
    ({"overrides": {"seed": 3}}, "overrides must be a mapping of"),
])
def test_broken_sweep_configs_name_the_key(change, match):
    with pytest.raises(SweepConfigError, match=match):
        parse_sweep_config({**_bundled(), **change}, "s.yaml")


def test_trial_config_sets_policy_kwargs_and_keeps_batch_a_divisor():
    cfg = parse_sweep_config({**_bundled(), "overrides": {"n_envs": 3}})
    agent = cfg.trial_config({"policy_kwargs.net_arch": [32], "batch_size": 500})
    assert agent.policy_kwargs["net_arch"] == [32]
    assert (agent.n_envs * agent.ppo["n_steps"]) % agent.ppo["batch_size"] == 0


def test_choices_are_drawn_as_indices_and_decoded():
    cfg = load_sweep_config(BUNDLED)
    params = {d.key: (1 if d.kind == "choice" else d.args[0]) for d in cfg.space}
    values = sweep.decode(cfg, params)
    assert values["policy_kwargs.net_arch"] == [128, 128]


def test_missing_ray_is_a_clear_error(monkeypatch, tmp_path, capsys):
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("No module named 'ray'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    assert main(["sweep", str(BUNDLED), "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert "needs Ray Tune" in err and "contractile-gym[sweep]" in err


@pytest.mark.slow
def test_tiny_sweep_completes_and_writes_the_best_config(tmp_path, capsys):
    pytest.importorskip("ray.tune")
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump({
        "algo": "ppo", "env_id": "ContractileCrawl-v0", "trials": 2, "timesteps": 1024,
        "eval_episodes": 1, "scheduler": "asha", "searcher": "optuna", "reports": 2,
        "overrides": {"n_envs": 2},
        "space": {"learning_rate": {"loguniform": [1.0e-4, 1.0e-3]},
                  "policy_kwargs.net_arch": {"choice": [[32], [64, 64]]}}}))
    out = tmp_path / "out"
    assert main(["sweep", str(config), "--out", str(out), "--quiet"]) == 0, \
        capsys.readouterr().err
    doc = json.loads((out / "sweep.json").read_text())
    assert len(doc["trials"]) == 2 and all(t["error"] is None for t in doc["trials"])
    best = doc["best"]
    assert best["evaluated"] and best["score"] == max(t["score"] for t in doc["trials"])
    agent = load_agent_config(out / "best_config.yaml")  # trainable as it is
    assert agent.ppo["learning_rate"] == best["values"]["learning_rate"]
    assert agent.policy_kwargs["net_arch"] == best["values"]["policy_kwargs.net_arch"]
    zoo = yaml.safe_load((out / "best_zoo.yml").read_text())
    assert zoo["ContractileCrawl-v0"]["learning_rate"] == best["values"]["learning_rate"]
    # the same folder again is refused before Ray starts
    assert main(["sweep", str(config), "--out", str(out)]) == 2
