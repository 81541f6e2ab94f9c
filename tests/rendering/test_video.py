"""Gymnasium's RecordVideo wrapper on the environments (needs the ``video`` extra:
``pip install -e ".[video]"``, which installs moviepy; skipped without it)."""

from __future__ import annotations

import gymnasium as gym
import pytest

import contractile_gym  # noqa: F401  (registers the environments)


def test_record_video_writes_an_mp4(tmp_path):
    pytest.importorskip("moviepy", reason="the video extra (moviepy) is not installed")
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("ContractileCrawl-v0", render_mode="rgb_array",
                               max_episode_steps=20, width=160, height=120),
                      video_folder=str(tmp_path / "videos"), episode_trigger=lambda ep: True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    (video,) = (tmp_path / "videos").glob("*.mp4")
    assert video.stat().st_size > 1000
