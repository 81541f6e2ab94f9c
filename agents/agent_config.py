"""Agent configs in the style of rl-baselines3-zoo's hyperparameter files.

```yaml
env_id: ContractileCrawl-v0
env_kwargs: {action_mode: contraction}
n_envs: 16
normalize: {norm_obs: true, norm_reward: true}   # VecNormalize kwargs, or false
policy: MlpPolicy
policy_kwargs: {net_arch: [64, 64]}
ppo: {n_steps: 256, batch_size: 512, learning_rate: 3.0e-4, ...}   # PPO kwargs
total_timesteps: 500000
seed: 0
checkpoint_every: 100000    # timesteps between checkpoints (0: none)
eval_episodes: 5            # episodes of the final evaluation
```

``algo`` (default ``ppo``) picks the algorithm: ``ppo``, ``sac`` or ``td3``, whose
keyword arguments are the section of the same name (``sac: {learning_starts: 1000,
...}``); a config holds only its own algorithm's section.  TD3 (and SAC) take Gaussian
exploration noise as the zoo writes it: ``noise_type: normal``, ``noise_std: 0.1``.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contractile_gym import checks
from contractile_gym.checks import ParameterError, show
from contractile_gym.yaml_reader import read_yaml

ALGOS = ("ppo", "sac", "td3")
KEYS = {
    "env_id", "env_kwargs", "n_envs", "normalize", "policy", "policy_kwargs", "algo",
    *ALGOS, "total_timesteps", "seed", "checkpoint_every", "eval_episodes",
}
# PPO values checked here, so that a bad one stops a run before its folder exists:
# key -> (kind, smallest value)
PPO_VALUES = {
    "learning_rate": ("number", 0.0), "gamma": ("number", 0.0), "gae_lambda": ("number", 0.0),
    "clip_range": ("number", 0.0), "clip_range_vf": ("number", 0.0), "ent_coef": ("number", 0.0),
    "vf_coef": ("number", 0.0), "max_grad_norm": ("number", 0.0), "target_kl": ("number", 0.0),
    "n_steps": ("integer", 1), "batch_size": ("integer", 1), "n_epochs": ("integer", 1),
    "sde_sample_freq": ("integer", -1), "normalize_advantage": ("bool", None),
    "use_sde": ("bool", None),
}
# the off-policy algorithms' values, checked the same way
_OFF_POLICY = {
    "learning_rate": ("number", 0.0), "buffer_size": ("integer", 1),
    "learning_starts": ("integer", 0), "batch_size": ("integer", 1), "tau": ("number", 0.0),
    "gamma": ("number", 0.0), "train_freq": ("integer", 1), "gradient_steps": ("integer", -1),
    "noise_type": ("choice", ("normal",)), "noise_std": ("number", 0.0),
}
ALGO_VALUES = {
    "ppo": PPO_VALUES,
    "sac": {**_OFF_POLICY, "ent_coef": ("ent_coef", None),
            "target_update_interval": ("integer", 1), "target_entropy": ("ent_coef", None),
            "use_sde": ("bool", None), "sde_sample_freq": ("integer", -1),
            "use_sde_at_warmup": ("bool", None)},
    "td3": {**_OFF_POLICY, "policy_delay": ("integer", 1),
            "target_policy_noise": ("number", 0.0), "target_noise_clip": ("number", 0.0)},
}
# top-level integers -> their smallest value
INTEGER_MINIMUM = {"n_envs": 1, "total_timesteps": 1, "eval_episodes": 1, "seed": 0,
                   "checkpoint_every": 0}
POLICIES = ("MlpPolicy",)
OPTIONAL_VALUES = ("clip_range_vf", "target_kl")  # hyperparameters that None switches off
# the networks a dict net_arch may size: PPO's policy and value function, the
# off-policy algorithms' actor and critics
NET_ARCH_KEYS = {"ppo": ("pi", "vf"), "sac": ("pi", "qf"), "td3": ("pi", "qf")}
NORMALIZE_KEYS = {"norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon"}


class AgentConfigError(ParameterError):
    """A broken agent config; the message names the key."""


@dataclass(frozen=True)
class AgentConfig:
    env_id: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    n_envs: int = 8
    normalize: dict[str, Any] | None = field(default_factory=lambda: {"norm_obs": True,
                                                                       "norm_reward": True})
    policy: str = "MlpPolicy"
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    ppo: dict[str, Any] = field(default_factory=dict)
    algo: str = "ppo"
    sac: dict[str, Any] = field(default_factory=dict)
    td3: dict[str, Any] = field(default_factory=dict)
    total_timesteps: int = 100_000
    seed: int = 0
    checkpoint_every: int = 0
    eval_episodes: int = 5

    @property
    def hyperparams(self) -> dict[str, Any]:
        """The keyword arguments of the config's algorithm (its section)."""
        return getattr(self, self.algo)

    def to_dict(self) -> dict[str, Any]:
        """The config as a mapping; the sections of the other algorithms are left out
        (``algo`` too when it is ``ppo``, so older configs read back unchanged)."""
        data = copy.deepcopy(self.__dict__)
        for name in ALGOS:
            if name != self.algo:
                data.pop(name)
        if self.algo == "ppo":
            data.pop("algo")
        return data

    def with_overrides(self, **overrides: Any) -> AgentConfig:
        """A copy with the given fields replaced (None values are ignored).

        A new ``n_envs`` keeps ``ppo.batch_size`` a divisor of the rollout size
        (``n_envs * n_steps``): the largest divisor not above the configured batch size.
        """
        data = self.to_dict()
        data.update({k: v for k, v in overrides.items() if v is not None})
        ppo = data.get("ppo", {})
        if "batch_size" in ppo and "n_steps" in ppo:
            ppo["batch_size"] = fit_ppo_batch(ppo["batch_size"], data["n_envs"] * ppo["n_steps"])
        return parse_agent_config(data)


