"""What the task suite adds to a frame: the support at its incline, the target, the
adhesion level (as colours in an rgb_array frame)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401
from contractile_gym.envs.view import body_scene
from contractile_gym.rendering.renderer import ADHESION, TARGET


def _frame(env_id, action=None, **kw):
    env = gym.make(env_id, render_mode="rgb_array", **kw)
    env.reset(seed=0)
    if action is not None:
        env.step(np.asarray(action, np.float32))
    return env, env.render()


def _count(frame, colour, tol=30):
    return int((np.abs(frame.astype(int) - np.array(colour)).max(axis=-1) < tol).sum())


def test_the_scene_is_turned_to_the_incline():
    env, _ = _frame("ContractileClimb-v0")
    scene = body_scene(env.unwrapped.core, 0, None, "")
    np.testing.assert_allclose(scene.support_normal, [-1.0, 0.0], atol=1e-12)  # a wall
    assert scene.centre[0] < 0  # the body hangs on its left
    env, _ = _frame("ContractileCrawl-v0", incline=30.0)
    scene = body_scene(env.unwrapped.core, 0, None, "")
    np.testing.assert_allclose(scene.support_normal, [-0.5, math.sqrt(0.75)], atol=1e-12)


def test_the_target_flag_is_drawn():
    _, frame = _frame("ContractileReach-v0")
    assert _count(frame, TARGET) > 30
    _, frame = _frame("ContractileCrawl-v0")
    assert _count(frame, TARGET) == 0


def test_the_contact_region_is_tinted_by_the_adhesion_level():
    _, held = _frame("ContractileClimb-v0", [0, 0, 0, 1.0])  # level 1
    _, weak = _frame("ContractileClimb-v0", [0, 0, 0, -0.6])  # level 0.2
    assert _count(held, ADHESION) > 2 * max(_count(weak, ADHESION), 1)
