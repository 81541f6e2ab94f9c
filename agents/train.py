"""Train PPO (or SAC, TD3: the config's ``algo``) on a contractile_gym task from a YAML config.

    python -m contractile_gym.agents.train configs/agents/ppo_crawl.yaml [--timesteps N] [--seed S]
                                                          [--n-envs N] [--out DIR]

All bodies of the run step in one compiled call (the native vector env behind an SB3
VecEnv adapter).  The run folder (``runs/<algo>_<env>_<mode>_<YYYYmmdd-HHMMSS>`` unless
``--out``) receives config.yaml, progress.csv and TensorBoard events, monitor.csv,
checkpoints/, model.zip, vecnormalize.npz (the normalisation statistics as plain arrays,
what evaluation reads) and summary.json; vecnormalize.pkl is SB3's own pickle of them,
for SB3 tools only (a pickle runs code when loaded: never load one you did not make).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

import yaml
from contractile_gym.agents.agent_config import AgentConfig, check_env_kwargs, load_agent_config
from contractile_gym.agents.algos import build_model
from contractile_gym.agents.envs import make_vec_env
from contractile_gym.agents.normalization import NORMALIZATION_FILE, save_normalization

from contractile_gym.cli_args import (
    UsageError,
    check_writable,
    nonnegative_int,
    path_arg,
    positive_int,
    progress_enabled,
)
from contractile_gym.commands import add_parser
from contractile_gym.threads import add_threads_argument, set_threads

if TYPE_CHECKING:
    from stable_baselines3.common.callbacks import BaseCallback

# files that mark a folder as a run folder (what --overwrite may replace)
RUN_FILES = ("config.yaml", "model.zip", "summary.json", "progress.csv", "monitor.csv")


def default_run_dir(cfg: AgentConfig) -> Path:
    mode = cfg.env_kwargs.get("action_mode", "default")
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{cfg.algo}_{cfg.env_id.split('-')[0]}_{mode}_{stamp}"


def train(cfg: AgentConfig, out: str | Path | None = None, progress: bool = True,
          callbacks: Sequence[BaseCallback] = ()) -> Path:
    """Train, save and return the run folder.

    ``callbacks`` (SB3 callbacks) run beside the checkpoints, e.g. a sweep's reporter.
    """
    from stable_baselines3.common.callbacks import CheckpointCallback
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    run_dir = Path(out) if out is not None else default_run_dir(cfg)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(yaml.safe_dump(cfg.to_dict(), sort_keys=False))
    venv = VecMonitor(make_vec_env(cfg.env_id, cfg.n_envs, cfg.seed, cfg.env_kwargs),
                      filename=str(run_dir / "monitor.csv"))
    if cfg.normalize is not None:
        venv = VecNormalize(venv, **cfg.normalize)
    model = build_model(cfg, venv)
    model.set_logger(configure(str(run_dir), ["csv", "tensorboard"]))

    class Checkpoints(CheckpointCallback):
        """SB3's checkpoints, with the normalisation as .npz instead of a pickle."""

        def _on_step(self) -> bool:
            super()._on_step()
            normalizer = self.model.get_vec_normalize_env()
            if self.n_calls % self.save_freq == 0 and normalizer is not None:
                save_normalization(normalizer, self._checkpoint_path("vecnormalize_", "npz"))
            return True

    callbacks = list(callbacks)
    if cfg.checkpoint_every:
        callbacks.append(Checkpoints(
            save_freq=max(cfg.checkpoint_every // cfg.n_envs, 1),
            save_path=str(run_dir / "checkpoints"), name_prefix=cfg.algo,
            save_vecnormalize=False))
    start = time.perf_counter()
    model.learn(total_timesteps=cfg.total_timesteps, callback=callbacks, progress_bar=progress)
    wall = time.perf_counter() - start
    model.save(run_dir / "model.zip")
    if cfg.normalize is not None:
        save_normalization(venv, run_dir / NORMALIZATION_FILE)
        venv.save(str(run_dir / "vecnormalize.pkl"))  # for SB3 tools; never read here
    venv.close()
    summary = {"env_id": cfg.env_id, "timesteps": int(model.num_timesteps),
               "wall_time_s": wall, "timesteps_per_s": model.num_timesteps / wall,
               "seed": cfg.seed, "n_envs": cfg.n_envs, "algo": cfg.algo}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    return run_dir


def check_run_folder(option: str, path: Path, overwrite: bool) -> None:
    """A folder for a new run: absent or empty, or (with ``overwrite``) an earlier run."""
    if path.exists() and not path.is_dir():
        raise UsageError(f"{option} {str(path)!r} is a file, not a folder")
    if path.is_dir() and any(path.iterdir()):
        if not overwrite:
            raise UsageError(f"{option} {str(path)!r} is not empty; pass --overwrite to "
                             "replace the run in it, or choose another folder")
        if path.is_symlink() or not any((path / f).exists() for f in RUN_FILES):
            raise UsageError(f"{option} {str(path)!r} does not look like a run folder (none "
                             f"of {', '.join(RUN_FILES)}); --overwrite replaces only runs")
    # a trial write: a folder that cannot be created fails now, not once the run started
    check_writable(option, path / "config.yaml")


@contextmanager
def run_folder(path: Path) -> Iterator[Path]:
    """Yield ``path`` (checked by :func:`check_run_folder`) for a new run.

    A run that fails or is interrupted leaves nothing behind: what it created is removed
    and a run it was replacing (``--overwrite``) is put back.  The replaced run is deleted
    only once the new one is complete.
    """
    existed = path.is_dir()
    backup = None
    if existed and any(path.iterdir()):
        backup = path.with_name(f".{path.name}.replaced")
        if backup.exists():  # left by an earlier crash of this very step
            shutil.rmtree(backup)
        path.rename(backup)
        existed = False
    try:
        yield path
    except BaseException:
        if existed:  # an empty folder the user made: empty it again
            for child in path.iterdir():
                if child.is_dir() and not child.is_symlink():
                    shutil.rmtree(child)
                else:
                    child.unlink()
        else:
            shutil.rmtree(path, ignore_errors=True)
        if backup is not None:
            backup.rename(path)
        print(f"the run did not finish; removed what it had written to {path}"
              + (" (the earlier run there is kept)" if backup is not None else ""),
              file=sys.stderr)
        raise
    if backup is not None:
        shutil.rmtree(backup)


def add_run_folder_arguments(parser: argparse.ArgumentParser, default: str | None) -> None:
    """--out, --overwrite, --threads and --no-progress (shared with quickstart)."""
    parser.add_argument("--out", metavar="DIR", default=default, type=path_arg,
                        help="run folder; must be empty or new unless --overwrite"
                        + ("" if default else " (default: runs/<algo>_<env>_<mode>_<time>)"))
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the run in a non-empty --out folder (the old run is "
                        "deleted once the new one is complete)")
    add_threads_argument(parser)
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bar (there is none either when stderr is not a "
                        "terminal)")


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.train",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("config", metavar="CONFIG",
                        help="agent config YAML, or the name of a bundled one "
                        "(configs/agents/NAME.yaml, e.g. ppo_crawl)")
    parser.add_argument("--timesteps", type=positive_int, metavar="N",
                        help="training budget in timesteps (default: the config's "
                        "total_timesteps)")
    parser.add_argument("--seed", type=nonnegative_int,
                        help="random seed (default: the config's seed)")
    parser.add_argument("--n-envs", type=positive_int, metavar="N",
                        help="bodies simulated in parallel (default: the config's n_envs)")
    add_run_folder_arguments(parser, None)
    return parser


