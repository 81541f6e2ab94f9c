"""The package's bundled files (configs, pretrained controllers) are found through
``contractile_gym.resources``, and a missing one is an error, never a silent default.
(``tests/test_install.py`` checks the same from a wheel installed in a fresh venv.)"""

from __future__ import annotations

from pathlib import Path

import pytest

from contractile_gym import resources
from contractile_gym.cli import main
from contractile_gym.scenarios import SCENARIOS, scenario_dir, scenario_path

ROOT = Path(__file__).resolve().parents[1]


def test_the_repository_configs_folder_is_the_installed_one():
    # one copy: the files the package reads are the repository's configs/ and
    # agents/pretrained/ (editable install), not a duplicate
    assert resources.configs_dir().resolve() == (ROOT / "configs").resolve()
    assert scenario_dir().resolve() == (ROOT / "configs" / "scenarios").resolve()
    assert resources.pretrained_dir().resolve() == (ROOT / "agents" / "pretrained").resolve()
    for name in SCENARIOS:
        assert scenario_path(name).read_bytes() == (ROOT / "configs" / "scenarios"
                                                    / f"{name}.yaml").read_bytes()
    for name in ("ppo_crawl", "ppo_jump", "ppo_crawl_couple",
                 "ppo_jump_contraction"):
        assert resources.agent_config(name).is_file()
    for name in ("crawl_contraction", "jump_contraction"):
        assert (resources.pretrained_dir(name) / "model.zip").is_file()


def test_a_missing_file_is_an_error():
    with pytest.raises(resources.ResourceError, match="nope.yaml"):
        resources.agent_config("nope")
    with pytest.raises(resources.ResourceError, match="no_such_controller"):
        resources.pretrained_dir("no_such_controller")


@pytest.fixture
def no_configs(monkeypatch):
    """An installation without its configs (as a wheel without package data would be)."""
    monkeypatch.setattr(resources, "CONFIGS_PACKAGE", "contractile_gym.no_configs_here")


def test_missing_configs_are_reported_not_replaced(no_configs, capsys):
    with pytest.raises(resources.ResourceError, match="reinstall"):
        scenario_path("fig4_friction")
    assert main(["scenarios"]) != 0
    assert "contractile_gym.no_configs_here" in capsys.readouterr().err
    assert main(["simulate", "fig4_friction", "--t-end", "0.01"]) != 0
    assert "reinstall" in capsys.readouterr().err
