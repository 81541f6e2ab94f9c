"""The files the package ships beside its code: run configs and pretrained controllers.

The repository's ``configs/`` folder installs as the package ``contractile_gym.configs``
and ``agents/pretrained/`` as package data of ``contractile_gym.agents`` (see
``pyproject.toml``), so the same lookup works from a clone, an editable install and a
wheel.  A missing file is an error (:class:`ResourceError`), never a silent default.

>>> scenario_config("fig4_friction")          # .../contractile_gym/configs/scenarios/...
>>> agent_config("ppo_crawl")                 # .../configs/agents/ppo_crawl.yaml
>>> pretrained_dir("crawl_contraction")       # .../contractile_gym/agents/pretrained/...
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["ResourceError", "agent_config", "configs_dir", "pretrained_dir", "scenario_config"]

CONFIGS_PACKAGE = "contractile_gym.configs"
AGENTS_PACKAGE = "contractile_gym.agents"


class ResourceError(FileNotFoundError):
    """A file the package should ship is missing (a broken or partial installation)."""


def _package_dir(package: str) -> Path:
    try:
        root = resources.files(package)
    except ModuleNotFoundError as err:
        raise ResourceError(f"the package data {package!r} is not installed ({err}); "
                            f"reinstall contractile-gym") from None
    path = Path(str(root))
    if not path.is_dir():
        raise ResourceError(f"the package data {package!r} is not a folder on disk ({root})")
    return path


def _existing(path: Path, kind: str) -> Path:
    if not path.exists():
        raise ResourceError(f"{kind} {str(path)!r} is missing from the installation "
                            f"(it ships as package data; reinstall contractile-gym)")
    return path


def configs_dir(*parts: str) -> Path:
    """The installed ``configs/`` folder (or a sub-folder of it); it must exist."""
    return _existing(_package_dir(CONFIGS_PACKAGE).joinpath(*parts), "the config folder")


def scenario_config(name: str) -> Path:
    """The YAML file of a bundled scenario, ``configs/scenarios/NAME.yaml``."""
    return _existing(configs_dir("scenarios") / f"{name}.yaml", "the scenario config")


def agent_config(name: str) -> Path:
    """An agent config or the baselines' parameters, ``configs/agents/NAME.yaml``."""
    return _existing(configs_dir("agents") / f"{name}.yaml", "the agent config")


def pretrained_dir(name: str | None = None) -> Path:
    """The folder of the pretrained controllers, or of the one called ``name``."""
    path = _package_dir(AGENTS_PACKAGE) / "pretrained"
    return _existing(path / name if name else path, "the pretrained controller folder")
