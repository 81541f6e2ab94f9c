"""The newcomer's first command: train a crawler briefly, compare it with the tuned Fig. 9 gait.

    contractile-gym quickstart [--timesteps N] [--seed S] [--out runs/quickstart]

Trains SAC (configs/agents/sac_crawl.yaml) for a short budget, evaluates it and the Fig. 9
baseline with the same metrics, prints them side by side, and writes a video of the
trained crawler beside the baseline (left and right, their first episodes) and its learning
curve into the run folder.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from contractile_gym.agents.agent_config import load_agent_config
from contractile_gym.agents.curves import plot_learning_curve
from contractile_gym.agents.episodes import METRICS, evaluate_policy
from contractile_gym.agents.loading import load_agent, same_tolerance
from contractile_gym.agents.train import (
    add_run_folder_arguments,
    check_run_folder,
    run_folder,
    train,
)

from contractile_gym import resources
from contractile_gym.cli_args import (
    PROG,
    nonnegative_int,
    positive_int,
    progress_enabled,
)
from contractile_gym.commands import add_parser
from contractile_gym.threads import set_threads

CONFIG = "sac_crawl"  # configs/agents/sac_crawl.yaml, shipped with the package


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.quickstart",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=positive_int, default=None, metavar="N",
                        help="training budget (default: the config's, 20000: up to 9 minutes "
                        "on 2 cores)")
    parser.add_argument("--episodes", type=positive_int, default=3, metavar="N",
                        help="evaluation episodes of each agent")
    parser.add_argument("--seed", type=nonnegative_int, default=None, metavar="S",
                        help="training seed (default: the config's)")
    add_run_folder_arguments(parser, "runs/quickstart")
    return parser


def run(args: argparse.Namespace) -> int:
    cfg = load_agent_config(resources.agent_config(CONFIG))
    cfg = cfg.with_overrides(total_timesteps=args.timesteps, seed=args.seed)
    out = Path(args.out)
    check_run_folder("--out", out, args.overwrite)  # before anything is trained
    set_threads(args.threads)
    progress = progress_enabled(args.no_progress)
    learner = cfg.algo.upper()
    print(f"training {learner} on {cfg.env_id} ({cfg.env_kwargs['action_mode']} mode) for "
          f"{cfg.total_timesteps} timesteps ...")
    with run_folder(out):
        run_dir = train(cfg, out, progress=progress)
    video = run_dir / "crawler.mp4"
    films: list[list] = []  # the first episode of each, filmed
    results = []
    dt = None
    for spec in (str(run_dir), "baseline:fig9-tuned"):
        make_policy, env_id, env_kwargs, normalizer, label = load_agent(spec)
        env_kwargs = same_tolerance(env_kwargs, cfg.env_kwargs)  # both on the same physics
        films.append([])
        res = evaluate_policy(make_policy, env_id, env_kwargs, args.episodes,
                              normalizer=normalizer, label=label, frames=films[-1],
                              progress=progress)
        dt = dt or res.dt
        results.append(res)
    trained, base = (r.summary() for r in results)
    # the metrics first: a video or plot that fails afterwards cannot hide them
    print(f"\n{'metric':<18} {learner + ' (' + str(cfg.total_timesteps) + ' steps)':>22} "
          f"{'Fig. 9 baseline':>22}")
    for m in METRICS:
        print(f"{m:<18} {trained[m]['mean']:>14.4g} +- {trained[m]['std']:<6.2g}"
              f"{base[m]['mean']:>14.4g} +- {base[m]['std']:<6.2g}")
    sys.stdout.flush()
    from contractile_gym.rendering import side_by_side, write_video

    code = 0
    lines = []
    for name, write in ((f"video (left: {learner}, right: the Fig. 9 gait)",
                         lambda: write_video(side_by_side(*films), video, fps=1.0 / dt)),
                        ("learning curve", lambda: plot_learning_curve(
                            run_dir, run_dir / "learning_curve.png"))):
        try:
            lines.append(f"{name}: {write()}")
        except Exception as err:  # reported; the metrics are already out
            print(f"{PROG} quickstart: error: could not write the {name}: "
                  f"{type(err).__name__}: {err}", file=sys.stderr)
            code = 1
    print("\n" + "\n".join([*lines, f"run folder: {run_dir}"]))
    return code


HELP = "train a crawler briefly and compare it with the Fig. 9 gait"
DESCRIPTION = ("Train PPO for a short budget, evaluate it beside the paper's Fig. 9 gait, and "
               "write a video and the learning curve.")


def add_subcommand(subparsers: argparse._SubParsersAction) -> None:
    """Register ``contractile-gym quickstart``."""
    add_parser(subparsers, "quickstart", HELP, DESCRIPTION, build_parser, run)


def main(argv: list[str] | None = None) -> int:
    """``python -m contractile_gym.agents.quickstart ...``: ``contractile-gym quickstart``."""
    from contractile_gym.commands import run_subcommand

    return run_subcommand(add_subcommand, sys.argv[1:] if argv is None else argv)


if __name__ == "__main__":
    raise SystemExit(main())
