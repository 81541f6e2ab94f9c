"""Run configurations: a YAML file (or a dict) checked and turned into physics objects.

The schema is documented in ``docs/config.md``.  :func:`load_config` refuses anything it
does not understand - unknown keys, wrong types, out-of-range values, two forms of one
coefficient - with a :class:`ConfigError` whose message names the full key path.

>>> cfg = load_config("configs/examples/rigid_disk_drop.yaml")
>>> cfg.model, cfg.state0, cfg.run.t_end      # BodyModel, initial state row, seconds

By job: ``schema.py`` (the sections, their keys and the objects they fill),
``sections.py`` (one parser per section), ``loading.py`` (a file or mapping to a
:class:`RunConfig`); the bounded YAML reader is :mod:`contractile_gym.yaml_reader`.
"""

from contractile_gym.run_config.loading import RunConfig, load_config
from contractile_gym.run_config.schema import (
    ConfigError,
    DensityRamp,
    DriveTable,
    InitialConditions,
    PlotSettings,
    RunSettings,
)
from contractile_gym.run_config.sections import parse_body, parse_contact

__all__ = [
    "ConfigError",
    "DensityRamp",
    "DriveTable",
    "InitialConditions",
    "PlotSettings",
    "RunConfig",
    "RunSettings",
    "load_config",
    "parse_body",
    "parse_contact",
]