def fit_ppo_batch(batch_size: int, rollout: int) -> int:
    """The largest divisor of ``rollout`` (n_envs * n_steps) not above ``batch_size``: PPO
    splits each rollout into whole minibatches."""
    size = max(min(batch_size, rollout), 1)
    while rollout % size:
        size -= 1
    return size



def _check_value(name: str, value: Any, kind: str, low: Any) -> None:
    """One hyperparameter of kind ``kind`` (see ``PPO_VALUES``); the error names it."""
    if value is None and name.split(".")[1] in OPTIONAL_VALUES:
        return
    if kind == "bool":
        checks.boolean(value, name)
    elif kind == "integer":
        checks.integer(value, name, ge=low)
    elif kind == "choice":
        checks.choice(value, name, low)
    elif kind == "number":
        checks.number(value, name, ge=low)
    elif not _is_ent_coef(value):  # ent_coef, target_entropy
        raise ParameterError(f"{name} must be a number, 'auto' or 'auto_<initial value>', got "
                             f"{show(value)}")


def _is_ent_coef(value: Any) -> bool:
    """A finite number, or "auto" / "auto_<initial value>" as SB3 reads them."""
    if isinstance(value, str):
        head, _, tail = value.partition("_")
        if head != "auto":
            return False
        if not tail:
            return True
        try:
            value = float(tail)
        except ValueError:
            return False
    try:
        checks.number(value, "ent_coef")
    except ParameterError:
        return False
    return True


def _check_net_arch(arch: Any, algo: str) -> None:
    """policy_kwargs.net_arch is a list of layer widths or a dict of them per network;
    checked here because torch refuses anything else only once the run has started."""
    keys = NET_ARCH_KEYS[algo]

    def widths(value: Any, name: str) -> None:
        if not isinstance(value, list) or not all(
                isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in value):
            raise ParameterError(f"{name} must be a list of layer widths (integers >= 1), "
                                 f"e.g. [64, 64], got {show(value)}")

    if isinstance(arch, Mapping):
        unknown = sorted(set(map(str, arch)) - set(keys))
        if unknown:
            raise ParameterError(f"policy_kwargs.net_arch: unknown key {unknown[0]!r} (a "
                                 f"{algo} net_arch mapping has {' and '.join(keys)})")
        for key, value in arch.items():
            widths(value, f"policy_kwargs.net_arch.{key}")
    elif isinstance(arch, list):
        widths(arch, "policy_kwargs.net_arch")
    else:
        raise ParameterError(f"policy_kwargs.net_arch must be a list of layer widths, e.g. "
                             f"[64, 64], or a mapping {{{keys[0]}: [...], {keys[1]}: [...]}}, "
                             f"got {show(arch)}")



def parse_agent_config(data: Mapping[str, Any]) -> AgentConfig:
    """Validate a config mapping; every error is an :class:`AgentConfigError` naming the
    offending key."""
    try:
        return _parse(data)
    except AgentConfigError:
        raise
    except ParameterError as err:  # a check of contractile_gym.checks
        raise AgentConfigError(str(err)) from None


