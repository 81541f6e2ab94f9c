"""Hyperparameters in rl-baselines3-zoo's format (``configs/zoo/<algo>.yml``).

One file per algorithm, keyed by env id, as the zoo's own ``hyperparams/<algo>.yml``;
its ``default`` entry serves every task without an entry of its own (the zoo falls back
to it too), so a newly registered task trains with no edit here::

    ContractileCrawl-v0:
      n_timesteps: !!float 1e6
      policy: MlpPolicy
      n_envs: 16
      normalize: true                 # or a mapping of VecNormalize keywords
      env_kwargs: {action_mode: contraction}
      policy_kwargs: {net_arch: [64, 64]}
      n_steps: 256                    # ... the algorithm's keyword arguments

The same entries feed ``python -m rl_zoo3.train --conf-file configs/zoo/ppo.yml`` and our
own trainer (:func:`config_from_zoo`, used by the benchmark and the sweeps), which accepts
the plain-data subset of the format: mappings, not the Python strings
(``"dict(net_arch=[64])"``) the zoo evaluates, and constant learning rates.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from contractile_gym.agents.agent_config import (
    ALGOS,
    AgentConfig,
    AgentConfigError,
    parse_agent_config,
)

from contractile_gym import resources

# zoo keys that are not the algorithm's keyword arguments, and our names for them
_OWN_KEYS = {"n_timesteps": "total_timesteps", "n_envs": "n_envs", "policy": "policy",
             "policy_kwargs": "policy_kwargs", "env_kwargs": "env_kwargs"}
# zoo keys our trainer does not take (they name Python classes or callables)
_UNSUPPORTED = ("env_wrapper", "vec_env_wrapper", "callback", "frame_stack", "monitor_kwargs",
                "replay_buffer_class", "replay_buffer_kwargs")
DEFAULT_KEY = "default"


def zoo_file(algo: str) -> Path:
    """The bundled ``configs/zoo/<algo>.yml``."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r} (choose from {', '.join(ALGOS)})")
    return resources.configs_dir("zoo") / f"{algo}.yml"


def read_zoo(algo: str, env_id: str, path: str | Path | None = None) -> dict[str, Any]:
    """The entry of ``env_id`` (or the ``default`` one) in a zoo file (the bundled one of
    ``algo`` unless ``path``), read with the project's safe YAML loader."""
    from contractile_gym.checks import ParameterError
    from contractile_gym.yaml_reader import read_yaml

    path = Path(path) if path is not None else zoo_file(algo)
    try:
        data = read_yaml(path)
    except ParameterError as err:
        raise AgentConfigError(str(err)) from None
    if not isinstance(data, Mapping):
        raise AgentConfigError(f"{path}: a zoo file must map env ids to hyperparameters")
    entry = data.get(env_id, data.get(DEFAULT_KEY))
    if entry is None:
        raise AgentConfigError(f"{path}: no entry {env_id!r} and no {DEFAULT_KEY!r} entry")
    if not isinstance(entry, Mapping):
        key = env_id if env_id in data else DEFAULT_KEY
        raise AgentConfigError(f"{path}: entry {key!r} must be a mapping, got {entry!r}")
    return dict(entry)


def config_from_zoo(algo: str, env_id: str, entry: Mapping[str, Any], seed: int = 0,
                    source: str = "zoo entry") -> AgentConfig:
    """Our :class:`AgentConfig` of a zoo entry; errors name the key and ``source``."""
    data: dict[str, Any] = {"env_id": env_id, "algo": algo, "seed": seed, algo: {}}
    for key, value in entry.items():
        if key in _UNSUPPORTED:
            raise AgentConfigError(f"{source}: '{key}' is not supported by contractile-gym's "
                                   "trainer (use rl_zoo3.train for it)")
        if key == "normalize":
            continue
        if key in _OWN_KEYS:
            if key in ("policy_kwargs", "env_kwargs") and isinstance(value, str):
                raise AgentConfigError(f"{source}: {key} must be a YAML mapping, not the "
                                       f"Python string {value!r} (it is never evaluated)")
            if key == "n_timesteps" and isinstance(value, float) and value.is_integer():
                value = int(value)
            data[_OWN_KEYS[key]] = value
        else:
            data[algo][key] = value
    data["normalize"] = _normalize(entry.get("normalize", False), data[algo], source)
    try:
        return parse_agent_config(data)
    except AgentConfigError as err:
        raise AgentConfigError(f"{source}: {err}") from None


def _normalize(value: Any, hyperparams: Mapping[str, Any], source: str) -> Any:
    """The zoo's ``normalize`` (bool or mapping) as our ``normalize``; the zoo uses the
    algorithm's gamma for the reward normalisation, and so do we."""
    if value is False or value is None:
        return False
    if value is True:
        value = {"norm_obs": True, "norm_reward": True}
    elif isinstance(value, str):
        raise AgentConfigError(f"{source}: normalize must be true, false or a YAML mapping, "
                               f"not the Python string {value!r} (it is never evaluated)")
    if isinstance(value, Mapping) and "gamma" in hyperparams:
        value = {**value, "gamma": hyperparams["gamma"]}
    return value


def zoo_from_config(cfg: AgentConfig) -> dict[str, Any]:
    """The zoo entry of ``cfg`` (the inverse of :func:`config_from_zoo`)."""
    entry: dict[str, Any] = {"n_timesteps": cfg.total_timesteps, "policy": cfg.policy,
                             "n_envs": cfg.n_envs}
    if cfg.normalize is not None:
        entry["normalize"] = {k: v for k, v in cfg.normalize.items() if k != "gamma"}
    if cfg.env_kwargs:
        entry["env_kwargs"] = dict(cfg.env_kwargs)
    if cfg.policy_kwargs:
        entry["policy_kwargs"] = dict(cfg.policy_kwargs)
    entry.update(cfg.hyperparams)
    return entry


def load_zoo_config(algo: str, env_id: str, seed: int = 0,
                    path: str | Path | None = None) -> AgentConfig:
    """The AgentConfig of ``env_id``'s entry in the zoo file of ``algo``."""
    source = str(path if path is not None else zoo_file(algo))
    return config_from_zoo(algo, env_id, read_zoo(algo, env_id, path), seed,
                           source=f"{source} [{env_id}]")
