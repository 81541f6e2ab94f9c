"""The fixed-order forward pass: torch's actions to float32 rounding, its own bits fixed by
the order of its sums, and a fall-back to torch for what it does not cover."""

from __future__ import annotations

import math

import numpy as np
import pytest
from contractile_gym.agents.portable_policy import PortablePolicy, portable
from gymnasium import spaces
from torch import nn

OBS = spaces.Box(-np.inf, np.inf, shape=(7,), dtype=np.float32)
ACT = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)


def _lr(_progress: float) -> float:
    return 3e-4


def _policy(algo: str, **kw):
    if algo == "ppo":
        from stable_baselines3.common.policies import ActorCriticPolicy

        return ActorCriticPolicy(OBS, ACT, _lr, net_arch=[16, 16], **kw)
    if algo == "sac":
        from stable_baselines3.sac.policies import SACPolicy

        return SACPolicy(OBS, ACT, _lr, net_arch=[16, 16], **kw)
    from stable_baselines3.td3.policies import TD3Policy

    return TD3Policy(OBS, ACT, _lr, net_arch=[16, 16], **kw)


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
@pytest.mark.parametrize("activation", [nn.Tanh, nn.ReLU])
def test_actions_equal_torchs_to_float32_rounding(algo, activation):
    policy = _policy(algo, activation_fn=activation)
    fixed = portable(policy)
    assert isinstance(fixed, PortablePolicy)
    rng = np.random.default_rng(0)
    for _ in range(20):
        obs = rng.normal(scale=3.0, size=OBS.shape).astype(np.float32)
        want, _ = policy.predict(obs, deterministic=True)
        got, _ = fixed.predict(obs, deterministic=True)
        assert got.dtype == want.dtype and got.shape == want.shape == ACT.shape
        np.testing.assert_allclose(got, want, rtol=0, atol=2e-6)
        assert np.all(got >= ACT.low) and np.all(got <= ACT.high)
    batch = rng.normal(size=(4, *OBS.shape)).astype(np.float32)
    want, _ = policy.predict(batch, deterministic=True)
    np.testing.assert_allclose(fixed.predict(batch)[0], want, atol=2e-6)


def test_a_layer_sums_left_to_right_in_float64():
    """The bits are those of plain Python arithmetic in one fixed order, whatever the
    CPU's vector width: each product rounded, then summed from the first input on."""
    policy = _policy("ppo")
    fixed = portable(policy)
    rng = np.random.default_rng(1)
    obs = rng.normal(size=OBS.shape).astype(np.float32)
    x = [float(v) for v in obs]
    layers = [m for m in [*policy.mlp_extractor.policy_net, policy.action_net]]
    for layer in layers:
        if isinstance(layer, nn.Linear):
            w = layer.weight.detach().numpy().astype(float)
            b = layer.bias.detach().numpy().astype(float)
            out = []
            for row, bias in zip(w.tolist(), b.tolist(), strict=True):
                acc = 0.0
                for wij, xj in zip(row, x, strict=True):
                    acc += wij * xj
                out.append(acc + bias)
            x = out
        else:
            x = [math.tanh(v) for v in x]
    want = np.clip(np.array(x).astype(np.float32), ACT.low, ACT.high)
    np.testing.assert_array_equal(fixed.action(obs), want)


def test_what_it_does_not_cover_stays_torchs():
    elu = _policy("ppo", activation_fn=nn.ELU)
    assert portable(elu) is elu
    sde = _policy("ppo", use_sde=True)
    assert portable(sde) is sde
    image = spaces.Box(0, 255, shape=(3, 8, 8), dtype=np.uint8)
    from stable_baselines3.common.policies import ActorCriticPolicy

    cnn = ActorCriticPolicy(image, ACT, _lr)
    assert portable(cnn) is cnn


def test_only_deterministic_actions():
    with pytest.raises(ValueError, match="deterministic"):
        portable(_policy("ppo")).predict(np.zeros(7, dtype=np.float32), deterministic=False)