def _parse(data: Mapping[str, Any]) -> AgentConfig:
    if not isinstance(data, Mapping):
        raise AgentConfigError(f"an agent config must be a mapping, got {type(data).__name__}")
    checks.mapping(data, "", sorted(KEYS))
    out: dict[str, Any] = {"env_id": checks.text(data.get("env_id"), "env_id")}
    defaults = AgentConfig(env_id="x")
    for key, minimum in INTEGER_MINIMUM.items():
        if key in data:
            out[key] = checks.integer(data[key], key, ge=minimum)
    algo = checks.choice(data.get("algo", "ppo"), "algo", ALGOS)
    out["algo"] = algo
    others = sorted((set(ALGOS) - {algo}) & set(data))
    if others:
        raise AgentConfigError(f"section '{others[0]}' does not belong to algo {algo!r} "
                               f"(the {algo} keyword arguments go under '{algo}')")
    for key, allowed in (("env_kwargs", None), ("policy_kwargs", None),
                         (algo, sorted(ALGO_VALUES[algo]))):
        if key in data:
            out[key] = checks.mapping(data[key], key, allowed)
    if "normalize" in data:
        v = data["normalize"]
        if v is False or v is None:
            out["normalize"] = None
        elif v is True:
            out["normalize"] = dict(defaults.normalize)
        else:
            out["normalize"] = checks.mapping(v, "normalize", sorted(NORMALIZE_KEYS))
    if "policy" in data:
        out["policy"] = checks.choice(data["policy"], "policy", POLICIES)
    for key, value in out.get(algo, {}).items():
        _check_value(f"{algo}.{key}", value, *ALGO_VALUES[algo][key])
    if "net_arch" in out.get("policy_kwargs", {}):
        _check_net_arch(out["policy_kwargs"]["net_arch"], algo)
    ppo = out.get("ppo", {})
    n_envs = out.get("n_envs", defaults.n_envs)
    # PPO needs two transitions per rollout (it would fail after the run folder exists)
    if "n_steps" in ppo and n_envs * ppo["n_steps"] < 2:
        raise AgentConfigError(f"n_envs * ppo.n_steps must be at least 2, got {n_envs} * "
                               f"{ppo['n_steps']}")
    if "batch_size" in ppo and "n_steps" in ppo and (n_envs * ppo["n_steps"]) % ppo[
            "batch_size"]:
        raise AgentConfigError("ppo.batch_size must divide n_envs * ppo.n_steps "
                               f"({n_envs} * {ppo['n_steps']})")
    return AgentConfig(**out)


def load_agent_config(source: str | Path | Mapping[str, Any]) -> AgentConfig:
    """An AgentConfig from a YAML file or a mapping."""
    if isinstance(source, Mapping):
        return parse_agent_config(source)
    try:
        data = read_yaml(Path(source))
    except ParameterError as err:
        raise AgentConfigError(str(err)) from err
    try:
        return parse_agent_config(data)
    except AgentConfigError as err:  # say which file holds the bad key
        raise AgentConfigError(f"{source}: {err}") from None


def check_env_kwargs(env_id: str, env_kwargs: Mapping[str, Any], source: str | Path) -> None:
    """Check ``env_id`` and ``env_kwargs`` against the environment's keywords and values
    without building it, so that a misspelt key stops a run before anything is created.

    Errors name the key and ``source`` (the config file).
    """
    import difflib
    import inspect
    from dataclasses import fields

    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    import contractile_gym  # noqa: F401  (registers the environments)
    from contractile_gym.envs import EnvConfig
    from contractile_gym.envs.registry import TASKS

    if env_id not in TASKS:
        raise AgentConfigError(f"{source}: env_id {env_id!r} is not a contractile_gym "
                               f"environment (choose from {', '.join(sorted(TASKS))})")
    task = TASKS[env_id]
    spec = gym.spec(env_id)
    constructors = [load_env_creator(spec.entry_point)]
    if spec.vector_entry_point:  # training steps the vector env: a key must suit both
        constructors.append(load_env_creator(spec.vector_entry_point))
    named = [{n for n, p in inspect.signature(c).parameters.items()
              if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)} for c in constructors]
    # render_mode, the task and the vector env's own arguments are set by the tools (the
    # task by env_id), not the config
    own = set.intersection(*named) - {"render_mode", "num_envs", "autoreset_mode", "task"}
    physics = ({f.name for f in fields(EnvConfig)} - {"task", "task_values"}) | set(task.keywords)
    allowed = own | physics | {"max_episode_steps"}
    for key in env_kwargs:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), sorted(allowed), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise AgentConfigError(f"{source}: unknown key 'env_kwargs.{key}' for {env_id}"
                                   f"{hint}; see docs/envs.md for the keywords")
    try:  # the values (EnvConfig checks each and names it); cheap, nothing is compiled
        EnvConfig.for_task(task, **{k: v for k, v in env_kwargs.items() if k in physics})
    except (TypeError, ValueError) as err:
        raise AgentConfigError(f"{source}: env_kwargs: {err}") from None
