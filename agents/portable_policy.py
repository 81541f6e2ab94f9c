"""A trained policy's deterministic action, computed the same way on every CPU.

torch picks its matrix kernels by CPU (AVX2, AVX-512, ...), and they sum in different
orders, so the same float32 network gives actions that differ in the last bits from one
CPU to another; an episode of a chaotic body amplifies that into another trajectory.  Here
the network's layers are evaluated in float64 with plain elementwise NumPy operations in a
fixed order (every one of them correctly rounded, whatever the SIMD width) and ``math.tanh``
(the C library's), so an evaluation gives the same bits on every x86-64 CPU.

Supported: SB3's ``MlpPolicy`` of PPO (``ActorCriticPolicy``), SAC and TD3 with ``Linear``,
``Tanh`` and ``ReLU`` layers on flat Box observations and Box actions; :func:`portable`
returns any other policy unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["PortablePolicy", "portable"]

Layer = Callable[[np.ndarray], np.ndarray]


def _affine(weight: np.ndarray, bias: np.ndarray) -> Layer:
    weight = np.asarray(weight, dtype=np.float64)
    bias = np.asarray(bias, dtype=np.float64).copy()

    def apply(x: np.ndarray) -> np.ndarray:
        # each product rounded once, then summed strictly left to right (accumulate has
        # no other order), unlike a BLAS matrix-vector product
        return np.add.accumulate(weight * x, axis=1)[:, -1] + bias

    return apply


def _tanh(x: np.ndarray) -> np.ndarray:
    return np.array([math.tanh(v) for v in x.tolist()])


def _relu(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 0.0)


def _layers(module: Any) -> list[Layer] | None:
    """The layers of a torch ``Sequential`` (or one layer), or None where one is unknown."""
    from torch import nn

    children = list(module) if isinstance(module, nn.Sequential) else [module]
    layers: list[Layer] = []
    for child in children:
        if isinstance(child, nn.Linear):
            weight = child.weight.detach().cpu().numpy()
            bias = (child.bias.detach().cpu().numpy() if child.bias is not None
                    else np.zeros(weight.shape[0]))
            layers.append(_affine(weight, bias))
        elif isinstance(child, nn.Tanh):
            layers.append(_tanh)
        elif isinstance(child, nn.ReLU):
            layers.append(_relu)
        elif isinstance(child, (nn.Flatten, nn.Identity)):
            continue
        else:
            return None
    return layers


def _network(policy: Any) -> tuple[list[Layer], bool] | None:
    """(layers, tanh-squashed) of the deterministic action of an SB3 policy, or None."""
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor

    if isinstance(policy, ActorCriticPolicy):
        if not (isinstance(policy.action_dist, DiagGaussianDistribution)
                and isinstance(policy.pi_features_extractor, FlattenExtractor)):
            return None
        parts = [_layers(policy.mlp_extractor.policy_net), _layers(policy.action_net)]
        squashed = False
    else:
        actor = getattr(policy, "actor", None)
        if actor is None or not isinstance(getattr(actor, "features_extractor", None),
                                           FlattenExtractor):
            return None
        if hasattr(actor, "latent_pi"):  # SAC: tanh of the Gaussian's mean
            if getattr(actor, "use_sde", False):
                return None
            parts = [_layers(actor.latent_pi), _layers(actor.mu), [_tanh]]
        else:  # TD3: mu ends in its own Tanh
            parts = [_layers(actor.mu)]
        squashed = True
    if any(p is None for p in parts):
        return None
    return [layer for part in parts for layer in part], squashed


class PortablePolicy:
    """``predict(obs, deterministic=True)`` of an SB3 policy, the same bits on every CPU."""

    def __init__(self, layers: list[Layer], squashed: bool, action_space: Any) -> None:
        self.layers = layers
        self.squashed = squashed
        self.low = np.asarray(action_space.low)
        self.high = np.asarray(action_space.high)
        self.shape = action_space.shape

    def action(self, obs: np.ndarray) -> np.ndarray:
        """The action of one flat observation (float32, as SB3's policies return it)."""
        x = np.asarray(obs, dtype=np.float32).astype(np.float64).ravel()  # as SB3 feeds torch
        for layer in self.layers:
            x = layer(x)
        a = x.astype(np.float32).reshape(self.shape)
        if self.squashed:  # SB3's unscale_action
            return self.low + (0.5 * (a + 1.0) * (self.high - self.low))
        return np.clip(a, self.low, self.high)

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: Any = None, deterministic: bool = True
                ) -> tuple[np.ndarray, Any]:
        if not deterministic:
            raise ValueError("a PortablePolicy computes deterministic actions only")
        obs = np.asarray(observation)
        if obs.ndim > len(self.low.shape):  # a batch of observations
            return np.stack([self.action(o) for o in obs]), state
        return self.action(obs), state


def portable(policy: Any) -> Any:
    """A :class:`PortablePolicy` of an SB3 policy where its layers are supported, else the
    policy itself (its own torch forward pass)."""
    from gymnasium import spaces

    if not (isinstance(getattr(policy, "action_space", None), spaces.Box)
            and isinstance(getattr(policy, "observation_space", None), spaces.Box)
            and len(policy.observation_space.shape) == 1):
        return policy
    network = _network(policy)
    if network is None:
        return policy
    return PortablePolicy(*network, policy.action_space)
