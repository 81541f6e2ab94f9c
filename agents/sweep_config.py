"""Sweep configs (``configs/sweeps/*.yaml``): what a hyperparameter search varies and how
much it may spend, checked before anything starts.

```yaml
algo: ppo                      # ppo, sac or td3
env_id: ContractileCrawl-v0
base: null                     # zoo file of the starting hyperparameters
                               # (default: the bundled configs/zoo/<algo>.yml)
trials: 8                      # configurations tried (1..1000)
timesteps: 100000              # training budget per trial
eval_episodes: 5               # deterministic episodes that score a finished trial
metric: return                 # return (mean evaluation return) or task_metric
scheduler: asha                # asha (stops poor trials early) or fifo (runs all)
searcher: optuna               # optuna (TPE) or random
reports: 4                     # progress reports per trial (ASHA's rungs)
cpus_per_trial: 1
seed: 0
overrides: {n_envs: 8}         # top-level agent-config keys fixed for every trial
space:                         # one distribution per hyperparameter of the algo's section,
  learning_rate: {loguniform: [1.0e-5, 1.0e-3]}        # or policy_kwargs.<key>
  n_epochs: {choice: [5, 10, 20]}
  gamma: {uniform: [0.95, 0.999]}
  batch_size: {randint: [64, 1024]}                    # integers, high excluded
  policy_kwargs.net_arch: {choice: [[64, 64], [128, 128]]}
```
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contractile_gym.agents.agent_config import (
    ALGO_VALUES,
    ALGOS,
    AgentConfig,
    AgentConfigError,
    fit_ppo_batch,
    parse_agent_config,
)
from contractile_gym.agents.agent_config import KEYS as AGENT_KEYS
from contractile_gym.agents.loading import PLAIN_POLICY_KWARGS

from contractile_gym import checks
from contractile_gym.checks import ParameterError
from contractile_gym.yaml_reader import read_yaml

KEYS = {"algo", "env_id", "base", "trials", "timesteps", "eval_episodes", "metric",
        "scheduler", "searcher", "reports", "cpus_per_trial", "seed", "overrides", "space"}
REQUIRED = ("algo", "env_id", "trials", "timesteps", "space")
DISTRIBUTIONS = ("uniform", "loguniform", "randint", "choice")
# up-front bounds: a typo must not start a search of years
LIMITS = {"trials": (1, 1000), "timesteps": (1, 100_000_000), "eval_episodes": (1, 100),
          "reports": (1, 100), "cpus_per_trial": (1, 256), "seed": (0, 2**31 - 1)}
MAX_TOTAL_STEPS = 10_000_000_000  # trials x timesteps
OVERRIDE_KEYS = ("n_envs", "normalize", "env_kwargs", "policy_kwargs")


class SweepConfigError(ParameterError):
    """A broken sweep config; the message names the key."""


@dataclass(frozen=True)
class Dimension:
    """One searched hyperparameter: ``key`` (``name`` or ``policy_kwargs.name``) and its
    distribution (``kind`` in DISTRIBUTIONS, ``args``: [low, high] or the choices)."""

    key: str
    kind: str
    args: tuple[Any, ...]

    def extremes(self) -> list[Any]:
        """Values that bound what the search can draw (checked up front)."""
        if self.kind == "choice":
            return list(self.args)
        if self.kind == "randint":
            return [self.args[0], self.args[1] - 1]
        return list(self.args)


@dataclass(frozen=True)
class SweepConfig:
    algo: str
    env_id: str
    trials: int
    timesteps: int
    space: tuple[Dimension, ...]
    base: str | None = None
    eval_episodes: int = 5
    metric: str = "return"
    scheduler: str = "asha"
    searcher: str = "optuna"
    reports: int = 4
    cpus_per_trial: int = 1
    seed: int = 0
    overrides: dict[str, Any] = field(default_factory=dict)

    def base_config(self) -> AgentConfig:
        """The zoo entry the trials start from, with the overrides and the budget."""
        from contractile_gym.agents.zoo import load_zoo_config

        cfg = load_zoo_config(self.algo, self.env_id, self.seed, self.base)
        # with_overrides keeps PPO's batch size a divisor of a rollout of the new n_envs
        return cfg.with_overrides(**self.overrides, total_timesteps=self.timesteps)

    def trial_config(self, values: Mapping[str, Any]) -> AgentConfig:
        """The agent config of one trial: the base with ``values`` (key -> value) set.

        A PPO ``batch_size`` that does not divide the rollout becomes its largest divisor
        below it (as ``AgentConfig.with_overrides`` does).  A drawn ``gamma`` is the reward
        normalisation's gamma too, as in the zoo (``zoo._normalize``)."""
        return self._with_values(self.base_config(), values)

    def best_config(self, values: Mapping[str, Any]) -> AgentConfig:
        """The agent config to train the best trial's ``values`` for real: the trial's
        config with the base's full budget (``total_timesteps`` of the zoo entry), not the
        trial's ``timesteps``."""
        from contractile_gym.agents.zoo import load_zoo_config

        budget = load_zoo_config(self.algo, self.env_id, self.seed, self.base).total_timesteps
        return self._with_values(self.base_config().with_overrides(total_timesteps=budget),
                                 values)

    def _with_values(self, base: AgentConfig, values: Mapping[str, Any]) -> AgentConfig:
        data = base.to_dict()
        section = data.setdefault(self.algo, {})
        for key, value in values.items():
            if key.startswith("policy_kwargs."):
                data["policy_kwargs"] = {**data.get("policy_kwargs", {}),
                                         key.split(".", 1)[1]: value}
            else:
                section[key] = value
        if "gamma" in values and data.get("normalize") is not None:
            data["normalize"] = {**data["normalize"], "gamma": values["gamma"]}
        if self.algo == "ppo" and "batch_size" in section:
            section["batch_size"] = fit_ppo_batch(section["batch_size"],
                                                  data["n_envs"] * section.get("n_steps", 2048))
        return parse_agent_config(data)


