"""Run one body from a config and record its trajectory.

>>> traj = simulate("configs/examples/rigid_disk_drop.yaml", t_end=0.5)
>>> traj.p0[-1], traj.energy_residual[-1] / traj.energy_scale
>>> traj.save_npz("run.npz"); Trajectory.load_npz("run.npz")
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from contractile_gym.physics.batch import (
    STATUS_MESSAGES,
    BodyBatch,
    IntegrationError,
    named_columns,
)
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.params import BodyModel
from contractile_gym.run_config import RunConfig, load_config

__all__ = ["Trajectory", "simulate"]

# the state columns with a name of their own (the observation columns are all named)
_STATE = {"angle": layout.Q_TH, "angular_velocity": layout.V_TH, "kappa": layout.Q_KA,
          "chi": layout.Q_CH}
_ROWS = ("t", "states", "observations", "parameters")
_SCALARS = {"steps_accepted": int, "steps_rejected": int, "wall_time": float, "status": str}


def _observed(name: str) -> property:
    return property(lambda self: named_columns(self.observations)[name],
                    doc=f"observation rows' {name!r} (layout.OBSERVATION_COLUMNS)")


def _state(col: int) -> property:
    return property(lambda self: self.states[:, col], doc=f"state column {col}")


@dataclass(eq=False)
class Trajectory:
    """Samples of one run (n of them, t = 0 included), SI units, per unit depth.

    It keeps what the core produced: the state rows, the observation rows
    (``BodyBatch.observe()``) and the float parameter rows of every sample (a density
    ramp changes the latter), with the layouts of :mod:`contractile_gym.physics.model.layout`;
    the named arrays (``p0``, ``P``, ``energy_kinetic``, ``contact_force``, ...) are views
    of those rows.  Energies are J/m; ``dissipated`` and ``external_work`` are integrals
    since t = 0 (the density ramp's energy jumps are booked as external work); ``power``
    is the actuator power vol Q . dG G^-1 (W/m).  Matrices are (n, 2, 2).
    """

    t: np.ndarray
    states: np.ndarray  # (n, layout.NY)
    observations: np.ndarray  # (n, layout.NO)
    parameters: np.ndarray  # (n, layout.NP)
    steps_accepted: int = 0
    steps_rejected: int = 0
    wall_time: float = 0.0
    config: dict = field(default_factory=dict)
    status: str = "ok"  # or why the run stopped early (raise_on_failure=False)
    model: BodyModel | None = field(default=None, repr=False)  # the body that ran

    p0 = property(lambda self: self.states[:, [layout.Q_X, layout.Q_Y]], doc="barycenter")
    v0 = property(lambda self: self.states[:, [layout.V_X, layout.V_Y]], doc="its velocity")
    # plus a view for every named observation column and state column (set below)

    @property
    def energy_total(self) -> np.ndarray:
        """K + U + Phi + W (kinetic, gravity, elastic, contact potential)."""
        return self.energy_kinetic + self.energy_gravity + self.energy_elastic + \
            self.energy_contact

    @property
    def energy_residual(self) -> np.ndarray:
        """Error of the balance  dE_total = external work - dissipation  since t = 0 (J/m)."""
        return (self.energy_total - self.energy_total[0]) \
            - (self.external_work - self.external_work[0]) \
            + (self.dissipated - self.dissipated[0])

    @property
    def energy_scale(self) -> float:
        """The largest term of the energy balance over the run (J/m).

        max over t of  max(K + |U - U0| + Phi + |W - W0|, |work - work0|, dissipated - d0).
        """
        stored = (self.energy_kinetic + np.abs(self.energy_gravity - self.energy_gravity[0])
                  + self.energy_elastic + np.abs(self.energy_contact - self.energy_contact[0]))
        work = np.abs(self.external_work - self.external_work[0])
        diss = self.dissipated - self.dissipated[0]
        return float(np.max(np.maximum(np.maximum(stored, work), diss)))

    @property
    def relative_energy_residual(self) -> float:
        """max |energy_residual| / energy_scale (the residual itself if the scale is 0)."""
        scale = self.energy_scale
        worst = float(np.max(np.abs(self.energy_residual)))
        return worst / scale if scale > 0 else worst

    def save_npz(self, path: str | Path) -> None:
        """Write the rows, every named array (for readers of the file) and the scalars
        (compressed); the config goes in as the JSON string ``config_json``."""
        arrays = {name: np.asarray(getattr(self, name)) for name in _ROWS}
        for name in ("p0", "v0", *layout.OBSERVATION_COLUMNS, *_STATE):
            arrays[name] = np.asarray(getattr(self, name))
        arrays.update({name: np.asarray(getattr(self, name)) for name in _SCALARS})
        np.savez_compressed(path, config_json=np.asarray(json.dumps(self.config)), **arrays)

    @classmethod
    def load_npz(cls, path: str | Path) -> Trajectory:
        """Read a file written by :meth:`save_npz` (the body is rebuilt from its config)."""
        with np.load(path, allow_pickle=False) as data:
            values = {name: data[name] for name in _ROWS}
            values.update({name: kind(data[name]) for name, kind in _SCALARS.items()})
            values["config"] = json.loads(str(data["config_json"]))
        model = load_config(values["config"]).model if values["config"] else None
        return cls(**values, model=model)


# the named views: P, Q, G, energy_kinetic, ..., contact_force, angle, kappa, ...
for _name in layout.OBSERVATION_COLUMNS:
    setattr(Trajectory, _name, _observed(_name))
for _name, _col in _STATE.items():
    setattr(Trajectory, _name, _state(_col))


def _sample_times(t_end: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, ..., t_end (the last interval shortened, never a sliver < 1e-9 dt)."""
    n = max(1, math.ceil(t_end / dt - 1e-9))
    return np.append(np.arange(n) * dt, t_end)


def _event_times(cfg: RunConfig, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times to stop at (samples, density steps, drive-table times; sorted) and which of
    them are samples."""
    ramp, t_end = cfg.density_ramp, samples[-1]
    steps = np.empty(0)
    if ramp is not None and ramp.start < t_end:
        k = np.arange(1, math.floor((t_end - ramp.start) / ramp.interval + 1e-9) + 1)
        steps = ramp.start + k * ramp.interval
    if cfg.drive_table is not None:
        knots = np.array(cfg.drive_table.times[1:])
        steps = np.concatenate([steps, knots[knots < t_end]])
    times = np.concatenate([samples, steps])
    is_sample = np.concatenate([np.ones(len(samples), bool), np.zeros(len(steps), bool)])
    order = np.argsort(times, kind="stable")
    times, is_sample = times[order], is_sample[order]
    # merge stops closer than a rounding error (a density step at a sample time)
    keep = np.ones(len(times), bool)
    close = np.diff(times) <= 1e-9 * max(t_end, 1.0)
    for i in np.flatnonzero(close):
        keep[i + 1] = False
        is_sample[i] |= is_sample[i + 1]
    return times[keep], is_sample[keep]


def simulate(config: dict | str | Path | RunConfig, t_end: float | None = None,
             tol: float | None = None, raise_on_failure: bool = True) -> Trajectory:
    """Simulate the run described by ``config`` (see docs/config.md).

    ``t_end`` and ``tol`` override ``run.t_end`` and ``run.tol``.  If the integrator fails,
    :class:`~contractile_gym.physics.batch.IntegrationError` is raised naming the time
    reached; with ``raise_on_failure=False`` the trajectory up to that time is returned
    instead, its last sample at the failure time and ``status`` saying why.
    """
    cfg = load_config(config).with_run(t_end=t_end, tol=tol)
    run = cfg.run
    batch = BodyBatch([cfg.model], cfg.state0[None], tol=run.tol, max_steps=run.max_steps)
    rho = rho0 = cfg.model.material.density
    # drive-table switches: (time, packed drive row), applied when the clock reaches them
    switches = ([] if cfg.drive_table is None else
                [(t, d.pack()) for t, d in zip(cfg.drive_table.times[1:],
                                               cfg.drive_table.drives()[1:], strict=True)])
    times, is_sample = _event_times(cfg, _sample_times(run.t_end, run.output_interval))
    ts, obs, states, prms = [], [], [], []

    def record() -> None:
        ts.append(float(batch.t[0]))
        obs.append(batch.observe()[0])
        states.append(batch.state[0].copy())
        prms.append(batch.prm[0].copy())

    record()
    status = "ok"
    start = time.perf_counter()
    for target, sample in zip(times[1:], is_sample[1:], strict=True):
        # run.max_steps budgets the whole run, not one interval
        batch.max_steps = max(run.max_steps - int(batch.counters[0, 0]), 0)
        code = int(batch.advance(target - batch.t[0], raise_on_failure=False)[0])
        if code != layout.STATUS_OK:
            status = (f"stopped at t = {batch.t[0]:.6g} s of {run.t_end:g} s: "
                      f"{STATUS_MESSAGES[code]}")
            if raise_on_failure:
                raise IntegrationError(f"simulation {status}")
            record()
            break
        batch.t[0] = target  # the kernel lands on target; remove any rounding drift
        while switches and switches[0][0] <= target + 1e-9 * max(run.t_end, 1.0):
            batch.drive[0] = switches.pop(0)[1]
        if cfg.density_ramp is not None:
            new = cfg.density_ramp.density(rho0, target)
            if new != rho:
                batch.set_density(0, new)
                rho = new
        if sample:
            record()
    wall = time.perf_counter() - start
    return Trajectory(
        t=np.array(ts),
        states=np.array(states),
        observations=np.array(obs),
        parameters=np.array(prms),
        steps_accepted=int(batch.counters[0, 0]),
        steps_rejected=int(batch.counters[0, 1]),
        wall_time=wall,
        config=cfg.data,
        status=status,
        model=cfg.model,
    )
