"""The command line: every argument is checked before any work, errors are one line with
exit code 2 (never a traceback), metrics survive a failing optional output, runs never
mix or leave partial folders, --threads, --version and the help text."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from contractile_gym.cli import build_parser, main
from contractile_gym.threads import available_threads, check_threads, set_threads

ROOT = Path(__file__).resolve().parent.parent
FIG9 = ["evaluate", "baseline:fig9-tuned"]  # the tuned Fig. 9 gait, the quickest agent
CRAWL_YAML = "configs/agents/ppo_crawl.yaml"
SWEEP_YAML = str(ROOT / "configs" / "sweeps" / "ppo_crawl.yaml")
PRETRAINED = "agents/pretrained/crawl_contraction"
_SCRIPT = Path(sys.executable).parent / "contractile-gym"
CLI = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "contractile_gym.cli"]


def cli(*argv: str, cwd: Path = ROOT, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run the installed command; stdin/stderr are pipes (no TTY: no progress bar)."""
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
    return subprocess.run([*CLI, *argv], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)


def assert_usage_error(res: subprocess.CompletedProcess, command: str, *fragments: str) -> None:
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    last = res.stderr.strip().splitlines()[-1]
    assert last.startswith(f"contractile-gym {command}: error: "), res.stderr
    for fragment in fragments:
        assert fragment in last, (fragment, last)


def _agent_yaml(tmp_path: Path, name: str, **changes: object) -> Path:
    """configs/agents/ppo_crawl.yaml with some top-level sections replaced."""
    import yaml

    data = yaml.safe_load((ROOT / CRAWL_YAML).read_text())
    data.update(changes)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def _files(folder: Path) -> set[Path]:
    return set(folder.rglob("*")) if folder.exists() else set()


# --------------------------------------------------------------------------- evaluate


def test_evaluate_checks_plot_before_running_episodes(tmp_path):
    video, plot = tmp_path / "ep.mp4", tmp_path / "c.png"
    start = time.perf_counter()
    res = cli("evaluate", PRETRAINED, "--video", str(video), "--plot", str(plot))
    assert_usage_error(res, "evaluate", "--plot", "progress.csv")
    assert not video.exists() and not plot.exists()  # no episode ran
    assert time.perf_counter() - start < 60


def test_evaluate_baseline_refuses_plot_at_once(tmp_path):
    res = cli("evaluate", "baseline:fig9-tuned", "--plot", str(tmp_path / "c.png"))
    assert_usage_error(res, "evaluate", "--plot needs a training run", "baseline:fig9-tuned")


def test_evaluate_writes_metrics_then_the_video(tmp_path):
    video = tmp_path / "sub" / "ep.mp4"
    video.parent.mkdir()  # an output's folder must exist (a missing one is refused)
    res = cli("evaluate", "baseline:fig9-tuned", "--episodes", "1", "--max-steps", "5", "--json",
              "--video", str(video))
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)  # stdout is only the JSON
    assert out["episodes"][0]["steps"] == 5
    written = [p for p in (video, video.with_suffix(".gif")) if p.exists()]
    assert len(written) == 1 and written[0].stat().st_size > 0
    assert "video saved to" in res.stderr
    assert "step/s" not in res.stderr and "%|" not in res.stderr  # no bar off a terminal


def test_evaluate_at_another_tolerance_changes_the_episode():
    def distance(*extra: str) -> float:
        res = cli(*FIG9, "--episodes", "1", "--max-steps", "40", "--json", *extra)
        assert res.returncode == 0, res.stderr
        return json.loads(res.stdout)["episodes"][0]["distance"]

    assert distance("--tol", "1e-5") != distance()


def test_evaluate_reports_the_tasks_own_metric():
    res = cli("evaluate", "baseline:climb-shear", "--episodes", "1", "--max-steps", "5", "--json")
    assert res.returncode == 0, res.stderr
    metric = json.loads(res.stdout)["task_metric"]
    assert metric["name"] == "height_climbed" and len(metric["values"]) == 1
    table = cli("evaluate", "baseline:climb-shear", "--episodes", "1", "--max-steps", "5")
    assert "height_climbed" in table.stdout and "(the task's metric)" in table.stdout


def test_evaluate_keeps_the_metrics_when_the_video_fails(tmp_path, capsys, monkeypatch):
    import contractile_gym.rendering

    def broken(*args, **kwargs):
        raise OSError("No space left on device")

    monkeypatch.setattr(contractile_gym.rendering, "write_video", broken)
    code = main([*FIG9, "--episodes", "1", "--max-steps", "3",
                 "--video", str(tmp_path / "ep.mp4")])
    captured = capsys.readouterr()
    assert code == 1
    assert "distance" in captured.out and "cost_of_transport" in captured.out
    assert "--video" in captured.err and "No space left on device" in captured.err