def _int(data: Mapping, key: str, default: int) -> int:
    low, high = LIMITS[key]
    return checks.integer(data.get(key, default), key, ge=low, le=high)


def _choice(data: Mapping, key: str, allowed: tuple[str, ...], default: str) -> str:
    return checks.choice(data.get(key, default), key, allowed)


def _dimension(key: Any, spec: Any, algo: str) -> Dimension:
    name = f"space.{key}"
    if not isinstance(key, str):
        raise SweepConfigError(f"{name}: a key must be a hyperparameter name")
    if key.startswith("policy_kwargs."):
        if key.split(".", 1)[1] not in PLAIN_POLICY_KWARGS:
            raise SweepConfigError(f"{name}: policy_kwargs keys are "
                                   f"{', '.join(sorted(PLAIN_POLICY_KWARGS))}")
    elif key not in ALGO_VALUES[algo]:
        raise SweepConfigError(f"{name} is not a {algo} hyperparameter (allowed: "
                               f"{', '.join(sorted(ALGO_VALUES[algo]))}, "
                               "policy_kwargs.<key>)")
    if not isinstance(spec, Mapping) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
        raise SweepConfigError(f"{name} must be one distribution, e.g. {{loguniform: [1.0e-5, "
                               f"1.0e-3]}} (one of {', '.join(DISTRIBUTIONS)}), got {spec!r}")
    kind, args = next(iter(spec.items()))
    if not isinstance(args, list) or not args:
        raise SweepConfigError(f"{name}.{kind} must be a non-empty list, got {args!r}")
    if kind == "choice":
        return Dimension(key, kind, tuple(args))
    ok = len(args) == 2 and all(isinstance(a, (int, float)) and not isinstance(a, bool)
                                and math.isfinite(a) for a in args) and args[0] < args[1]
    if kind == "randint":
        ok = ok and all(isinstance(a, int) for a in args)
    if kind == "loguniform":
        ok = ok and args[0] > 0
    if not ok:
        want = {"uniform": "two numbers [low, high], low < high",
                "loguniform": "two numbers [low, high], 0 < low < high",
                "randint": "two integers [low, high], low < high (high excluded)"}[kind]
        raise SweepConfigError(f"{name}.{kind} must be {want}, got {args!r}")
    return Dimension(key, kind, tuple(args))


def parse_sweep_config(data: Any, source: str = "sweep config") -> SweepConfig:
    """Validate a sweep mapping; every error names the key (and ``source``)."""
    try:
        return _parse(data)
    except ParameterError as err:  # the sweep's own checks, the agent config's, checks.py's
        raise SweepConfigError(f"{source}: {err}") from None


