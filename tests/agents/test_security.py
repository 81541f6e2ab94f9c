"""Loading a run folder runs none of its code.

A crafted folder holds a ``vecnormalize.pkl`` and a ``model.zip`` whose JSON data (or
weights) carry pickled payloads that would write a marker file.  Each payload is shown to
be live (unpickled on purpose it writes its marker), then loading the folder must either
ignore it or refuse with an error naming the file, and never write the marker.
"""

from __future__ import annotations

import base64
import io
import json
import pickle
import shutil
import zipfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from contractile_gym.agents.loading import load_agent
from contractile_gym.agents.normalization import (
    NORMALIZATION_FILE,
    load_normalization,
    save_normalization,
)
from contractile_gym.agents.pretrained_tools import PRETRAINED

SOURCE = PRETRAINED / "crawl_contraction"


class Payload:
    """Unpickling this writes ``marker`` (what an attacker's code would do)."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return exec, (f"open({self.marker!r}, 'w').write('code ran')",)


def _assert_live(payload: bytes, marker: Path, loads=pickle.loads) -> None:
    """The payload does run code when unpickled (so the tests below could fail)."""
    loads(payload)
    assert marker.read_text() == "code ran"
    marker.unlink()


def _rewrite_zip(path: Path, edit) -> None:
    """Rewrite ``path``'s entries through ``edit(name, bytes) -> bytes``."""
    with zipfile.ZipFile(path) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    with zipfile.ZipFile(path, "w") as z:
        for name, raw in entries.items():
            z.writestr(name, edit(name, raw))


@pytest.fixture
def run(tmp_path: Path) -> Path:
    """A copy of the pretrained crawler's run folder."""
    out = tmp_path / "run"
    shutil.copytree(SOURCE, out)
    return out


@pytest.fixture
def marker(tmp_path: Path) -> Path:
    return tmp_path / "marker"


def _spaces(run: Path) -> SimpleNamespace:
    """The spaces of the crawler (what evaluation passes from the env), as SB3 saved them."""
    from stable_baselines3 import PPO

    ref = PPO.load(SOURCE / "model.zip", device="cpu")  # our own file: unpickling is fine
    return SimpleNamespace(observation_space=ref.observation_space,
                           action_space=ref.action_space, reference=ref)


def test_malicious_vecnormalize_pickle_is_refused(run, marker):
    payload = pickle.dumps(Payload(marker))
    _assert_live(payload, marker)
    (run / NORMALIZATION_FILE).unlink()
    (run / "vecnormalize.pkl").write_bytes(payload)
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl is a pickle.*convert"):
        load_agent(str(run))
    assert not marker.exists()


def test_a_pickle_beside_the_arrays_is_ignored(run, marker):
    (run / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload(marker)))
    _, _, _, normalizer, _ = load_agent(str(run))
    assert normalizer.obs_rms.mean.shape == (16,) and not normalizer.training
    assert not marker.exists()


def test_serialized_entries_of_the_model_data_are_never_unpickled(run, marker):
    import cloudpickle
    from stable_baselines3.common.save_util import json_to_data

    payload = base64.b64encode(cloudpickle.dumps(Payload(marker))).decode()
    data = json.loads(zipfile.ZipFile(run / "model.zip").read("data"))
    serialized = [k for k, v in data.items() if isinstance(v, dict) and ":serialized:" in v]
    assert {"policy_class", "observation_space", "lr_schedule"} <= set(serialized)
    for key in serialized:
        data[key][":serialized:"] = payload
    crafted = json.dumps(data)
    _assert_live(crafted, marker, loads=json_to_data)  # what SB3's PPO.load would do
    _rewrite_zip(run / "model.zip", lambda n, raw: crafted.encode() if n == "data" else raw)

    make_policy, env_id, _, normalizer, _ = load_agent(str(run))
    spaces = _spaces(run)
    policy = make_policy(spaces)
    assert not marker.exists()
    # the weights are the controller's: the actions SB3's own loader gives (to float32
    # rounding: evaluation's forward pass is the fixed-order one, portable_policy.py)
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = normalizer.normalize_obs(rng.normal(size=16).astype(np.float32))
        got, _ = policy.predict(obs, deterministic=True)
        want, _ = spaces.reference.predict(obs, deterministic=True)
        np.testing.assert_allclose(got, want, rtol=0, atol=2e-6)
    assert env_id == "ContractileCrawl-v0"


def test_a_pickled_entry_that_loading_needs_is_refused(run, marker):
    import cloudpickle

    def edit(name: str, raw: bytes) -> bytes:
        if name != "data":
            return raw
        data = json.loads(raw)
        data["policy_kwargs"] = {":type:": "<class 'dict'>", ":serialized:": base64.b64encode(
            cloudpickle.dumps(Payload(marker))).decode()}
        return json.dumps(data).encode()

    _rewrite_zip(run / "model.zip", edit)
    with pytest.raises(ValueError, match=r"model\.zip: policy_kwargs is a pickled object"):
        load_agent(str(run))
    assert not marker.exists()


def test_pickled_code_in_the_weights_is_refused(run, marker):
    import torch

    buf = io.BytesIO()
    torch.save({"w": Payload(marker)}, buf)
    _assert_live(buf.getvalue(), marker,
                 loads=lambda b: torch.load(io.BytesIO(b), weights_only=False))
    _rewrite_zip(run / "model.zip",
                 lambda n, raw: buf.getvalue() if n == "policy.pth" else raw)
    with pytest.raises(ValueError, match=r"model\.zip: policy\.pth is not a plain state dict"):
        load_agent(str(run))
    assert not marker.exists()


def test_a_model_that_contradicts_its_config_is_refused(run):
    cfg = (run / "config.yaml").read_text().replace("  - 64\n  - 64\n", "  - 32\n  - 32\n")
    (run / "config.yaml").write_text(cfg)
    with pytest.raises(ValueError, match=r"model\.zip: trained with policy_kwargs"):
        load_agent(str(run))


def test_normalization_round_trip_matches_vecnormalize(tmp_path):
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: gym.make("Pendulum-v1")] * 2), gamma=0.95,
                        clip_obs=5.0)
    venv.reset()
    for _ in range(50):
        venv.step(np.array([venv.action_space.sample() for _ in range(2)]))
    got = load_normalization(save_normalization(venv, tmp_path / "norm.npz"))
    obs = np.random.default_rng(1).normal(scale=3.0, size=(7, 3)).astype(np.float32)
    np.testing.assert_array_equal(got.normalize_obs(obs), venv.normalize_obs(obs))
    assert (got.gamma, got.clip_obs, got.obs_rms.count) == (0.95, 5.0, venv.obs_rms.count)
    venv.close()


@pytest.mark.parametrize("change", ["extra", "object", "shape"])
def test_malformed_normalization_files_are_refused(tmp_path, change):
    with np.load(SOURCE / NORMALIZATION_FILE) as f:
        arrays = {k: f[k] for k in f.files}
    if change == "extra":
        arrays["note"] = np.array(1.0)
    elif change == "object":
        arrays["obs_mean"] = np.array([Payload(tmp_path / "m")], dtype=object)
    else:
        arrays["obs_var"] = arrays["obs_var"][:3]
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ValueError, match=r"bad\.npz"):
        load_normalization(tmp_path / "bad.npz")
    assert not (tmp_path / "m").exists()


def test_pretrained_packages_have_no_vecnormalize_pickle():
    for package in PRETRAINED.iterdir():
        if package.is_dir():
            assert not list(package.glob("*.pkl")), package
            assert (package / NORMALIZATION_FILE).exists(), package
