"""Hyperparameter sweeps on Ray Tune.

    contractile-gym sweep configs/sweeps/ppo_crawl.yaml [--out DIR] [--address ADDR]
                                                        [--trials N] [--timesteps N]

Each trial trains with contractile-gym's own trainer (``agents/train.py``) from the
config's zoo entry with the trial's hyperparameters, reports the mean return of its
recent training episodes ``reports`` times (what ASHA stops trials on), then scores itself
on ``eval_episodes`` deterministic episodes (the evaluation return or the task metric).
Without ``--address`` Ray starts on this machine with one trial per ``cpus_per_trial``
cores; with it the trials run on a Ray cluster (``ray start --head`` on one machine,
``ray start --address HEAD:6379`` on the others).  OUT receives ``sweep.json`` (every
trial: its values, score, state), ``best_config.yaml`` (an agent config with the base's
full training budget: ``contractile-gym train OUT/best_config.yaml``) and
``best_zoo.yml`` (the same in rl-baselines3-zoo's format, keyed by env id), and Ray's
own trial folders under ``OUT/tune``.  Needs the ``sweep`` extra:
``pip install 'contractile-gym[sweep]'``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import yaml
from contractile_gym.agents.sweep_config import (
    LIMITS,
    SweepConfig,
    SweepConfigError,
    check_budget,
    load_sweep_config,
    wrong_config_message,
)

from contractile_gym.cli_args import UsageError, check_parent, path_arg, positive_int
from contractile_gym.commands import add_parser

INSTALL_HINT = "pip install 'contractile-gym[sweep]' (or: pip install 'ray[tune]' optuna)"
SCORE = "score"  # the metric every report carries


def require_ray(searcher: str) -> None:
    """A clear error when Ray Tune (or Optuna, for the optuna searcher) is missing."""
    try:
        import ray  # noqa: F401
        from ray import tune  # noqa: F401
    except ImportError as err:
        raise UsageError(f"the sweep needs Ray Tune, which is not installed ({err}); "
                         f"{INSTALL_HINT}") from None
    if searcher == "optuna":
        try:
            import optuna  # noqa: F401
        except ImportError:
            raise UsageError("searcher optuna needs Optuna, which is not installed; "
                             f"{INSTALL_HINT}, or set 'searcher: random'") from None


def search_space(cfg: SweepConfig) -> dict[str, Any]:
    """Tune's search space; a choice is drawn as an index (Optuna's categories must be
    scalars, the choices may be lists such as net_arch)."""
    from ray import tune

    space = {}
    for dim in cfg.space:
        if dim.kind == "choice":
            space[dim.key] = tune.choice(list(range(len(dim.args))))
        else:
            space[dim.key] = getattr(tune, dim.kind)(*dim.args)
    return space


def decode(cfg: SweepConfig, params: dict[str, Any]) -> dict[str, Any]:
    """A trial's drawn values as hyperparameter values (choice indices -> the choices)."""
    out = {}
    for dim in cfg.space:
        value = params[dim.key]
        out[dim.key] = dim.args[int(value)] if dim.kind == "choice" else value
    return out


