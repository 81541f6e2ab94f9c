"""The newcomer's first command: train a crawler briefly, compare it with the paper's gait.

    contractile-gym quickstart [--timesteps 200000] [--out runs/quickstart]

Trains PPO (configs/agents/ppo_crawl.yaml) for a short budget, evaluates it and the Fig. 9
baseline with the same metrics, prints them side by side, and writes a video of the
trained crawler and its learning curve into the run folder.
"""

from __future__ import annotations

import argparse

from contractile_gym.agents.config import load_agent_config
from contractile_gym.agents.evaluate import (
    METRICS,
    evaluate_policy,
    load_agent,
    plot_learning_curve,
    same_tolerance,
)
from contractile_gym.agents.train import train

from contractile_gym import resources

CONFIG = "ppo_crawl"  # configs/agents/ppo_crawl.yaml, shipped with the package


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.quickstart",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=200_000,
                        help="training budget (default 200000: a few minutes on 2 cores)")
    parser.add_argument("--episodes", type=int, default=3, help="evaluation episodes")
    parser.add_argument("--out", default="runs/quickstart", help="run folder")
    return parser


def run(args: argparse.Namespace) -> int:
    cfg = load_agent_config(resources.agent_config(CONFIG))
    cfg = cfg.with_overrides(total_timesteps=args.timesteps)
    print(f"training PPO on {cfg.env_id} ({cfg.env_kwargs['action_mode']} mode) for "
          f"{cfg.total_timesteps} timesteps ...")
    run_dir = train(cfg, args.out)
    video = run_dir / "crawler.mp4"
    results = []
    for spec in (str(run_dir), "baseline:fig9"):
        make_policy, env_id, env_kwargs, normalizer, label = load_agent(spec)
        env_kwargs = same_tolerance(env_kwargs, cfg.env_kwargs)  # both on the same physics
        results.append(evaluate_policy(make_policy, env_id, env_kwargs, args.episodes,
                                       normalizer=normalizer, label=label,
                                       video=video if spec == str(run_dir) else None))
    curve = plot_learning_curve(run_dir, run_dir / "learning_curve.png")
    ppo, base = (r.summary() for r in results)
    print(f"\n{'metric':<18} {'PPO (' + str(cfg.total_timesteps) + ' steps)':>22} "
          f"{'Fig. 9 baseline':>22}")
    for m in METRICS:
        print(f"{m:<18} {ppo[m]['mean']:>14.4g} +- {ppo[m]['std']:<6.2g}"
              f"{base[m]['mean']:>14.4g} +- {base[m]['std']:<6.2g}")
    print(f"\nvideo: {video.with_suffix('.gif') if not video.exists() else video}\n"
          f"learning curve: {curve}\nrun folder: {run_dir}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(build_parser().parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
