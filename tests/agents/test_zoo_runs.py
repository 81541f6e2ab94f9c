"""rl-baselines3-zoo trains and replays our tasks from configs/zoo (its own CLI)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from contractile_gym import resources


@pytest.mark.slow
@pytest.mark.parametrize("algo,params", [
    ("ppo", ["n_envs:2", "n_steps:64", "batch_size:64"]),
    ("sac", ["learning_starts:100"]),
])
def test_rl_zoo3_trains_and_enjoys_a_task(tmp_path, algo, params):
    pytest.importorskip("rl_zoo3")
    conf = resources.configs_dir("zoo") / f"{algo}.yml"
    common = ["--algo", algo, "--env", "ContractileCrawl-v0", "--gym-packages",
              "contractile_gym", "-f", str(tmp_path), "--device", "cpu",
              "--num-threads", "1"]  # small networks: threads only contend for cores
    train = subprocess.run(
        [sys.executable, "-m", "rl_zoo3.train", *common, "--conf-file", str(conf), "-n", "128",
         "--eval-freq", "-1", "--seed", "0", "-params", *params],
        capture_output=True, text=True, timeout=300)
    assert train.returncode == 0, train.stdout[-2000:] + train.stderr[-2000:]
    run = tmp_path / algo / "ContractileCrawl-v0_1"
    assert (run / "ContractileCrawl-v0.zip").is_file()
    assert (run / "ContractileCrawl-v0" / "vecnormalize.pkl").is_file()  # normalize: true
    enjoy = subprocess.run(
        [sys.executable, "-m", "rl_zoo3.enjoy", *common, "--exp-id", "1", "-n", "50",
         "--no-render", "--deterministic"], capture_output=True, text=True, timeout=300)
    assert enjoy.returncode == 0, enjoy.stdout[-2000:] + enjoy.stderr[-2000:]
    assert "Loading running average" in enjoy.stdout
