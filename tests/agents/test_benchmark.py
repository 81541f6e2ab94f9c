"""The learning benchmark: its plan, curves, task metrics, and a tiny run's outputs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from contractile_gym.agents import benchmark
from contractile_gym.agents.zoo import load_zoo_config

from contractile_gym.cli import main
from contractile_gym.envs.registry import TASKS, register_builtin_tasks

register_builtin_tasks()
CRAWL = "ContractileCrawl-v0"


def test_plan_runs_ppo_everywhere_and_off_policy_on_its_tasks(tmp_path):
    seeds = {"ppo": 3, "sac": 2, "td3": 2}
    jobs = benchmark.plan_jobs(sorted(TASKS), ["ppo", "sac", "td3"], seeds,
                               benchmark.DEFAULT_STEPS, tmp_path)
    for env_id, task in TASKS.items():
        mine = [j for j in jobs if j.env_id == env_id]
        assert sorted(j.seed for j in mine if j.algo == "ppo") == [0, 1, 2]
        off = sorted((j.algo, j.seed) for j in mine if j.algo != "ppo")
        expected = ([("sac", 0), ("sac", 1), ("td3", 0), ("td3", 1)]
                    if task.off_policy_benchmark else [])
        assert off == expected
    assert len({j.run_dir for j in jobs}) == len(jobs)  # one folder per run


def test_unknown_tasks_and_algorithms_are_refused(tmp_path, capsys):
    assert main(["benchmark", "--tasks", "ContractileFly-v0", "--out", str(tmp_path)]) == 2
    assert "'ContractileFly-v0' is not a registered task" in capsys.readouterr().err
    assert main(["benchmark", "--algos", "ppo,a2c", "--out", str(tmp_path)]) == 2
    assert "unknown algorithm 'a2c'" in capsys.readouterr().err


def test_a_short_budget_shrinks_the_rollout_and_the_warm_up():
    ppo = benchmark.fit_budget(load_zoo_config("ppo", CRAWL), 300)
    rollout = ppo.n_envs * ppo.ppo["n_steps"]
    assert rollout <= 300 and rollout % ppo.ppo["batch_size"] == 0
    assert ppo.total_timesteps == 300
    sac = benchmark.fit_budget(load_zoo_config("sac", CRAWL), 300)
    assert sac.sac["learning_starts"] == 150
    full = benchmark.fit_budget(load_zoo_config("ppo", CRAWL), 10**6)
    assert full.ppo == load_zoo_config("ppo", CRAWL).ppo  # a real budget changes nothing


def test_learning_curve_is_the_running_mean_against_env_steps(tmp_path):
    path = tmp_path / "monitor.csv"
    rows = "\n".join(f"{r},100,{i}" for i, r in enumerate([1.0, 3.0, 5.0]))
    path.write_text('#{"t_start": 0}\nr,l,t\n' + rows + "\n")
    curve = benchmark.learning_curve(path, 500)
    steps, values = np.array(curve["steps"]), np.array(curve["return"])
    assert steps[-1] == 500 and len(steps) == benchmark.CURVE_POINTS
    assert np.all(np.isnan(values[steps < 100]))  # before the first episode ends
    assert values[steps == 100][0] == 1.0
    assert values[(steps >= 200) & (steps < 300)][0] == 2.0  # mean of the first two
    assert values[-1] == 3.0


def test_task_metrics_read_the_episode_infos():
    class Env:
        class config:  # noqa: N801
            task_values = {"forward_direction": -1.0}

    first = {"x_position": 1.0, "clearance": 0.001, "distance_to_target": 0.7}
    infos = [{"x_position": 0.5, "clearance": 0.004, "distance_to_target": 0.3},
             {"x_position": 0.2, "clearance": 0.002, "distance_to_target": 0.1}]
    metric = {t.name: t.metric for t in TASKS.values()}
    assert metric["crawl"].value(Env, first, infos) == pytest.approx(0.8)  # towards -x
    assert metric["jump"].value(Env, first, infos) == 0.004
    assert metric["climb"].value(Env, first, infos) == pytest.approx(-0.8)  # slid down
    assert metric["reach"].value(Env, first, infos) == 0.1
    assert not metric["reach"].higher_is_better


@pytest.mark.slow
def test_tiny_benchmark_writes_json_markdown_and_curves(tmp_path, capsys):
    out, runs = tmp_path / "docs", tmp_path / "runs"
    code = main(["benchmark", "--out", str(out), "--runs", str(runs), "--tasks", CRAWL,
                 "--algos", "ppo,sac", "--ppo-steps", "256", "--sac-steps", "200",
                 "--ppo-seeds", "1", "--off-policy-seeds", "1", "--eval-episodes", "2",
                 "--eval-max-steps", "30", "--jobs", "1", "--threads", "1"])
    assert code == 0, capsys.readouterr().err
    doc = json.loads((out / "benchmark.json").read_text())
    assert doc["settings"]["steps"] == {"ppo": 256, "sac": 200}
    task = doc["tasks"][CRAWL]
    assert task["metric"]["name"] == "distance"
    agents = task["agents"]
    assert {"ppo", "sac", "random", "zero", "fig9-tuned"} <= set(agents)
    for name in ("ppo", "sac"):
        a = agents[name]
        assert a["kind"] == "learned" and a["seeds"] == 1
        assert a["per_seed"][0]["steps_per_s"] > 0 and a["wall_s_per_10k_steps"] > 0
        assert a["return"]["n"] == 1 and np.isfinite(a["metric"]["mean"])
    for name in ("random", "zero", "fig9-tuned"):
        assert agents[name]["episodes"] == 2 and agents[name]["return"]["n"] == 2
    assert abs(agents["zero"]["metric"]["mean"]) < 0.01  # the passive body stays put
    table = (out / "benchmark.md").read_text()
    assert f"## {CRAWL}" in table and "| fig9-tuned | 2 episodes |" in table
    assert "| ppo | 1 seed × 256 steps |" in table
    assert "| task | ppo | sac | random | zero | scripted | threshold |" in table
    assert f"| {CRAWL} | " in table and "(fig9-tuned) |" in table
    assert (out / "benchmark" / "crawl.png").stat().st_size > 1000
    # a second run into the same --runs folder is refused before anything trains
    assert main(["benchmark", "--out", str(out), "--runs", str(runs), "--tasks", CRAWL,
                 "--algos", "ppo", "--ppo-seeds", "1"]) == 2
    assert "holds a run already" in capsys.readouterr().err
    # --report-only rewrites the page from the JSON, training nothing
    (out / "benchmark.md").write_text("stale")
    assert main(["benchmark", "--out", str(out), "--runs", str(runs), "--report-only"]) == 0
    assert f"## {CRAWL}" in (out / "benchmark.md").read_text()


def _agent(kind: str, mean: float, std: float = 0.0) -> dict:
    return {"kind": kind, "return": {"mean": mean, "std": std, "n": 3}}


@pytest.mark.parametrize(("value", "up"), [(176.0, 180.0), (171.2, 180.0), (-4.84, -4.8),
                                           (0.0123, 0.013), (240.0, 240.0), (-587.0, -580.0)])
def test_thresholds_round_up_at_two_significant_digits(value, up):
    assert benchmark.ceil_2g(value) == pytest.approx(up)


def test_threshold_is_the_best_algorithm_level_or_the_best_baseline():
    # the learned level (mean - std over seeds) above every baseline
    agents = {"ppo": _agent("learned", 358.0, 8.9), "random": _agent("baseline", 60.0),
              "scripted": _agent("baseline", 176.0)}
    assert benchmark.suggest_reward_threshold(agents) == 350.0
    # a baseline above every algorithm: no baseline solves the task
    agents["scripted"] = _agent("baseline", 587.0)
    assert benchmark.suggest_reward_threshold(agents) == 590.0
    assert benchmark.suggest_reward_threshold({"zero": _agent("baseline", 1.0)}) is None


def test_registered_thresholds_are_the_benchmarks():
    """Each task's reward_threshold is the one docs/benchmark.json suggests (rerun the
    benchmark, or `contractile-gym benchmark --report-only`, and copy it to the task)."""
    doc = json.loads((Path(__file__).parents[2] / "docs" / "benchmark.json").read_text())
    from contractile_gym.envs.registry import builtin_env_ids

    assert builtin_env_ids() == sorted(doc["tasks"])
    for env_id in builtin_env_ids():
        assert TASKS[env_id].reward_threshold == \
            doc["tasks"][env_id]["suggested_reward_threshold"], env_id
        # the page ran SAC on the tasks that ask for the off-policy algorithms
        assert ("sac" in doc["tasks"][env_id]["agents"]) == TASKS[env_id].off_policy_benchmark