def test_evaluate_unknown_baseline_lists_them():
    res = cli("evaluate", "baseline:fig7")
    assert_usage_error(res, "evaluate", "'baseline:fig7'", "baseline:fig9-tuned",
                       "baseline:fig8-paper")


def test_evaluate_zero_episodes_is_a_usage_error():
    res = cli("evaluate", "baseline:fig9-tuned", "--episodes", "0")
    assert_usage_error(res, "evaluate", "--episodes", "must be >= 1, got 0")
    assert "nan" not in res.stdout


def test_evaluate_an_agent_config_says_what_to_pass():
    res = cli("evaluate", CRAWL_YAML)
    assert_usage_error(res, "evaluate", "is an agent config, not a trained run",
                       f"contractile-gym train {CRAWL_YAML}")


def test_evaluate_refuses_another_task_without_the_flag():
    res = cli("evaluate", PRETRAINED, "--env", "ContractileJump-v0")
    assert_usage_error(res, "evaluate", "--env ContractileJump-v0",
                       "trained on ContractileCrawl-v0", "--allow-other-env")


def test_evaluate_refuses_an_env_the_run_does_not_fit(tmp_path):
    import yaml

    run = tmp_path / "run"
    shutil.copytree(ROOT / PRETRAINED, run)
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    cfg["env_kwargs"]["forward_direction"] = 1.0  # a crawl-only keyword
    (run / "config.yaml").write_text(yaml.safe_dump(cfg))
    res = cli("evaluate", str(run), "--env", "ContractileJump-v0", "--allow-other-env")
    assert_usage_error(res, "evaluate", "--env ContractileJump-v0", "forward_direction")


def test_evaluate_checks_the_runs_recorded_env_kwargs(tmp_path):
    import yaml

    run = tmp_path / "run"
    shutil.copytree(ROOT / PRETRAINED, run)
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    cfg["env_kwargs"]["stretch_limt"] = 1.3
    (run / "config.yaml").write_text(yaml.safe_dump(cfg))
    res = cli("evaluate", str(run))
    assert_usage_error(res, "evaluate", "env_kwargs.stretch_limt", str(run / "config.yaml"),
                       "did you mean 'stretch_limit'")


def test_evaluate_shows_progress_only_when_asked(capsys):
    from contractile_gym.agents.baselines import OpenLoopPolicy
    from contractile_gym.agents.episodes import evaluate_policy

    from contractile_gym.envs.crawl import Fig9Gait

    def run(progress: bool) -> str:
        evaluate_policy(lambda env: OpenLoopPolicy(Fig9Gait(), env), "ContractileCrawl-v0",
                        {"action_mode": "contraction"}, episodes=2, max_steps=3,
                        progress=progress, label="fig9")
        return capsys.readouterr().err

    bar = run(True)
    assert "fig9:" in bar and "/6 [" in bar and "step/s" in bar
    assert run(False) == ""