def _parse(data: Any) -> SweepConfig:
    if not isinstance(data, Mapping):
        raise SweepConfigError(f"a sweep config must be a mapping, got {type(data).__name__}")
    checks.mapping(data, "", sorted(KEYS))
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise SweepConfigError(f"missing key '{missing[0]}'")
    algo = _choice(data, "algo", ALGOS, "ppo")
    env_id = checks.text(data["env_id"], "env_id")
    base = data.get("base")
    if base is not None and (not isinstance(base, str) or not Path(base).is_file()):
        raise SweepConfigError(f"base must be the path of a zoo-format YAML file, got {base!r}")
    space = data["space"]
    if not isinstance(space, Mapping) or not space:
        raise SweepConfigError("space must map at least one hyperparameter to a distribution")
    overrides = data.get("overrides") or {}
    if not isinstance(overrides, Mapping) or set(overrides) - set(OVERRIDE_KEYS):
        raise SweepConfigError(f"overrides must be a mapping of {', '.join(OVERRIDE_KEYS)}, "
                               f"got {overrides!r}")
    cfg = SweepConfig(
        algo=algo, env_id=env_id, base=base,
        trials=_int(data, "trials", 1), timesteps=_int(data, "timesteps", 1),
        eval_episodes=_int(data, "eval_episodes", 5),
        metric=_choice(data, "metric", ("return", "task_metric"), "return"),
        scheduler=_choice(data, "scheduler", ("asha", "fifo"), "asha"),
        searcher=_choice(data, "searcher", ("optuna", "random"), "optuna"),
        reports=_int(data, "reports", 4), cpus_per_trial=_int(data, "cpus_per_trial", 1),
        seed=_int(data, "seed", 0), overrides=dict(overrides),
        space=tuple(_dimension(k, v, algo) for k, v in space.items()))
    check_budget(cfg)
    if cfg.metric == "task_metric" and cfg.scheduler == "asha":
        # ASHA compares trials on their progress reports, which are training returns
        raise SweepConfigError("metric task_metric needs scheduler fifo (ASHA stops trials "
                               "on their training return, not on the task metric)")
    _check_space(cfg)
    return cfg


def check_budget(cfg: SweepConfig) -> None:
    """The whole search's budget (trials x timesteps) is bounded too."""
    if cfg.trials * cfg.timesteps > MAX_TOTAL_STEPS:
        raise SweepConfigError(f"trials x timesteps = {cfg.trials * cfg.timesteps:,} is more "
                               f"than {MAX_TOTAL_STEPS:,} env steps")


def _check_space(cfg: SweepConfig) -> None:
    """The env and its keywords exist, and every extreme value of every dimension makes a
    valid agent config."""
    from contractile_gym.agents.agent_config import check_env_kwargs

    base = cfg.base_config()
    check_env_kwargs(cfg.env_id, base.env_kwargs, "env_id")
    for dim in cfg.space:
        for value in dim.extremes():
            try:
                cfg.trial_config({dim.key: value})
            except AgentConfigError as err:
                raise SweepConfigError(f"space.{dim.key}: the value {value!r} it can draw "
                                       f"is invalid: {err}") from None


def config_kind(data: Any) -> str | None:
    """What a parsed YAML file looks like: ``"sweep"``, ``"agent"`` (for ``train``),
    ``"simulation"`` (for ``simulate``), or None; so that a config handed to the wrong
    command is named for what it is rather than by its first unknown key."""
    if not isinstance(data, Mapping):
        return None
    keys = set(data)
    sweep_only, agent_only = keys & (KEYS - AGENT_KEYS), keys & (AGENT_KEYS - KEYS)
    if "env_id" not in keys:
        return "simulation" if keys & {"body", "run"} else None
    if sweep_only and not agent_only:
        return "sweep"
    if agent_only and not sweep_only:
        return "agent"
    return None


# what each kind of config is for: (command, what it is, the kind the command wants)
_KINDS = {
    "agent": ("train", "looks like an agent config (it has no search space)",
              "an agent config (configs/agents/*.yaml)"),
    "sweep": ("sweep", "looks like a sweep config (it has a search space or trials)",
              "a sweep config (configs/sweeps/*.yaml)"),
    "simulation": ("simulate", "is a simulation config (it has no env_id)", ""),
}


def wrong_config_message(path: str, wanted: str) -> str | None:
    """What to tell a user who handed the config at ``path`` to the command that wants a
    ``wanted`` config ("agent" or "sweep"), when the file looks like another kind; None
    when it does not (the command's own loader then reports what is wrong)."""
    try:
        kind = config_kind(read_yaml(path))
    except ParameterError:
        return None
    if kind is None or kind == wanted:
        return None
    command, what, _ = _KINDS[kind]
    return (f"CONFIG {path!r} {what}; run it with 'contractile-gym {command} {path}', or "
            f"pass {_KINDS[wanted][2]}")


def load_sweep_config(path: str | Path) -> SweepConfig:
    """A SweepConfig from a YAML file (the project's safe, bounded loader)."""
    try:
        data = read_yaml(Path(path))
    except ParameterError as err:
        raise SweepConfigError(str(err)) from None
    return parse_sweep_config(data, str(path))
