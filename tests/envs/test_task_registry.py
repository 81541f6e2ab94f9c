"""A task is one module: a new one defined here, in a single file, becomes an environment
(``gym.make``, the native vector env, both env checkers, the SB3 adapter) and shows up,
with no other edit, in ``contractile-gym evaluate`` (its scripted baseline), the score
table, the table of tasks and the benchmark's task list."""

from __future__ import annotations

import importlib.util
import json
import pickle
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from contractile_gym.agents import benchmark
from numba import njit

import contractile_gym  # noqa: F401
from contractile_gym.cli import main
from contractile_gym.envs import ContractileEnv, ContractileVectorEnv, Task, TaskKeyword
from contractile_gym.envs.registry import TASKS, get_task, register_task
from contractile_gym.envs.task import ScriptedBaseline, TaskDoc, TaskMetric

ROOT = Path(__file__).resolve().parents[2]

# --- the whole toy task: reward the centre's upward speed ------------------------------


@njit(cache=True)
def _stand_tall_reward(step, active, params, task_state, task_terms, obs, terminated):
    for b in range(step.shape[0]):
        if active[b]:
            s = step[b]  # the body's step terms, by name
            r = params[0] * s.y_velocity
            task_terms[b, 0] = r
            s.reward = r + s.reward_ctrl


def _rise(env, first, infos):
    return float(infos[-1]["y_position"]) - float(first["y_position"])


@dataclass(frozen=True)
class _Squeeze:
    """A constant vertical couple."""

    level: float = 0.5
    action_mode: str = field(default="couple", init=False)

    def action(self, step, env, observation=None):
        return np.array([-self.level, 0.0])


TOY = Task(name="toy", env_id="ContractileToyStandTall-v0", max_episode_steps=7,
           default_action_mode="couple", reward=_stand_tall_reward,
           term_names=("reward_up",),
           keywords={"up_weight": TaskKeyword(2.0, "reward per m/s of upward speed")},
           metric=TaskMetric("rise", "m", "rise of the centre", _rise),
           baselines={"toy-squeeze": ScriptedBaseline(_Squeeze, {"level": 0.8})},
           doc=TaskDoc("stand tall", '`"couple"`', "never terminates"))

register_task(TOY)
# -----------------------------------------------------------------------------------------


def test_the_toy_task_is_registered_everywhere():
    assert get_task(TOY.env_id) is TOY and TASKS[TOY.env_id] is TOY
    assert gym.spec(TOY.env_id).max_episode_steps == 7
    env = gym.make(TOY.env_id, up_weight=3.0, reset_noise_scale=0.0)
    # the shared env class serves it; a pickle (an env sent to a subprocess) names the task
    assert type(env.unwrapped) is ContractileEnv and env.unwrapped.task is TOY
    assert pickle.loads(pickle.dumps(env.unwrapped)).task is TOY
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
    assert isinstance(venv.unwrapped, ContractileVectorEnv) and venv.unwrapped.task is TOY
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


# --- the toy task everywhere a task is listed ----------------------------------------------


