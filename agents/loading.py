"""Loading an agent: a training run, a model file or a task's scripted baseline, as a
policy factory with its environment, keywords and normalisation.

A run's files are read without unpickling: ``vecnormalize.npz``
(:mod:`~contractile_gym.agents.normalization`) and the model's JSON data and weights.
"""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from contractile_gym.agents import baselines
from contractile_gym.agents.normalization import NORMALIZATION_FILE, load_normalization
from contractile_gym.agents.portable_policy import portable

if TYPE_CHECKING:
    from contractile_gym.agents.agent_config import AgentConfig
    from stable_baselines3.common.policies import BasePolicy

# policy_kwargs that are plain data (the others name Python classes, which a config
# cannot hold safely)
PLAIN_POLICY_KWARGS = {"net_arch", "log_std_init", "ortho_init", "full_std", "use_expln",
                       "squash_output", "share_features_extractor", "normalize_images"}


def same_tolerance(env_kwargs: dict[str, Any], reference: dict[str, Any]) -> dict[str, Any]:
    """``env_kwargs`` with the integrator tolerance of ``reference`` (if it sets one), so
    that a baseline is measured on the same physics as the controller it is compared to."""
    if "tol" not in reference:
        return dict(env_kwargs)
    return {**env_kwargs, "tol": reference["tol"]}


def _model_policy_kwargs(data: dict[str, Any], model_path: Path) -> dict[str, Any] | None:
    """The plain policy_kwargs recorded in a model's ``data`` (None: not recorded)."""
    if "policy_kwargs" not in data:
        return None
    kwargs = data["policy_kwargs"]
    if not isinstance(kwargs, dict) or ":serialized:" in kwargs:
        raise ValueError(f"{model_path}: policy_kwargs is a pickled object, which is not "
                         "loaded (only plain JSON is read from a model)")
    # SB3 adds these itself (SAC records use_sde, which the model's data says anyway)
    kwargs = {k: v for k, v in kwargs.items() if k not in ("device", "use_sde")}
    arch = kwargs.get("net_arch")
    if isinstance(arch, list) and arch and isinstance(arch[0], dict):  # as SB3's load does
        kwargs["net_arch"] = arch[0]
    return kwargs


def load_policy_weights(model_path: str | Path, cfg: AgentConfig) -> dict[str, Any]:
    """The policy's state dict from an SB3 ``model.zip``, without unpickling anything.

    Only the archive's JSON ``data`` (its cloudpickled ``:serialized:`` entries are never
    decoded) and ``policy.pth`` (``torch.load(weights_only=True)``) are read; the rest of
    what SB3's ``PPO.load`` takes from the file comes from the run's config and the env.
    A model whose plain data contradicts the config is refused.
    """
    import torch

    model_path = Path(model_path)
    try:
        with zipfile.ZipFile(model_path) as archive:
            names = set(archive.namelist())
            if "policy.pth" not in names:
                raise ValueError(f"{model_path}: no policy.pth (not an SB3 model)")
            data = json.loads(archive.read("data")) if "data" in names else {}
            weights_bytes = archive.read("policy.pth")
    except zipfile.BadZipFile as err:
        raise ValueError(f"{model_path}: not a zip archive") from err
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"{model_path}: its data entry is not JSON ({err})") from err
    if not isinstance(data, dict):
        raise ValueError(f"{model_path}: its data entry is not a JSON object")
    recorded = _model_policy_kwargs(data, model_path)
    if recorded is not None and recorded != cfg.policy_kwargs:
        raise ValueError(f"{model_path}: trained with policy_kwargs {recorded}, but the run's "
                         f"config.yaml says {cfg.policy_kwargs}")
    if data.get("use_sde", False) is not False:
        raise ValueError(f"{model_path}: use_sde policies are not supported")
    try:
        weights = torch.load(io.BytesIO(weights_bytes), map_location="cpu", weights_only=True)
    except Exception as err:  # weights_only refuses anything but tensors and plain data
        raise ValueError(f"{model_path}: policy.pth is not a plain state dict ({err})") from err
    if not (isinstance(weights, dict) and all(isinstance(k, str) and torch.is_tensor(v)
                                              for k, v in weights.items())):
        raise ValueError(f"{model_path}: policy.pth is not a state dict of tensors")
    return weights


