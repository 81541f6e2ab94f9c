"""The paper's runs (Figs. 3-9) as ready scenario configs.

The configs live in ``configs/scenarios/`` of the repository (one YAML each, the only
copy), installed as package data (``contractile_gym.resources``).  Each
file's comments say which figure it reproduces and which values were chosen where the
paper is illegible.

>>> scenario_names()[:2]
['fig3_frictionless', 'fig3_friction']
>>> cfg = load_scenario("fig4_friction")            # a RunConfig
>>> resolve_config("fig4_friction")                  # the path of its YAML
"""

from __future__ import annotations

from pathlib import Path

from contractile_gym import resources
from contractile_gym.run_config import ConfigError, RunConfig, load_config
from contractile_gym.yaml_reader import read_yaml

__all__ = [
    "SCENARIOS",
    "load_scenario",
    "resolve_config",
    "scenario_dir",
    "scenario_names",
    "scenario_path",
    "scenario_title",
]

# The bundled scenarios, in the paper's order.
SCENARIOS = (
    "fig3_frictionless",
    "fig3_friction",
    "fig4_frictionless",
    "fig4_friction",
    "fig5_ceiling",
    "fig5_wall",
    "fig6_soft_low_viscosity",
    "fig6_soft_high_viscosity",
    "fig7_soft_rolling",
    "fig8_couple_jump",
    "fig9_crawl",
    "fig9_frictionless",
)


def scenario_dir() -> Path:
    """The folder holding the scenario YAML files (``configs/scenarios``, package data)."""
    return resources.configs_dir("scenarios")


def scenario_names() -> list[str]:
    """Names of the bundled scenarios, in the paper's order."""
    return list(SCENARIOS)


def scenario_path(name: str) -> Path:
    """The YAML file of a bundled scenario; :class:`ConfigError` for an unknown name."""
    if name not in SCENARIOS:
        raise ConfigError(f"unknown scenario {name!r} (scenarios: {', '.join(SCENARIOS)})")
    return resources.scenario_config(name)  # ResourceError if the installation lacks it


def load_scenario(name: str) -> RunConfig:
    """The validated run config of a bundled scenario."""
    return load_config(scenario_path(name))


def scenario_title(name: str) -> str:
    """The one-line description of a scenario (its ``plots.title``)."""
    raw = read_yaml(scenario_path(name))
    plots = raw.get("plots") if isinstance(raw, dict) else None
    title = plots.get("title", "") if isinstance(plots, dict) else ""
    return str(title or "")


def resolve_config(spec: str | Path) -> Path:
    """A config file path from a path or a scenario name.

    An existing file wins; otherwise a bundled scenario's name (with or without
    ``.yaml``) gives its file.  Anything else raises :class:`ConfigError`.
    """
    path = Path(spec)
    if path.is_file():
        return path
    name = path.name[:-5] if path.name.endswith(".yaml") else path.name
    if str(spec) in (name, f"{name}.yaml") and name in SCENARIOS:
        return scenario_path(name)
    raise ConfigError(f"cannot read config file {str(spec)!r}: no such file, and not a "
                      f"scenario name (see 'contractile-gym scenarios')")
