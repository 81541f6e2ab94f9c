"""Train PPO on a contractile_gym task from a YAML config.

    python -m contractile_gym.agents.train configs/agents/ppo_crawl.yaml [--timesteps N] [--seed S]
                                                          [--n-envs N] [--out DIR]

All bodies of the run step in one compiled call (the native vector env behind an SB3
VecEnv adapter).  The run folder (``runs/ppo_<env>_<mode>_<YYYYmmdd-HHMMSS>`` unless
``--out``) receives config.yaml, progress.csv and TensorBoard events, monitor.csv,
checkpoints/, model.zip, vecnormalize.npz (the normalisation statistics as plain arrays,
what evaluation reads) and summary.json; vecnormalize.pkl is SB3's own pickle of them,
for SB3 tools only (a pickle runs code when loaded: never load one you did not make).
"""

from __future__ import annotations

import argparse
import json
import time
from datetime import datetime
from pathlib import Path

import yaml
from contractile_gym.agents.config import AgentConfig, load_agent_config
from contractile_gym.agents.envs import make_vec_env
from contractile_gym.agents.evaluate import NORMALIZATION_FILE, save_normalization


def default_run_dir(cfg: AgentConfig) -> Path:
    mode = cfg.env_kwargs.get("action_mode", "default")
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"ppo_{cfg.env_id.split('-')[0]}_{mode}_{stamp}"


def train(cfg: AgentConfig, out: str | Path | None = None, progress: bool = True) -> Path:
    """Train, save and return the run folder."""
    from stable_baselines3 import PPO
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
    model = PPO(cfg.policy, venv, seed=cfg.seed, policy_kwargs=cfg.policy_kwargs or None,
                device="cpu", verbose=0, **cfg.ppo)
    model.set_logger(configure(str(run_dir), ["csv", "tensorboard"]))

    class Checkpoints(CheckpointCallback):
        """SB3's checkpoints, with the normalisation as .npz instead of a pickle."""

        def _on_step(self) -> bool:
            super()._on_step()
            normalizer = self.model.get_vec_normalize_env()
            if self.n_calls % self.save_freq == 0 and normalizer is not None:
                save_normalization(normalizer, self._checkpoint_path("vecnormalize_", "npz"))
            return True

    callbacks = []
    if cfg.checkpoint_every:
        callbacks.append(Checkpoints(
            save_freq=max(cfg.checkpoint_every // cfg.n_envs, 1),
            save_path=str(run_dir / "checkpoints"), name_prefix="ppo",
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
               "seed": cfg.seed, "n_envs": cfg.n_envs}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    return run_dir


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.train",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("config", help="agent config YAML (configs/agents/*.yaml)")
    parser.add_argument("--timesteps", type=int, help="override total_timesteps")
    parser.add_argument("--seed", type=int, help="override seed")
    parser.add_argument("--n-envs", type=int, help="override n_envs")
    parser.add_argument("--out", help="run folder (default runs/ppo_<env>_<mode>_<time>)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def run(args: argparse.Namespace) -> int:
    cfg = load_agent_config(args.config).with_overrides(
        total_timesteps=args.timesteps, seed=args.seed, n_envs=args.n_envs)
    run_dir = train(cfg, args.out, progress=not args.no_progress)
    summary = json.loads((run_dir / "summary.json").read_text())
    print(f"trained {summary['timesteps']} timesteps in {summary['wall_time_s']:.1f} s "
          f"({summary['timesteps_per_s']:.0f}/s); run saved to {run_dir}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(build_parser().parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