def build_policy(weights: dict[str, Any], cfg: AgentConfig, observation_space: Any,
                 action_space: Any, source: str | Path = "model") -> BasePolicy:
    """The config's SB3 policy (its ``algo``'s) for these spaces, with ``weights`` loaded
    (CPU, eval mode)."""
    from contractile_gym.agents.algos import algo_class
    from stable_baselines3.common.utils import FloatSchedule

    unknown = sorted(set(cfg.policy_kwargs) - PLAIN_POLICY_KWARGS)
    if unknown:
        raise ValueError(f"{source}: policy_kwargs.{unknown[0]} is not supported when loading "
                         f"(allowed: {', '.join(sorted(PLAIN_POLICY_KWARGS))})")
    policy_class = algo_class(cfg.algo).policy_aliases[cfg.policy]
    # the learning rate only sizes the optimiser
    lr = FloatSchedule(float(cfg.hyperparams.get("learning_rate", 3e-4)))
    sde = {} if cfg.algo == "td3" else {"use_sde": False}  # TD3's policy has no such switch
    policy = policy_class(observation_space, action_space, lr, **sde, **cfg.policy_kwargs)
    try:
        policy.load_state_dict(weights, strict=True)
    except RuntimeError as err:
        raise ValueError(f"{source}: its weights do not fit a {cfg.policy} with "
                         f"{cfg.policy_kwargs} for observations {observation_space.shape} "
                         f"and actions {action_space.shape}: {err}") from err
    policy.set_training_mode(False)
    return policy


def load_agent(spec: str, env_id: str | None = None
               ) -> tuple[Callable[[Any], Any], str, dict[str, Any], Any, str]:
    """(make_policy, env_id, env_kwargs, normalizer, label) of a run, model or baseline.

    A run's files are read without unpickling: ``vecnormalize.npz`` and the model's JSON
    data and weights (``load_normalization``, ``load_policy_weights``).  A run's policy acts
    through ``portable_policy.portable``: its actions have the same bits on every CPU.
    """
    if spec.startswith("baseline:"):
        name = spec.split(":", 1)[1]
        task, baseline = baselines.find_baseline(name)
        gait = baseline.make()
        env_kwargs = {**baseline.env_kwargs, "action_mode": gait.action_mode}
        return ((lambda e: baselines.OpenLoopPolicy(gait, e)), env_id or task.env_id,
                env_kwargs, None, spec)
    from contractile_gym.agents.agent_config import load_agent_config

    path = Path(spec)
    run_dir = path if path.is_dir() else run_folder_of_model(path)
    model_path = path / "model.zip" if path.is_dir() else path
    if not model_path.exists():
        raise FileNotFoundError(f"no model at {model_path}")
    cfg = load_agent_config(run_dir / "config.yaml")
    normalizer = None
    if (run_dir / NORMALIZATION_FILE).exists():
        normalizer = load_normalization(run_dir / NORMALIZATION_FILE)
        normalizer.training = False
        normalizer.norm_reward = False
    elif (run_dir / "vecnormalize.pkl").exists():
        raise ValueError(
            f"{run_dir / 'vecnormalize.pkl'} is a pickle, which can run code when loaded, so "
            f"it is not read. If you trust it, convert it once: python -m "
            f"contractile_gym.agents.pretrained_tools convert {run_dir}")
    elif cfg.normalize is not None and cfg.normalize.get("norm_obs", True):
        raise FileNotFoundError(f"no {NORMALIZATION_FILE} in {run_dir}, but its config.yaml "
                                "normalises observations")
    weights = load_policy_weights(model_path, cfg)
    # the same bits on every CPU where the network allows it (portable_policy.py)
    return ((lambda e: portable(build_policy(weights, cfg, e.observation_space,
                                             e.action_space, model_path))),
            env_id or cfg.env_id, cfg.env_kwargs, normalizer, str(run_dir))


def run_folder_of_model(model: Path) -> Path:
    """The run folder of a model file: its own folder, or for a checkpoint
    (``RUN/checkpoints/NAME.zip``, see ``agents/train.py``) the run folder above, which
    holds the config.yaml and vecnormalize.npz."""
    folder = model.parent
    if (folder.name == "checkpoints" and not (folder / "config.yaml").is_file()
            and (folder.parent / "config.yaml").is_file()):
        return folder.parent
    return folder
