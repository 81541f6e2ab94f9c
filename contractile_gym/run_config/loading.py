"""A run config from a YAML file or a mapping: every section parsed, the whole checked,
the result a :class:`RunConfig`."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from contractile_gym import checks
from contractile_gym.checks import show
from contractile_gym.physics.model.params import BodyModel
from contractile_gym.run_config import sections
from contractile_gym.run_config.schema import (
    TOP_LEVEL_KEYS,
    ConfigError,
    DensityRamp,
    DriveTable,
    InitialConditions,
    PlotSettings,
    RunSettings,
)
from contractile_gym.yaml_reader import read_yaml

__all__ = ["RunConfig", "load_config"]


@dataclass(frozen=True, eq=False)
class RunConfig:
    """A validated run: the body model, its initial state and the run settings.

    ``data`` is the normalised config (every key present, coefficients in SI form);
    ``load_config(cfg.data)`` rebuilds the same run.
    """

    model: BodyModel
    initial: InitialConditions
    state0: np.ndarray
    density_ramp: DensityRamp | None
    run: RunSettings
    alpha_r: float  # repulsion coefficient used (given, or calibrated from d0)
    data: dict = field(repr=False)
    plots: PlotSettings = field(default_factory=PlotSettings)
    drive_table: DriveTable | None = None

    def with_run(self, **settings: Any) -> RunConfig:
        """A copy with some ``run`` keys replaced (``None`` values are ignored); the run
        section is checked again, the rest is kept as it was validated."""
        settings = {k: v for k, v in settings.items() if v is not None}
        if not settings:
            return self
        run_data, run = sections.parse_run({**self.data["run"], **settings})
        sections.check_ramp(self.density_ramp, self.model.material.density, run)
        return dataclasses.replace(self, run=run, data={**self.data, "run": run_data})


def load_config(source: Mapping | str | Path | RunConfig) -> RunConfig:
    """Validate a run config given as a dict, a YAML file path, or an existing RunConfig.

    Raises :class:`ConfigError` (a ``ValueError``) naming the key path of the first problem.
    """
    if isinstance(source, RunConfig):
        return source
    raw = read_yaml(source) if isinstance(source, (str, Path)) else source
    if not isinstance(raw, Mapping):
        raise ConfigError(f"a config must be a mapping with at least 'body', got {show(raw)}")
    top = checks.mapping(raw, "", TOP_LEVEL_KEYS)
    checks.fits_float(top, "")
    gravity = checks.vector(top.get("gravity", [0.0, -9.81]), "gravity", 2)
    body, shape, material = sections.parse_body(top.get("body"))
    contact_data, contact, alpha_r = sections.parse_contact(top.get("contact"), shape,
                                                            material.density, gravity)
    support_data, support = sections.parse_support(top.get("support"))
    drive_data, drive = sections.parse_drive(top.get("drive"))
    table_data, table = None, None
    if top.get("drive_table") is not None:
        if top.get("drive") is not None:
            raise ConfigError("drive and drive_table are two ways to give the drive: give one")
        table_data, table = sections.parse_drive_table(top["drive_table"])
        drive, drive_data = table.drives()[0], None
    try:
        model = BodyModel(shape=shape, material=material, contact=contact, support=support,
                          gravity=gravity, drive=drive)
    except ValueError as err:
        raise ConfigError(str(err)) from None
    initial_data, initial, state0 = sections.parse_initial(top.get("initial"), model)
    run_data, run = sections.parse_run(top.get("run"))
    ramp_data, ramp = sections.parse_density_ramp(top.get("density_ramp"), run.output_interval)
    plots_data, plots = sections.parse_plots(top.get("plots"))
    sections.check_ramp(ramp, material.density, run)
    data = {"body": body, "contact": contact_data, "support": support_data,
            "gravity": list(gravity), "drive": drive_data, "drive_table": table_data,
            "initial": initial_data, "density_ramp": ramp_data, "run": run_data,
            "plots": plots_data}
    return RunConfig(model=model, initial=initial, state0=state0, density_ramp=ramp, run=run,
                     alpha_r=alpha_r, data=data, plots=plots, drive_table=table)
