"""A run's observation normalisation (SB3's ``VecNormalize``) saved as plain arrays.

A VecNormalize pickle could run code when loaded; ``vecnormalize.npz`` holds the same
statistics and settings as arrays, read with ``allow_pickle=False``.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from stable_baselines3.common.vec_env import VecNormalize

# The normalisation statistics of a run, as plain arrays (a VecNormalize pickle could run
# code when loaded).
NORMALIZATION_FILE = "vecnormalize.npz"
_NORM_FLOATS = ("obs_count", "ret_mean", "ret_var", "ret_count", "clip_obs", "clip_reward",
                "epsilon", "gamma")
_NORM_KEYS = {"obs_mean", "obs_var", *_NORM_FLOATS, "norm_obs", "norm_reward"}
def save_normalization(normalizer: VecNormalize, path: str | Path) -> Path:
    """Write a VecNormalize's statistics and settings to ``path`` (.npz, no pickle)."""
    path = Path(path)
    obs, ret = normalizer.obs_rms, normalizer.ret_rms
    if isinstance(obs, dict):
        raise ValueError("dict observation spaces are not supported")
    with open(path, "wb") as f:  # a file object: np.savez would append .npz to a name
        np.savez(f, obs_mean=obs.mean, obs_var=obs.var, obs_count=obs.count,
                 ret_mean=ret.mean, ret_var=ret.var, ret_count=ret.count,
                 clip_obs=normalizer.clip_obs, clip_reward=normalizer.clip_reward,
                 epsilon=normalizer.epsilon, gamma=normalizer.gamma,
                 norm_obs=normalizer.norm_obs, norm_reward=normalizer.norm_reward)
    return path


def load_normalization(path: str | Path) -> VecNormalize:
    """A VecNormalize (without a venv, not training) from ``save_normalization``'s file.

    Read with ``allow_pickle=False``; a file with other entries, shapes or types is refused.
    """
    from gymnasium import spaces
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {k: f[k] for k in f.files}
    except (OSError, ValueError, zipfile.BadZipFile) as err:
        raise ValueError(f"{path}: not a normalisation file ({err})") from err
    if set(arrays) != _NORM_KEYS:
        raise ValueError(f"{path}: unexpected entries {sorted(set(arrays) ^ _NORM_KEYS)}")
    mean, var = arrays["obs_mean"], arrays["obs_var"]
    ok = (mean.dtype.kind == "f" and var.dtype == mean.dtype and mean.ndim == 1
          and var.shape == mean.shape and np.all(np.isfinite(mean)) and np.all(var >= 0)
          and all(arrays[k].shape == () and arrays[k].dtype.kind == "f"
                  and np.isfinite(arrays[k]) for k in _NORM_FLOATS)
          and all(arrays[k].shape == () and arrays[k].dtype.kind == "b"
                  for k in ("norm_obs", "norm_reward")))
    if not ok:
        raise ValueError(f"{path}: malformed normalisation statistics")
    obs_rms, ret_rms = RunningMeanStd(shape=mean.shape), RunningMeanStd(shape=())
    obs_rms.mean, obs_rms.var, obs_rms.count = mean, var, float(arrays["obs_count"])
    ret_rms.mean, ret_rms.var, ret_rms.count = (arrays["ret_mean"], arrays["ret_var"],
                                                float(arrays["ret_count"]))
    normalizer = VecNormalize.__new__(VecNormalize)
    # the state a VecNormalize pickle restores (set_venv() attaches an env if needed)
    normalizer.__setstate__({
        "observation_space": spaces.Box(-np.inf, np.inf, mean.shape, np.float32),
        "norm_obs": bool(arrays["norm_obs"]), "norm_obs_keys": None,
        "norm_reward": bool(arrays["norm_reward"]), "obs_rms": obs_rms, "ret_rms": ret_rms,
        "clip_obs": float(arrays["clip_obs"]), "clip_reward": float(arrays["clip_reward"]),
        "gamma": float(arrays["gamma"]), "epsilon": float(arrays["epsilon"]),
        "training": False, "old_reward": np.array([])})
    return normalizer