def _refuse_run_config(path: str) -> None:
    from contractile_gym.agents.sweep_config import wrong_config_message

    message = wrong_config_message(path, "agent")
    if message is not None:
        raise UsageError(message)


# configs/agents/*.yaml that are not agent configs
NOT_AGENT_CONFIGS = ("baselines",)  # the scripted gaits' parameters (evaluate baseline:NAME)


def bundled_config_names() -> list[str]:
    """The names of the agent configs shipped with the package (``train NAME``)."""
    from contractile_gym import resources

    return sorted(p.stem for p in resources.configs_dir("agents").glob("*.yaml")
                  if p.stem not in NOT_AGENT_CONFIGS)


def resolve_agent_config(spec: str) -> str:
    """The file of ``spec``: an existing path, or the name of a bundled agent config
    (``ppo_crawl`` or ``ppo_crawl.yaml``: ``configs/agents/ppo_crawl.yaml``), as
    ``simulate NAME`` finds a bundled scenario."""
    from contractile_gym import resources

    path = Path(spec)
    if path.exists() or path.parent != Path("."):
        return spec  # a path: load_agent_config reports a missing one
    name = path.name[:-5] if path.name.endswith(".yaml") else path.name
    if name in bundled_config_names():
        return str(resources.agent_config(name))
    raise UsageError(f"CONFIG {spec!r}: no such file, and not a bundled agent config (they "
                     f"are {', '.join(bundled_config_names())})")


def run(args: argparse.Namespace) -> int:
    # everything is checked before the run folder is created
    if Path(args.config).is_dir():
        raise UsageError(f"CONFIG {args.config!r} is a folder; pass an agent config file "
                         "(configs/agents/*.yaml)")
    config = resolve_agent_config(args.config)
    _refuse_run_config(config)
    cfg = load_agent_config(config).with_overrides(
        total_timesteps=args.timesteps, seed=args.seed, n_envs=args.n_envs)
    check_env_kwargs(cfg.env_id, cfg.env_kwargs, config)
    out = Path(args.out) if args.out is not None else default_run_dir(cfg)
    check_run_folder("--out", out, args.overwrite)
    set_threads(args.threads)
    with run_folder(out):
        run_dir = train(cfg, out, progress=progress_enabled(args.no_progress))
    summary = json.loads((run_dir / "summary.json").read_text())
    print(f"trained {summary['timesteps']} timesteps in {summary['wall_time_s']:.1f} s "
          f"({summary['timesteps_per_s']:.0f}/s); run saved to {run_dir}")
    return 0


HELP = "train PPO, SAC or TD3 from an agent config (configs/agents/*.yaml)"
DESCRIPTION = ("Train a controller (PPO, SAC or TD3) on the native vector environment; the run "
               "folder gets the model, normalisation statistics, logs and checkpoints.")


def add_subcommand(subparsers: argparse._SubParsersAction) -> None:
    """Register ``contractile-gym train``."""
    add_parser(subparsers, "train", HELP, DESCRIPTION, build_parser, run)


def main(argv: list[str] | None = None) -> int:
    """``python -m contractile_gym.agents.train ...``: ``contractile-gym train``."""
    from contractile_gym.commands import run_subcommand

    return run_subcommand(add_subcommand, sys.argv[1:] if argv is None else argv)


if __name__ == "__main__":
    raise SystemExit(main())