def _report_callback(every: int, total: int):
    """An SB3 callback reporting the mean return of the last 100 training episodes at
    every multiple of ``every`` steps below ``total`` (the final report is the
    evaluation's)."""
    from ray import tune
    from stable_baselines3.common.callbacks import BaseCallback

    class Report(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next = every

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next and self.num_timesteps < total:
                self.next += every
                episodes = self.model.ep_info_buffer
                if episodes:  # nothing to report before an episode has finished
                    mean = float(sum(e["r"] for e in episodes) / len(episodes))
                    tune.report({SCORE: mean, "train_return": mean,
                                 "timesteps": self.num_timesteps, "evaluated": False})
            return True

    return Report()


def run_trial(params: dict[str, Any], cfg: SweepConfig) -> None:
    """One Tune trial (runs in a Ray worker): train, report, evaluate."""
    from contractile_gym.agents.benchmark import evaluate_agent
    from contractile_gym.agents.loading import load_agent
    from contractile_gym.agents.train import train
    from ray import tune

    from contractile_gym.threads import set_threads

    set_threads(cfg.cpus_per_trial)
    agent = cfg.trial_config(decode(cfg, params))
    run_dir = Path(tune.get_context().get_trial_dir()) / "run"
    every = max(cfg.timesteps // cfg.reports, 1)
    train(agent, run_dir, progress=False, callbacks=[_report_callback(every, cfg.timesteps)])
    make_policy, env_id, env_kwargs, normalizer, label = load_agent(str(run_dir))
    ev = evaluate_agent(make_policy, env_id, env_kwargs, cfg.eval_episodes, None, normalizer, label)
    score = ev["return_mean"] if cfg.metric == "return" else ev["metric_mean"]
    tune.report({SCORE: score, "eval_return": ev["return_mean"],
                 "task_metric": ev["metric_mean"], "timesteps": cfg.timesteps,
                 "evaluated": True})


def _mode(cfg: SweepConfig) -> str:
    if cfg.metric == "task_metric":
        from contractile_gym.envs.registry import get_task

        metric = get_task(cfg.env_id).metric
        return "max" if metric is None or metric.higher_is_better else "min"
    return "max"


def run_sweep(cfg: SweepConfig, out: Path, address: str | None = None,
              verbose: int = 1) -> dict[str, Any]:
    """Run the search; write sweep.json, best_config.yaml and best_zoo.yml into ``out``."""
    import ray
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler, FIFOScheduler

    from contractile_gym.threads import available_threads

    mode = _mode(cfg)
    out = out.resolve()  # Ray wants an absolute storage path
    if address is None:
        ray.init(num_cpus=available_threads(), include_dashboard=False,
                 configure_logging=verbose > 0, log_to_driver=verbose > 0)
    else:
        ray.init(address=address, log_to_driver=verbose > 0)
    try:
        if cfg.scheduler == "asha":
            scheduler = ASHAScheduler(time_attr="timesteps", metric=SCORE, mode=mode,
                                      max_t=cfg.timesteps,
                                      grace_period=max(cfg.timesteps // cfg.reports, 1),
                                      reduction_factor=2)
        else:
            scheduler = FIFOScheduler()
        if cfg.searcher == "optuna":
            from ray.tune.search.optuna import OptunaSearch

            searcher = OptunaSearch(metric=SCORE, mode=mode, seed=cfg.seed)
        else:
            from ray.tune.search import BasicVariantGenerator

            searcher = BasicVariantGenerator(random_state=cfg.seed)
        trainable = tune.with_resources(tune.with_parameters(run_trial, cfg=cfg),
                                        {"cpu": cfg.cpus_per_trial})
        start = time.perf_counter()
        tuner = tune.Tuner(
            trainable, param_space=search_space(cfg),
            tune_config=tune.TuneConfig(num_samples=cfg.trials, search_alg=searcher,
                                        scheduler=scheduler),
            run_config=tune.RunConfig(name="tune", storage_path=str(out), verbose=verbose))
        grid = tuner.fit()
        wall = time.perf_counter() - start
    finally:
        ray.shutdown()
    trials = []
    for result in grid:
        metrics = result.metrics or {}
        values = decode(cfg, {k: result.config[k] for k in (d.key for d in cfg.space)})
        trials.append({"values": values, "score": metrics.get(SCORE),
                       "evaluated": bool(metrics.get("evaluated")),
                       "timesteps": metrics.get("timesteps"),
                       "eval_return": metrics.get("eval_return"),
                       "task_metric": metrics.get("task_metric"),
                       "error": None if result.error is None else str(result.error)})
    return write_results(cfg, out, trials, mode, wall)


def write_results(cfg: SweepConfig, out: Path, trials: list[dict[str, Any]], mode: str,
                  wall: float) -> dict[str, Any]:
    """Write sweep.json and, when a trial finished, best_config.yaml and best_zoo.yml
    into ``out``; returns sweep.json's document.

    The best config is the best trial's values on the base config with its full
    training budget: a trial's ``timesteps`` only rank the values."""
    from contractile_gym.agents.zoo import zoo_from_config

    # only finished trials have an evaluation score; ASHA's stopped ones rank below them
    finished = [t for t in trials if t["evaluated"] and t["score"] is not None
                and math.isfinite(t["score"])]
    doc: dict[str, Any] = {"env_id": cfg.env_id, "algo": cfg.algo, "metric": cfg.metric,
                           "mode": mode, "trials": trials, "wall_time_s": wall, "best": None}
    out.mkdir(parents=True, exist_ok=True)
    if finished:
        best = (max if mode == "max" else min)(finished, key=lambda t: t["score"])
        doc["best"] = best
        agent = cfg.best_config(best["values"])
        header = (f"# best of {len(trials)} trials of a {cfg.algo} sweep on {cfg.env_id}: "
                  f"{cfg.metric} {best['score']:.4g} after {cfg.timesteps} steps per trial; "
                  f"total_timesteps is the base config's full budget\n")
        (out / "best_config.yaml").write_text(
            header + yaml.safe_dump(agent.to_dict(), sort_keys=False))
        (out / "best_zoo.yml").write_text(
            header + yaml.safe_dump({cfg.env_id: zoo_from_config(agent)}, sort_keys=False))
    (out / "sweep.json").write_text(json.dumps(doc, indent=2, default=str))
    return doc


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.sweep",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("config", metavar="CONFIG",
                        help="sweep config YAML (configs/sweeps/*.yaml)")
    parser.add_argument("--out", metavar="DIR", type=path_arg,
                        help="folder of the results (default: runs/sweep_<config name>)")
    parser.add_argument("--address", metavar="HOST:PORT",
                        help="a running Ray cluster's address (default: start Ray on this "
                        "machine); 'auto' finds one started with 'ray start' here")
    parser.add_argument("--trials", type=positive_int, metavar="N",
                        help="number of trials (default: the config's trials)")
    parser.add_argument("--timesteps", type=positive_int, metavar="N",
                        help="training budget per trial (default: the config's)")
    parser.add_argument("--quiet", action="store_true", help="no Ray progress tables")
    return parser


def _refuse_other_config(path: str) -> None:
    message = wrong_config_message(path, "sweep")
    if message is not None:
        raise UsageError(message)


def run(args: argparse.Namespace) -> int:
    # everything is checked before Ray starts
    if Path(args.config).is_dir():
        raise UsageError(f"CONFIG {args.config!r} is a folder; pass a sweep config file "
                         "(configs/sweeps/*.yaml)")
    _refuse_other_config(args.config)
    cfg = load_sweep_config(args.config)
    for option, value in (("trials", args.trials), ("timesteps", args.timesteps)):
        if value is not None and value > LIMITS[option][1]:
            raise UsageError(f"--{option} {value}: more than {LIMITS[option][1]:,}")
    cfg = replace(cfg, trials=args.trials or cfg.trials,
                  timesteps=args.timesteps or cfg.timesteps)
    try:
        check_budget(cfg)
    except SweepConfigError as err:
        raise UsageError(f"--trials/--timesteps: {err}") from None
    require_ray(cfg.searcher)
    out = Path(args.out) if args.out else Path("runs") / f"sweep_{Path(args.config).stem}"
    if (out / "sweep.json").exists():
        raise UsageError(f"--out {str(out)!r} holds a sweep already; pick another folder")
    check_parent("--out", out / "sweep.json")
    doc = run_sweep(cfg, out, args.address, verbose=0 if args.quiet else 1)
    best = doc["best"]
    if best is None:
        print(f"no trial finished; see {out / 'sweep.json'}", file=sys.stderr)
        return 1
    print(f"best of {len(doc['trials'])} trials: {cfg.metric} {best['score']:.4g} with "
          f"{best['values']}; written to {out / 'best_config.yaml'} and {out / 'best_zoo.yml'}")
    return 0


HELP = "search hyperparameters with Ray Tune (configs/sweeps/*.yaml)"
DESCRIPTION = ("A Ray Tune search (ASHA scheduler, Optuna or random searcher) of one "
               "algorithm's hyperparameters on one task, on this machine or a Ray cluster "
               "(--address); every trial trains with contractile-gym's trainer and is scored "
               "on evaluation episodes; the best config is written as an agent config and in "
               "rl-baselines3-zoo's format.  Needs the sweep extra.")


def add_subcommand(subparsers: argparse._SubParsersAction) -> None:
    """Register ``contractile-gym sweep``."""
    add_parser(subparsers, "sweep", HELP, DESCRIPTION, build_parser, run)


def main(argv: list[str] | None = None) -> int:
    """``python -m contractile_gym.agents.sweep ...``: ``contractile-gym sweep``."""
    from contractile_gym.commands import run_subcommand

    return run_subcommand(add_subcommand, sys.argv[1:] if argv is None else argv)


if __name__ == "__main__":
    raise SystemExit(main())