def _docgen(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "docgen" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_toy_baseline_is_evaluated_by_the_cli(capsys):
    assert main(["evaluate", "baseline:toy-squeeze", "--episodes", "2", "--json",
                 "--no-progress"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["env_id"] == TOY.env_id  # the baseline's own task
    assert [e["steps"] for e in doc["episodes"]] == [7, 7]
    metric = doc["task_metric"]
    assert metric["name"] == "rise" and len(metric["values"]) == 2
    assert all(np.isfinite(metric["values"]))
    # its gait ran with the baseline's settings (0.8), not the class default (0.5)
    from contractile_gym.agents.loading import load_agent

    make_policy, env_id, _, _, _ = load_agent("baseline:toy-squeeze")
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    action, _ = make_policy(env.unwrapped).predict(obs, episode_start=np.array([True]))
    np.testing.assert_array_equal(action, np.array([-0.8, 0.0], np.float32))


def test_the_toy_task_is_in_the_score_table_and_the_table_of_tasks():
    scores, tasks = _docgen("task_scores"), _docgen("task_table")
    assert TOY in scores.scored_tasks()
    row = scores.scores(TOY, episodes=1)
    assert row["scripted"] == "toy-squeeze" and row["measure"] == "rise of the centre (m)"
    assert set(row["policies"]) == {"random", "zero", "scripted"}
    assert all(r["steps_mean"] == 7 for r in row["policies"].values())
    table = scores.table({"tasks": {TOY.env_id: row}})
    assert f"| {TOY.env_id} | return (rise of the centre (m)) |" in table
    line = tasks.row(TOY)
    assert line == f"| `{TOY.env_id}` | stand tall | `\"couple\"` | 7 (0.14 s) | never terminates |"
    assert line in tasks.table([TOY.env_id])


def test_the_toy_task_is_in_the_benchmarks_task_list():
    assert TOY.env_id in benchmark.benchmark_tasks()
    assert benchmark.scripted_baselines(TOY.env_id) == ["baseline:toy-squeeze"]
    jobs = benchmark.plan_jobs([TOY.env_id], ["ppo", "sac"], {"ppo": 2, "sac": 2},
                               benchmark.DEFAULT_STEPS, Path("runs"))
    assert [(j.algo, j.seed) for j in jobs] == [("ppo", 0), ("ppo", 1)]  # not off-policy
    base = benchmark.run_baselines(TOY.env_id, episodes=1, max_steps=None)
    assert set(base) == {"random", "zero", "toy-squeeze"}
    summary = benchmark.summarize(TOY.env_id, [], base)
    assert summary["metric"]["name"] == "rise" and summary["task"] == "toy"


def test_the_shipped_docs_tables_are_generated():
    text = (ROOT / "docs" / "envs.md").read_text(encoding="utf-8")
    assert _docgen("task_table").table() in text, "run python docgen/task_table.py"
    scores = json.loads((ROOT / "docs" / "task_scores.json").read_text(encoding="utf-8"))
    assert _docgen("task_scores").table(scores) in text, "run python docgen/task_scores.py"


def test_a_baseline_name_is_taken_once():
    other = Task(name="toy2", env_id="ContractileToyTwo-v0", max_episode_steps=3,
                 default_action_mode="couple", reward=_stand_tall_reward,
                 baselines={"toy-squeeze": ScriptedBaseline(_Squeeze)})
    with pytest.raises(ValueError, match="toy-squeeze"):
        register_task(other)
    assert other.env_id not in TASKS


# --- a third-party task, found through its package's entry point ---------------------------

PLUGIN = """
from numba import njit
from contractile_gym.envs import Task

@njit(cache=True)
def still_reward(step, active, params, task_state, task_terms, obs, terminated):
    for b in range(step.shape[0]):
        if active[b]:
            step[b].reward = step[b].reward_ctrl

STILL = Task(name="still", env_id="ContractilePluginStill-v0", max_episode_steps=3,
             default_action_mode="couple", reward=still_reward)
"""


def test_an_installed_plugin_task_is_found_and_a_broken_one_is_reported(tmp_path):
    (tmp_path / "still_task.py").write_text(PLUGIN)
    dist = tmp_path / "still_task-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: still-task\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[contractile_gym.tasks]\nstill = still_task:STILL\nbroken = no_such_module_here\n")
    code = ("import gymnasium as gym, contractile_gym\n"
            "env = gym.make('ContractilePluginStill-v0')\n"
            "env.reset(seed=0)\n"
            "print(env.spec.max_episode_steps, 'ContractileCrawl-v0' in gym.registry)\n")
    env = {**__import__("os").environ, "PYTHONPATH": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=tmp_path, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["3", "True"]
    assert "'broken'" in out.stderr and "no_such_module_here" in out.stderr