@pytest.mark.parametrize("module", ["evaluate", "train", "quickstart"])
def test_module_entry_points_give_the_same_errors(module):
    argv = {"evaluate": ["baseline:fig7"], "train": [CRAWL_YAML, "--n-envs", "0"],
            "quickstart": ["--episodes", "0"]}[module]
    res = subprocess.run([sys.executable, "-m", f"contractile_gym.agents.{module}", *argv],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert_usage_error(res, module)


# --------------------------------------------------------------------------- train


def test_train_zero_envs_is_a_usage_error(tmp_path):
    res = cli("train", CRAWL_YAML, "--n-envs", "0", "--out", str(tmp_path / "run"))
    assert_usage_error(res, "train", "--n-envs", "must be >= 1, got 0")
    assert not (tmp_path / "run").exists()


def test_train_misspelt_env_kwarg_names_key_and_file_and_creates_nothing(tmp_path):
    bad = _agent_yaml(tmp_path, "bad.yaml", env_kwargs={"action_mode": "contraction",
                                                         "tol_x": 1e-4})
    work = tmp_path / "work"
    work.mkdir()
    res = cli("train", str(bad), cwd=work)  # default run folder: runs/... under cwd
    assert_usage_error(res, "train", "env_kwargs.tol_x", str(bad), "did you mean 'tol'")
    assert _files(work) == set()


def test_train_refuses_a_non_empty_out(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "config.yaml").write_text("earlier run\n")
    res = cli("train", CRAWL_YAML, "--timesteps", "2048", "--n-envs", "8", "--out", str(out))
    assert_usage_error(res, "train", f"--out '{out}' is not empty", "--overwrite")
    assert (out / "config.yaml").read_text() == "earlier run\n"


def test_interrupted_train_leaves_no_run_folder(tmp_path):
    out = tmp_path / "run"
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    proc = subprocess.Popen([*CLI, "train", CRAWL_YAML, "--timesteps", "1000000", "--n-envs",
                             "8", "--out", str(out), "--threads", "1"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the run folder appears after the imports and, on a cold numba cache, a full compile
        # of the core: minutes on a loaded 2-core machine (120 s was not always enough)
        deadline = time.monotonic() + 600
        while not (out / "config.yaml").exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the run folder never appeared"
            time.sleep(0.1)
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "removed what it had written" in err
    assert "Traceback" not in err
    assert not out.exists()


def _fake_train(fail: bool):
    def train(cfg, out, progress=True):
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "config.yaml").write_text("new run\n")
        if fail:
            raise RuntimeError("the optimiser diverged")
        (out / "summary.json").write_text(json.dumps(
            {"timesteps": 1, "wall_time_s": 1.0, "timesteps_per_s": 1.0}))
        return out

    return train


@pytest.mark.parametrize("empty_before", [True, False])
def test_failed_train_removes_what_it_created(tmp_path, monkeypatch, empty_before):
    import contractile_gym.agents.train as train_module

    out = tmp_path / "run"
    if empty_before:
        out.mkdir()
    monkeypatch.setattr(train_module, "train", _fake_train(fail=True))
    with pytest.raises(RuntimeError, match="diverged"):
        main(["train", CRAWL_YAML, "--out", str(out)])
    assert out.exists() == empty_before and _files(out) == set()


def test_overwrite_replaces_a_run_only_once_the_new_one_is_complete(tmp_path, monkeypatch,
                                                                     capsys):
    import contractile_gym.agents.train as train_module

    out = tmp_path / "run"
    out.mkdir()
    (out / "model.zip").write_text("old model\n")
    monkeypatch.setattr(train_module, "train", _fake_train(fail=True))
    with pytest.raises(RuntimeError):
        main(["train", CRAWL_YAML, "--out", str(out), "--overwrite"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no backup left
    assert (out / "model.zip").read_text() == "old model\n"  # the old run is back
    monkeypatch.setattr(train_module, "train", _fake_train(fail=False))
    assert main(["train", CRAWL_YAML, "--out", str(out), "--overwrite"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["config.yaml", "summary.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


# --------------------------------------------------------------------------- threads


def test_set_threads_sets_numba_and_torch():
    import numba
    import torch

    before = (numba.get_num_threads(), torch.get_num_threads())
    try:
        assert set_threads(1) == 1
        assert numba.get_num_threads() == 1 and torch.get_num_threads() == 1
        n = available_threads()
        assert set_threads() == n and numba.get_num_threads() == n
        assert torch.get_num_threads() == n
    finally:
        numba.set_num_threads(before[0])
        torch.set_num_threads(before[1])


@pytest.mark.parametrize("n", [0, -2, "max+1"])
def test_check_threads_refuses_out_of_range(n):
    n = available_threads() + 1 if n == "max+1" else n
    with pytest.raises(ValueError, match=rf"--threads must be an integer from 1 to "
                       rf"{available_threads()} .*got {n}"):
        check_threads(n)


@pytest.mark.parametrize("script", ["benchmarks/bench_core.py", "benchmarks/bench_envs.py"])
def test_benchmarks_refuse_bad_threads(script):
    res = subprocess.run([sys.executable, script, "--threads", "0"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "argument --threads: must be an integer from 1" in res.stderr


# --------------------------------------------------------------------------- help, version


def test_version():
    from contractile_gym import __version__

    res = cli("--version")
    assert res.returncode == 0 and res.stdout.strip() == f"contractile-gym {__version__}"


def _subparsers():
    parser = build_parser()
    (sub,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    return sub.choices


def test_every_option_has_help_and_defaults_are_shown():
    for name, parser in _subparsers().items():
        for action in parser._actions:
            assert action.help and action.help.strip(), (name, action.dest)
    def help_of(name: str) -> str:
        return " ".join(_subparsers()[name].format_help().split())  # unwrapped

    assert "deterministic episodes (default: 5)" in help_of("evaluate")
    assert "seed + i) (default: 0)" in help_of("evaluate")
    assert "e.g. --threads 1" in help_of("train")
    assert "(default: the config's, 20000" in help_of("quickstart")
    assert "(default: runs/quickstart)" in help_of("quickstart")


# --------------------------------------------------------------------------- bad input table


@pytest.fixture
def bad_inputs(tmp_path):
    """Files the table below refers to as {tmp}/NAME."""
    _agent_yaml(tmp_path, "tol_x.yaml", env_kwargs={"action_mode": "contraction",
                                                     "tol_x": 1e-4})
    _agent_yaml(tmp_path, "tol_5.yaml", env_kwargs={"action_mode": "contraction", "tol": 5})
    _agent_yaml(tmp_path, "hopper.yaml", env_id="Hopper-v5")
    _agent_yaml(tmp_path, "lr.yaml", ppo={"learning_rate": "fast"})
    _agent_yaml(tmp_path, "steps.yaml", n_envs=1, ppo={"n_steps": 1, "batch_size": 1})
    (tmp_path / "max_steps.yaml").write_text(
        "body: {shape: disk}\ninitial: {clearance: 0.01}\n"
        "run: {t_end: 0.05, max_steps: 100000000000000000000}\n")
    (tmp_path / "close.yaml").write_text("body: {shape: disk}\ninitial: {clearance: 1.0e-5}\n")
    (tmp_path / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    nested = "".join(f"{n}: &{n} [{','.join([f'*{p}'] * 9)}]\n"
                     for p, n in zip("abcdefgh", "bcdefghi", strict=True))
    (tmp_path / "bomb.yaml").write_text("a: &a [x,x,x,x,x,x,x,x,x]\n" + nested
                                        + "body: {shape: disk, size: *i}\n")
    (tmp_path / "afile").write_text("not a folder\n")
    (tmp_path / "elsewhere.npz").write_text("someone else's file\n")
    (tmp_path / "link.npz").symlink_to(tmp_path / "elsewhere.npz")
    (tmp_path / "link.mp4").symlink_to(tmp_path / "elsewhere.npz")
    (tmp_path / "linkdir").mkdir()
    (tmp_path / "linkdir" / "run.npz").symlink_to(tmp_path / "elsewhere.npz")
    (tmp_path / "notrun").mkdir()
    (tmp_path / "notrun" / "notes.txt").write_text("keep me\n")
    (tmp_path / "huge_int.yaml").write_text(f"body: {{shape: disk, density: 1{'0' * 400}}}\n")
    _agent_yaml(tmp_path, "net_arch.yaml", policy_kwargs={"net_arch": "foo"})
    pickled = tmp_path / "pickled_run"  # a crafted run: SB3's pickle, no vecnormalize.npz
    pickled.mkdir()
    for name in ("config.yaml", "model.zip"):
        shutil.copy(ROOT / PRETRAINED / name, pickled / name)
    (pickled / "vecnormalize.pkl").write_bytes(b"not read")
    return tmp_path


BAD = [
    # (argv, exit code, fragment of the error line)
    ([], 2, "required: COMMAND"),
    (["fly"], 2, "invalid choice: 'fly'"),
    (["scenarios", "extra"], 2, "unrecognized arguments: extra"),
    # train
    (["train", CRAWL_YAML, "--n-envs", "0"], 2, "argument --n-envs: must be >= 1, got 0"),
    (["train", CRAWL_YAML, "--timesteps", "0"], 2, "argument --timesteps: must be >= 1"),
    (["train", CRAWL_YAML, "--timesteps", "lots"], 2, "argument --timesteps: not an integer"),
    (["train", CRAWL_YAML, "--seed", "-1"], 2, "argument --seed: must be >= 0, got -1"),
    (["train", CRAWL_YAML, "--threads", "0"], 2, "argument --threads: must be an integer"),
    (["train", CRAWL_YAML, "--threads", "100000"], 2, "got 100000"),
    (["train", "{tmp}/missing.yaml"], 2, "missing.yaml"),
    (["train", "configs/agents"], 2, "CONFIG 'configs/agents' is a folder"),
    (["train", CRAWL_YAML, "--out", "{tmp}/afile"], 2, "afile' is a file, not a folder"),
    (["train", CRAWL_YAML, "--out", "{tmp}/notrun"], 2, "notrun' is not empty"),
    (["train", CRAWL_YAML, "--out", "{tmp}/notrun", "--overwrite"], 2,
     "does not look like a run folder"),
    (["train", CRAWL_YAML, "--out", "{tmp}/afile/run"], 2, "afile' is not a folder"),
    (["train", "{tmp}/tol_x.yaml"], 2, "tol_x.yaml: unknown key 'env_kwargs.tol_x'"),
    (["train", "{tmp}/tol_5.yaml"], 2, "tol_5.yaml: env_kwargs: tol must be <= 0.1"),
    (["train", "{tmp}/hopper.yaml"], 2, "'Hopper-v5' is not a contractile_gym environment"),
    (["train", "{tmp}/lr.yaml"], 2, "ppo.learning_rate must be a number >= 0, got 'fast'"),
    (["train", "{tmp}/steps.yaml"], 2, "n_envs * ppo.n_steps must be at least 2"),
    (["train", "configs/scenarios/fig9_crawl.yaml"], 2, "is a simulation config"),
    (["train", CRAWL_YAML, "--out", ""], 2, "argument --out: must not be empty"),
    (["train", SWEEP_YAML], 2, "looks like a sweep config"),
    (["train", "ppo_nothing"], 2, "not a bundled agent config (they are ppo_crawl,"),
    (["train", "{tmp}/net_arch.yaml"], 2,
     "policy_kwargs.net_arch must be a list of layer widths"),
    (["train", CRAWL_YAML, "--out", "/proc/nope/run"], 2, "cannot create '/proc/nope'"),
    # evaluate
    (["evaluate", "baseline:fig7"], 2, "unknown baseline 'baseline:fig7'"),
    (["evaluate", "baseline:fig9"], 2, "names two gaits: baseline:fig9-paper"),
    ([*FIG9, "--episodes", "0"], 2, "argument --episodes: must be >= 1"),
    ([*FIG9, "--episodes", "2.5"], 2, "--episodes: not an integer"),
    ([*FIG9, "--max-steps", "0"], 2, "argument --max-steps: must be >= 1"),
    ([*FIG9, "--seed", "-3"], 2, "argument --seed: must be >= 0"),
    ([*FIG9, "--threads", "-1"], 2, "argument --threads"),
    ([*FIG9, "--plot", "{tmp}/c.png"], 2, "--plot needs a training run"),
    ([*FIG9, "--video", "{tmp}/v.txt"], 2, "must end in .gif or .mp4"),
    ([*FIG9, "--video", "{tmp}/link.mp4"], 2, "is a symbolic link"),
    ([*FIG9, "--video", "{tmp}/afile/v.mp4"], 2, "afile' is not a folder"),
    ([*FIG9, "--video", "{tmp}/notrun"], 2, "must end in .gif or .mp4"),
    ([*FIG9, "--env", "Hopper-v5"], 2,
     "--env 'Hopper-v5' is not a contractile_gym environment"),
    ([*FIG9, "--env", "ContractileJump-v0"], 2, "--allow-other-env"),
    (["evaluate", CRAWL_YAML], 2, "is an agent config, not a trained run"),
    (["evaluate", "{tmp}/nothing"], 2, "no such run folder or model file"),
    (["evaluate", "{tmp}/notrun"], 2, "the folder has no model.zip"),
    (["evaluate", "README.md"], 2, "neither a run folder nor a model .zip"),
    (["evaluate", PRETRAINED, "--plot", "{tmp}/c.png"], 2, "has no progress.csv"),
    (["evaluate", PRETRAINED, "--plot", "{tmp}/c.xyz"], 2, "--plot '"),
    (["evaluate", PRETRAINED, "--env", "ContractileJump-v0"], 2, "trained on ContractileCrawl-v0"),
    (["evaluate", f"{PRETRAINED}/config.yaml"], 2, "is the config of a run: pass the run folder"),
    ([*FIG9, "--video", ""], 2, "argument --video: must not be empty"),
    (["evaluate", PRETRAINED, "--plot", " "], 2, "argument --plot: must not be empty"),
    ([*FIG9, "--video", "{tmp}/nowhere/v.mp4"], 2, "nowhere' does not exist"),
    (["evaluate", PRETRAINED, "--plot", "{tmp}/nowhere/c.png"], 2, "nowhere' does not exist"),
    (["evaluate", "{tmp}/pickled_run"], 2, "vecnormalize.pkl is a pickle"),
    # simulate
    (["simulate", "fig4_frictionless", "--t-end", "0"], 2, "argument --t-end: must be a finite"),
    (["simulate", "fig4_frictionless", "--t-end", "inf"], 2, "got inf"),
    (["simulate", "fig4_frictionless", "--tol", "nan"], 2, "argument --tol"),
    (["simulate", "fig4_frictionless", "--fps", "0"], 2, "argument --fps"),
    (["simulate", "fig4_frictionless", "--video"], 2, "--video needs --out"),
    (["simulate", "fig4_frictionless", "--out", ""], 2, "argument --out: must not be empty"),
    (["simulate", CRAWL_YAML], 2, "is an agent config (it has env_id)"),
    (["simulate", "fig10_nothing"], 2, "'fig10_nothing'"),
    (["simulate", "{tmp}/max_steps.yaml"], 2, "run.max_steps must be an integer in [1, 92233720"),
    (["simulate", "fig4_frictionless", "--t-end", "1e9"], 2, "raise run.output_interval"),
    (["simulate", "fig4_frictionless", "--tol", "1e-300"], 2, "run.tol must be >= 1e-12"),
    (["simulate", "{tmp}/close.yaml"], 2, "deep inside the contact layer"),
    (["simulate", "{tmp}/binary.yaml"], 2, "binary.yaml' is not UTF-8 text"),
    (["simulate", "{tmp}/bomb.yaml"], 2, "once its aliases are expanded"),
    (["simulate", "fig4_frictionless", "--out", "{tmp}/link.npz"], 2, "is a symbolic link"),
    (["simulate", "fig4_frictionless", "--out", "{tmp}/linkdir"], 2, "symbolic link"),
    (["simulate", "fig4_frictionless", "--out", "{tmp}/afile"], 2, "is a file, not a folder"),
    (["simulate", "fig4_frictionless", "--out", "{tmp}/afile/x.npz"], 2, "is not a folder"),
    (["simulate", "{tmp}"], 2, "is a folder, not a config file"),
    (FIG9 + ["--tol", "0.5"], 2, "tol must be <= 0.1, got 0.5"),
    (FIG9 + ["--tol", "-1"], 2, "argument --tol"),
    (["simulate", SWEEP_YAML], 2, "is a sweep config"),
    (["simulate", "fig4_frictionless", "--out", "/proc/nope/x"], 2, "cannot create '/proc/nope'"),
    (["simulate", "fig4_frictionless", "--out", "/proc/x.npz"], 2, "cannot write in '/proc'"),
    (["simulate", "{tmp}/huge_int.yaml"], 2, "body.density is too large"),
    # benchmark
    (["benchmark", "--tasks", "ContractileFly-v0"], 2, "is not a registered task"),
    (["benchmark", "--algos", "ppo,a2c"], 2, "--algos: unknown algorithm 'a2c'"),
    (["benchmark", "--ppo-steps", "0"], 2, "argument --ppo-steps: must be >= 1"),
    (["benchmark", "--sac-steps", "1000000000"], 2, "--sac-steps 1000000000: more than"),
    (["benchmark", "--out", "{tmp}/afile"], 2, "is not a folder"),
    # sweep
    (["sweep", "{tmp}/missing.yaml"], 2, "missing.yaml"),
    (["sweep", CRAWL_YAML], 2, "looks like an agent config"),
    (["sweep", "configs/scenarios/fig9_crawl.yaml"], 2, "is a simulation config"),
    (["sweep", SWEEP_YAML, "--trials", "0"], 2, "argument --trials: must be >= 1"),
    (["sweep", SWEEP_YAML, "--timesteps", "1000000000"], 2, "--timesteps 1000000000: more"),
    (["sweep", SWEEP_YAML, "--trials", "1000", "--timesteps", "100000000"], 2,
     "trials x timesteps"),
    # quickstart
    (["quickstart", "--timesteps", "0"], 2, "argument --timesteps: must be >= 1"),
    (["quickstart", "--episodes", "0"], 2, "argument --episodes: must be >= 1"),
    (["quickstart", "--threads", "0"], 2, "argument --threads"),
    (["quickstart", "--out", "{tmp}/notrun"], 2, "notrun' is not empty"),
    (["quickstart", "--out", "{tmp}/afile"], 2, "is a file, not a folder"),
]


@pytest.mark.parametrize("argv, code, fragment", BAD, ids=[" ".join(r[0]) for r in BAD])
def test_bad_input(bad_inputs, capsys, argv, code, fragment):
    argv = [a.replace("{tmp}", str(bad_inputs)) for a in argv]
    before = _files(bad_inputs), _files(ROOT / "runs")
    try:
        result = main(argv)
    except SystemExit as exc:  # argparse's own errors
        result = exc.code
    err = capsys.readouterr().err
    assert result == code, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("contractile-gym") and ": error: " in last, err
    assert fragment.replace("{tmp}", str(bad_inputs)) in last, err
    assert (_files(bad_inputs), _files(ROOT / "runs")) == before  # nothing was written


def test_bad_input_table_covers_every_command():
    commands = {argv[0] for argv, _, _ in BAD if argv}
    assert commands >= set(_subparsers())
    assert len(BAD) >= 30


def test_simulate_npz_suffix_in_any_case(tmp_path, capsys):
    out = tmp_path / "x.NPZ"
    assert main(["simulate", "fig4_frictionless", "--t-end", "0.05", "--out", str(out)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.NPZ"]
    assert "saved to" in capsys.readouterr().out


def test_simulate_checks_out_before_simulating(tmp_path, capsys, monkeypatch):
    import contractile_gym.simulate

    def never(*args, **kwargs):
        raise AssertionError("the simulation ran before --out was checked")

    monkeypatch.setattr(contractile_gym.simulate, "simulate", never)
    assert main(["simulate", "fig4_frictionless", "--out", "/proc/nope/x"]) == 2
    assert "cannot create '/proc/nope'" in capsys.readouterr().err
    # the trial write leaves nothing behind
    out = tmp_path / "a" / "b"
    assert main(["simulate", str(tmp_path / "none.yaml"), "--out", str(out)]) == 2
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("target", ["DIR", "FILE.npz"])
def test_simulate_refuses_to_overwrite_a_run_without_the_flag(tmp_path, capsys, target):
    out = tmp_path / "out" if target == "DIR" else tmp_path / "r.npz"
    npz = out / "run.npz" if target == "DIR" else out
    npz.parent.mkdir(exist_ok=True)
    npz.write_text("an earlier run\n")
    argv = ["simulate", "fig4_frictionless", "--t-end", "0.05", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "exists already" in err and "--overwrite" in err and "Traceback" not in err
    assert npz.read_text() == "an earlier run\n"
    if target == "FILE.npz":  # one real run is enough to show --overwrite replaces it
        assert main([*argv, "--overwrite"]) == 0
        assert npz.read_bytes()[:2] == b"PK"  # an .npz archive now


def test_evaluate_help_lists_every_registered_baseline():
    import re

    from contractile_gym.envs.registry import TASKS

    help_ = re.sub(r"-\s+", "-", " ".join(_subparsers()["evaluate"].format_help().split()))
    names = [name for task in TASKS.values() for name in task.baselines]
    assert {"fig9-paper", "fig9-tuned", "fig8-tuned", "climb-shear", "reach-fig9"} <= set(names)
    for name in names:
        assert name in help_, name


def test_evaluate_finds_the_run_of_a_checkpoint(tmp_path, capsys):
    from contractile_gym.agents.evaluate import plan_evaluation

    run = tmp_path / "run"
    shutil.copytree(ROOT / PRETRAINED, run)
    checkpoint = run / "checkpoints" / "ppo_200000_steps.zip"  # as train.py names them
    checkpoint.parent.mkdir()
    shutil.copy(run / "model.zip", checkpoint)
    args = build_parser().parse_args(["evaluate", str(checkpoint)])
    assert plan_evaluation(args).run_dir == run
    assert main(["evaluate", str(checkpoint), "--episodes", "1", "--max-steps", "2",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["episodes"][0]["steps"] == 2


def test_evaluate_table_prints_a_task_metric_that_is_a_common_one_once():
    from contractile_gym.agents.episodes import EpisodeMetrics, EvalResult

    episode = EpisodeMetrics(1.0, 0.5, 0.1, 0.05, 10.0, 2.0, 100)
    crawl = EvalResult("gait", "ContractileCrawl-v0", [episode], task_metric=[0.5],
                       task_metric_name="distance").table()
    rows = [r.split()[0] for r in crawl.splitlines()[1:]]
    assert rows.count("distance") == 1 and len(rows) == 6
    assert "(the task's metric)" in next(r for r in crawl.splitlines() if "distance" in r)
    climb = EvalResult("gait", "ContractileClimb-v0", [episode], task_metric=[0.3],
                       task_metric_name="height_climbed").table()
    assert [r.split()[0] for r in climb.splitlines()[1:]][-1] == "height_climbed"


def test_train_takes_a_bundled_config_by_name(tmp_path, monkeypatch):
    import contractile_gym.agents.train as train_module
    from contractile_gym.agents.agent_config import load_agent_config

    used = []

    def fake(cfg, out, progress=True):
        used.append(cfg)
        return _fake_train(fail=False)(cfg, out, progress)

    monkeypatch.setattr(train_module, "train", fake)
    monkeypatch.chdir(tmp_path)  # no configs/ folder here: the bundled one is found
    for name in ("ppo_crawl", "ppo_crawl.yaml"):
        out = tmp_path / name
        assert main(["train", name, "--timesteps", "4096", "--out", str(out)]) == 0
    expected = load_agent_config(ROOT / CRAWL_YAML).with_overrides(total_timesteps=4096)
    assert used == [expected, expected]


@pytest.mark.parametrize("arch, algo, fragment", [
    ("foo", "ppo", "net_arch must be a list of layer widths"),
    ([64, 0], "ppo", "net_arch must be a list of layer widths (integers >= 1)"),
    ([64, True], "ppo", "net_arch must be a list"),
    ({"pi": [64], "qf": [64]}, "ppo", "unknown key 'qf'"),
    ({"pi": [64], "vf": "x"}, "ppo", "policy_kwargs.net_arch.vf must be a list"),
    ({"pi": [64], "vf": [64]}, "sac", "unknown key 'vf'"),
])
def test_net_arch_is_checked_before_training(arch, algo, fragment):
    from contractile_gym.agents.agent_config import AgentConfigError, parse_agent_config

    with pytest.raises(AgentConfigError) as err:
        parse_agent_config({"env_id": "ContractileCrawl-v0", "algo": algo,
                            "policy_kwargs": {"net_arch": arch}})
    assert fragment in str(err.value)


@pytest.mark.parametrize("arch, algo", [([64, 64], "ppo"), ([], "ppo"),
                                        ({"pi": [32], "vf": [64, 64]}, "ppo"),
                                        ({"pi": [256], "qf": [256, 256]}, "sac")])
def test_net_arch_forms_sb3_takes_are_accepted(arch, algo):
    from contractile_gym.agents.agent_config import parse_agent_config

    cfg = parse_agent_config({"env_id": "ContractileCrawl-v0", "algo": algo,
                              "policy_kwargs": {"net_arch": arch}})
    assert cfg.policy_kwargs["net_arch"] == arch


def test_evaluate_reports_a_model_its_config_contradicts_as_a_usage_error(tmp_path, capsys):
    import yaml

    run = tmp_path / "run"
    shutil.copytree(ROOT / PRETRAINED, run)
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    cfg["policy_kwargs"]["net_arch"] = [32]  # the model records [64, 64]
    (run / "config.yaml").write_text(yaml.safe_dump(cfg))
    assert main(["evaluate", str(run), "--episodes", "1", "--max-steps", "2"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert err.startswith(f"contractile-gym evaluate: error: AGENT '{run}': ")
    assert "trained with policy_kwargs" in err


def test_agents_register_their_own_subcommands(capsys):
    from contractile_gym.agents import evaluate

    from contractile_gym.commands import installed_subcommands

    names = {add.__module__.rsplit(".", 1)[-1] for add in installed_subcommands()}
    assert names == {"train", "evaluate", "benchmark", "sweep", "quickstart"}
    assert set(_subparsers()) == names | {"simulate", "scenarios"}
    # a module's own entry runs as the command line does: the same checks and errors
    assert evaluate.main(["baseline:no-such-gait"]) == 2
    assert "unknown baseline 'baseline:no-such-gait'" in capsys.readouterr().err


def test_a_broken_subcommand_plugin_is_skipped_with_a_warning(monkeypatch):
    from importlib import metadata

    from contractile_gym import commands

    real = list(metadata.entry_points(group=commands.ENTRY_POINT_GROUP))
    bad = metadata.EntryPoint("bad", "no_such_module_here:add_subcommand",
                              commands.ENTRY_POINT_GROUP)
    monkeypatch.setattr(commands.metadata, "entry_points", lambda group: [*real, bad])
    with pytest.warns(RuntimeWarning, match="'bad'.*no_such_module_here"):
        parser = build_parser()
    (sub,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    assert "evaluate" in sub.choices and "bad" not in sub.choices


def test_an_install_without_the_agents_entry_points_says_to_reinstall(monkeypatch, capsys):
    from contractile_gym import commands

    monkeypatch.setattr(commands.metadata, "entry_points", lambda group: [])
    assert main(["evaluate", "baseline:fig9-tuned"]) == 2
    err = capsys.readouterr().err
    assert "contractile_gym.commands" in err and "reinstall" in err
    assert main(["scenarios"]) == 0  # the package's own subcommands still run
