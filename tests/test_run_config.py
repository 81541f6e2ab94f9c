"""Tests for contractile_gym.run_config, contractile_gym.simulate and the CLI's simulate command."""

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from contractile_gym.cli import main
from contractile_gym.physics.batch import IntegrationError
from contractile_gym.physics.model import layout
from contractile_gym.run_config import ConfigError, load_config
from contractile_gym.simulate import Trajectory, simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "configs" / "examples"
EXAMPLE_FILES = sorted(EXAMPLES.glob("*.yaml"))

TRAJECTORY_KEYS = {
    "t", "p0", "v0", "P", "Pdot", "G", "Q", "energy_kinetic", "energy_gravity",
    "energy_elastic", "energy_contact", "dissipated", "external_work", "power", "min_distance",
    "angle", "angular_velocity", "kappa", "chi", "steps_accepted", "steps_rejected",
    "wall_time", "config_json",
}

BASE = {
    "body": {"shape": "disk", "size": 1.0, "density": 1000.0},
    "contact": {"d0": 0.002, "nu_r": 8},
    "initial": {"clearance": 0.01},
    "run": {"t_end": 0.05, "output_interval": 0.01},
}


def with_(path: str, value, base: dict = BASE) -> dict:
    """A copy of ``base`` with the dotted key ``path`` set to ``value``."""
    cfg = copy.deepcopy(base)
    *parents, last = path.split(".")
    node = cfg
    for key in parents:
        node = node.setdefault(key, {})
    node[last] = value
    return cfg


# --------------------------------------------------------------------------- loading


def test_example_files_exist():
    names = {p.name for p in EXAMPLE_FILES}
    assert {"rigid_disk_drop.yaml", "soft_crawler.yaml"} <= names


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: p.stem)
def test_examples_load(path):
    cfg = load_config(path)
    assert cfg.state0.shape == (layout.NY,)
    assert cfg.alpha_r > 0
    # the normalised data is a valid config of the same run
    again = load_config(cfg.data)
    np.testing.assert_array_equal(again.state0, cfg.state0)
    for a, b in zip(again.model.pack(), cfg.model.pack(), strict=True):
        np.testing.assert_array_equal(a, b)


def test_rigid_disk_drop_values():
    cfg = load_config(EXAMPLES / "rigid_disk_drop.yaml")
    c = cfg.model.contact
    assert cfg.model.material.rigid and cfg.model.shape.kind == "disk"
    assert math.isclose(c.beta_d, 1e-5, rel_tol=1e-12)
    assert math.isclose(c.beta_f, 1.6e10 * 0.002**6, rel_tol=1e-12)  # 1.024e-6, "1e-6"
    # lowest point 0.15 m up, 5 m/s horizontally
    assert math.isclose(cfg.state0[layout.Q_Y], 0.65, rel_tol=1e-12)
    assert tuple(cfg.state0[[layout.V_X, layout.V_Y]]) == (5.0, 0.0)


def test_soft_crawler_values():
    cfg = load_config(EXAMPLES / "soft_crawler.yaml")
    d = cfg.model.drive
    assert d.kind == "rotating_contraction" and d.gamma0 == 1.2
    assert math.isclose(d.omega, 2 * math.pi / 1.15, rel_tol=1e-12)
    assert math.isclose(d.spin, 0.87 * math.pi / 1.15, rel_tol=1e-9)
    assert math.isclose(cfg.state0[layout.Q_Y], 0.5013, rel_tol=1e-12)


@pytest.mark.parametrize("nu_d, nu_f", [(2, 2), (4, 6), (3, 1)])
def test_coefficients_at_d0_are_converted(nu_d, nu_f):
    cfg = load_config(with_("contact", {"d0": 0.003, "nu_d": nu_d, "beta_d_at_d0": 6.25e5,
                                        "nu_f": nu_f, "beta_f_at_d0": 1.6e10}))
    assert math.isclose(cfg.model.contact.beta_d, 6.25e5 * 0.003**nu_d, rel_tol=1e-14)
    assert math.isclose(cfg.model.contact.beta_f, 1.6e10 * 0.003**nu_f, rel_tol=1e-14)


def test_adhesion_over_alpha_r_and_calibration():
    cfg = load_config(with_("contact", {"beta_r_over_alpha_r": 0.5, "beta_a_over_alpha_r": 2.0,
                                        "nu_a": 6}))
    d0, rho, g = 0.002, 1000.0, 9.81
    assert math.isclose(cfg.alpha_r, rho * g * d0**8, rel_tol=1e-3)  # sect. 6: about rho g L d0^nu
    assert cfg.model.contact.beta_r == 0.5 * cfg.alpha_r
    assert cfg.model.contact.beta_a == 2.0 * cfg.alpha_r
    given = load_config(with_("contact.alpha_r", 3.0e-19))
    assert given.alpha_r == 3.0e-19 and given.model.alpha_r == 3.0e-19


def test_period_and_normal_and_yaml_floats(tmp_path):
    text = """
body: {shape: square, size: 2, density: 1e3}
support: {point: [0, 1], normal: [0, 2]}
drive: {kind: couple, period: 0.4, qa_a: 950}
initial: {clearance: 2e-3}
"""
    (tmp_path / "c.yaml").write_text(text)
    cfg = load_config(tmp_path / "c.yaml")
    assert cfg.model.material.density == 1000.0  # "1e3" is a float, not a string
    assert cfg.model.support.normal == (0.0, 1.0)
    assert math.isclose(cfg.model.drive.omega, 2 * math.pi / 0.4)
    assert math.isclose(cfg.state0[layout.Q_Y], 1.0 + 1.0 + 0.002)


# --------------------------------------------------------------------------- refused configs

REFUSED = [
    # (config, text the message must contain)
    (with_("colour", "red"), "unknown key 'colour'"),
    (with_("contact.nu_x", 3), "unknown key 'contact.nu_x'"),
    (with_("initial.spin", 1.0), "unknown key 'initial.spin'"),
    (with_("body.density", "heavy"),
     "body.density must be a number in [0.001, 1e+06], got 'heavy'"),
    (with_("body.rigid", "yes"), "body.rigid"),
    (with_("gravity", [0, -9.81, 0]), "gravity"),
    (with_("support.point", "origin"), "support.point"),
    (with_("body.density", -1), "body.density must be >= 0.001, got -1"),
    (with_("body.density", 0), "body.density must be >= 0.001"),
    (with_("body.density", float("nan")), "body.density"),
    (with_("body.c1", 0), "body.c1"),
    (with_("body.mu", -1), "body.mu"),
    (with_("body.size", 0), "body.size"),
    (with_("body.shape", "cube"), "body.shape"),
    (with_("body.size", 1.0, {**BASE, "body": {"shape": "polygon",
                                               "vertices": [[0, 0], [1, 0], [0, 1]]}}),
     "body.size"),
    (with_("body.vertices", [[0, 0], [0, 1], [1, 0]], {**BASE, "body": {"shape": "polygon"}}),
     "body.vertices"),
    (with_("body.vertices", [[0, 0], [1, 0], [0, 1]]), "body.vertices"),
    (with_("contact.nu_r", 1), "contact.nu_r must be an integer in [2, 24], got 1"),
    (with_("contact.nu_r", 8.5), "contact.nu_r must be an integer in [2, 24], got 8.5"),
    (with_("contact.nu_r", True), "contact.nu_r"),
    (with_("contact.nu_r", 30), "contact.nu_r"),
    (with_("contact.nu_d", 0), "contact.nu_d"),
    (with_("contact.d0", 0), "contact.d0 must be > 0"),
    (with_("contact.d0", -0.002), "contact.d0"),
    (with_("contact.alpha_r", 0), "contact.alpha_r"),
    (with_("contact.beta_f", -1.0), "contact.beta_f"),
    (with_("contact", {"beta_d": 1.0, "beta_d_at_d0": 2.5e5}), "contact.beta_d"),
    (with_("contact", {"beta_f": 1.0, "beta_f_at_d0": 2.5e5}), "contact.beta_f"),
    (with_("contact", {"beta_r": 1.0, "beta_r_over_alpha_r": 1.0}), "contact.beta_r"),
    (with_("contact", {"beta_a": 1.0, "beta_a_over_alpha_r": 1.0}), "contact.beta_a"),
    (with_("contact", {"beta_a": 1.0, "nu_a": 8}), "contact.nu_a"),
    (with_("gravity", [0.0, 0.0]), "contact.alpha_r"),
    (with_("support.normal", [0.0, 0.0]), "support.normal"),
    (with_("drive", {"kind": "wiggle"}), "drive.kind"),
    (with_("drive", {"kind": "couple", "omega": 1.0, "period": 1.0}), "drive.period"),
    (with_("drive", {"kind": "couple", "gamma0": 1.2}), "drive.gamma0"),
    (with_("drive", {"kind": "rotating_contraction", "gamma0": 2.5}), "drive.gamma0"),
    (with_("drive", {"kind": "rotating_contraction", "period": 0}), "drive.period"),
    (with_("drive", {"kind": "contraction_rate", "g0": [2, 0, 0, 1]}), "drive.g0"),
    (with_("body.rigid", True, with_("drive", {"kind": "couple"})), "drive.kind"),
    (with_("initial", {"position": [0.0, 0.3]}), "initial: the body starts at or below"),
    (with_("initial", {"position": [0.0, -2.0]}), "initial: the body starts at or below"),
    (with_("initial.clearance", -0.001), "initial.clearance"),
    (with_("initial.chi", 0.0), "initial.chi"),
    (with_("initial.relaxed_shape", [1, 1, 0, 2]), "initial.relaxed_shape"),
    (with_("body.rigid", True, with_("initial.kappa", 0.1)), "initial.kappa"),
    (with_("drive", {"kind": "rotating_contraction"}, with_("initial.relaxed_shape",
                                                            [1, 0, 0, 1])),
     "initial.relaxed_shape"),
    (with_("run.t_end", 0), "run.t_end"),
    (with_("run.output_interval", -0.1), "run.output_interval"),
    (with_("run.tol", 1.5), "run.tol"),
    (with_("run.max_steps", 0), "run.max_steps"),
    (with_("density_ramp", {"start": 0.0}), "density_ramp.rate"),
    (with_("density_ramp", {"rate": 1.0, "interval": 0}), "density_ramp.interval"),
    (with_("density_ramp", {"rate": -1e5}), "density_ramp"),
    ({"contact": {"d0": 0.002}}, "body"),
    ([1, 2], "mapping"),
    (with_("contact", [1, 2]), "contact must be a mapping"),
]


@pytest.mark.parametrize("cfg, message", REFUSED, ids=[m for _, m in REFUSED])
def test_refused(cfg, message):
    with pytest.raises(ConfigError) as err:
        load_config(cfg)
    assert message in str(err.value)
    assert isinstance(err.value, ValueError)


def test_missing_file(tmp_path):
    path = tmp_path / "absent.yaml"
    with pytest.raises(ConfigError, match="absent.yaml"):
        load_config(path)
    with pytest.raises(ConfigError, match="absent.yaml"):
        load_config(str(path))


@pytest.mark.parametrize("text", ["body: [shape: disk\n", "body:\n  shape: disk\n size: 1\n",
                                  "body: {shape: disk}\nbody: {shape: square}\n"])
def test_unparseable_file(tmp_path, text):
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="broken.yaml"):
        load_config(path)


def test_empty_file(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("# nothing\n")
    with pytest.raises(ConfigError, match="body"):
        load_config(path)


# --------------------------------------------------------------------------- simulate


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: p.stem)
def test_simulate_round_trip(path, tmp_path):
    traj = simulate(path, t_end=0.05, tol=1e-6)  # tight, for the energy check below
    assert traj.status == "ok"
    np.testing.assert_allclose(traj.t, np.arange(len(traj.t)) * traj.t[1], atol=1e-15)
    assert traj.t[0] == 0.0 and traj.t[-1] == 0.05
    n = len(traj.t)
    assert traj.P.shape == traj.G.shape == traj.Q.shape == (n, 2, 2)
    assert traj.p0.shape == traj.v0.shape == (n, 2)
    assert traj.steps_accepted > 0 and traj.wall_time > 0
    assert traj.config["run"]["t_end"] == 0.05  # the override is recorded
    assert traj.relative_energy_residual < 1e-5

    out = tmp_path / "run.npz"
    traj.save_npz(out)
    with np.load(out) as data:
        assert TRAJECTORY_KEYS <= set(data.files)
    back = Trajectory.load_npz(out)
    for key in TRAJECTORY_KEYS - {"config_json"}:
        np.testing.assert_array_equal(getattr(back, key), getattr(traj, key), err_msg=key)
    assert back.config == traj.config and back.status == "ok"
    assert back.energy_scale == traj.energy_scale
    np.testing.assert_array_equal(back.energy_residual, traj.energy_residual)
    # the recorded config reproduces the run's start
    np.testing.assert_array_equal(load_config(back.config).state0, load_config(path).state0)


def test_last_interval_is_shortened():
    traj = simulate(with_("run", {"t_end": 0.025, "output_interval": 0.01}))
    np.testing.assert_allclose(traj.t, [0.0, 0.01, 0.02, 0.025], rtol=0, atol=1e-15)


def test_density_ramp_is_booked_as_work():
    cfg = with_("density_ramp", {"start": 0.01, "rate": 2.0e4, "interval": 0.005})
    traj = simulate(cfg, tol=1e-6)
    assert traj.external_work[-1] != 0.0  # a falling body gains K and loses U as rho grows
    assert traj.relative_energy_residual < 1e-6
    assert len(traj.t) == 6  # density steps do not add samples


def test_integration_failure():
    cfg = with_("run.max_steps", 3)
    with pytest.raises(IntegrationError, match=r"stopped at t = .*\(max_steps\)"):
        simulate(cfg)
    traj = simulate(cfg, raise_on_failure=False)
    assert "max_steps" in traj.status
    assert traj.steps_accepted == 3 and traj.t[-1] < 0.05


# --------------------------------------------------------------------------- CLI


def test_cli_simulate(tmp_path, capsys):
    out = tmp_path / "run.npz"
    cfg = str(EXAMPLES / "rigid_disk_drop.yaml")
    assert main(["simulate", cfg, "--t-end", "0.05", "--out", str(out)]) == 0
    assert out.exists()
    assert Trajectory.load_npz(out).t[-1] == 0.05
    printed = capsys.readouterr().out
    assert "0.05 s" in printed and "energy residual" in printed and "final position" in printed


def test_cli_bad_config(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("body: {shape: disk, density: -5}\n")
    code = main(["simulate", str(bad), "--t-end", "0.05", "--out", str(tmp_path / "r.npz")])
    assert code != 0
    err = capsys.readouterr().err
    assert "body.density" in err and "Traceback" not in err
    assert not (tmp_path / "r.npz").exists()


def test_cli_missing_file(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "none.yaml")]) != 0
    assert "none.yaml" in capsys.readouterr().err


def test_cli_bad_arguments(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "x.yaml", "--t-end", "-1"])
    assert exc.value.code != 0
    with pytest.raises(SystemExit):
        main([])


def test_cli_integration_failure(tmp_path, capsys):
    cfg = tmp_path / "short.yaml"
    cfg.write_text("body: {shape: disk}\ninitial: {clearance: 0.01}\nrun: {max_steps: 3}\n")
    assert main(["simulate", str(cfg), "--t-end", "0.05"]) == 1
    err = capsys.readouterr().err
    assert "max_steps" in err and "Traceback" not in err


# --- drive_table: a time table for any other drive ------------------------------------

_TABLE_BASE = {"body": {"shape": "disk", "density": 400, "c1": 6e4, "mu": 100, "mu_v": 1e3},
               "contact": {"nu_f": 6, "beta_f_at_d0": 1.6e10}, "initial": {"clearance": 0.0013},
               "run": {"t_end": 0.8, "output_interval": 0.01}}


def test_contraction_table_passes_through_its_shapes_continuously():
    table = {"mode": "contraction", "times": [0, 0.25, 0.5],
             "values": [[1.0, 0.0], [1.2, 0.3], [0.9, 1.0]]}
    tr = simulate({**_TABLE_BASE, "drive_table": table}, tol=1e-6)
    cfg = load_config({**_TABLE_BASE, "drive_table": table})
    for k, t in enumerate(table["times"]):
        i = int(np.argmin(abs(tr.t - t)))
        np.testing.assert_allclose(tr.G[i], cfg.drive_table.shape_at(k), atol=1e-12)
    assert np.abs(np.linalg.det(tr.G) - 1).max() < 1e-12
    assert np.abs(np.diff(tr.G, axis=0)).max() < 0.02  # no jump: |dG| per 0.01 s sample
    np.testing.assert_allclose(tr.G[-1], cfg.drive_table.shape_at(2), atol=1e-12)  # held
    assert tr.relative_energy_residual < 1e-5


def test_couple_table_holds_each_value():
    table = {"mode": "couple", "times": [0, 0.3], "values": [[-1.5e4, 0.0], [1e4, 3e3]]}
    tr = simulate({**_TABLE_BASE, "body": {**_TABLE_BASE["body"], "mu_v": 1e4},
                   "drive_table": table})
    np.testing.assert_array_equal(tr.Q[20], [[-1.5e4, 0.0], [0.0, 1.5e4]])
    np.testing.assert_array_equal(tr.Q[50], [[1e4, 3e3], [3e3, -1e4]])
    assert abs(tr.external_work).max() > 0


@pytest.mark.parametrize("table,match", [
    ({"mode": "walk", "times": [0], "values": [[1, 0]]}, "drive_table.mode"),
    ({"mode": "couple", "times": [0.1], "values": [[1, 0]]}, "start at 0"),
    ({"mode": "couple", "times": [0, 0], "values": [[1, 0], [2, 0]]}, "increase strictly"),
    ({"mode": "couple", "times": [0, 1], "values": [[1, 0]]}, "one entry per time"),
    ({"mode": "contraction", "times": [0], "values": [[-1, 0]]}, r"gamma must lie in \[0.01,"),
    ({"mode": "couple", "times": [0], "values": [[1, 0]], "every": 1}, "drive_table.every"),
])
def test_bad_drive_table_is_refused(table, match):
    with pytest.raises(ConfigError, match=match):
        load_config({**_TABLE_BASE, "drive_table": table})


def test_drive_and_drive_table_together_are_refused():
    with pytest.raises(ConfigError, match="give one"):
        load_config({**_TABLE_BASE, "drive": {"kind": "couple"},
                     "drive_table": {"mode": "couple", "times": [0], "values": [[1, 0]]}})


def test_a_table_step_too_short_for_its_change_of_shape_names_the_table():
    table = {"mode": "contraction", "times": [0.0, 0.5, 0.5 + 1e-12],
             "values": [[1.0, 0.0], [1.1, 0.0], [1.2, 0.0]]}
    with pytest.raises(ConfigError) as err:
        load_config({**_TABLE_BASE, "drive_table": table})
    message = str(err.value)
    assert message.startswith("drive_table: the step from times[1] = 0.5 s to times[2]")
    assert "too short" in message and "1e-12 s" in message and "drive.x11" not in message
    # a step that needs at most the drive's rate limit is accepted
    table["times"][2] = 0.5 + math.log(1.2 / 1.1) / 1.0e4 * 1.001
    load_config({**_TABLE_BASE, "drive_table": table})


# --------------------------------------------------------------------------- sweep results


def _sweep_config():
    from dataclasses import replace

    from contractile_gym.agents.sweep_config import load_sweep_config

    cfg = load_sweep_config(Path(__file__).resolve().parents[1] / "configs" / "sweeps"
                            / "ppo_crawl.yaml")
    return replace(cfg, timesteps=8000)  # a short trial budget


def test_sweep_best_config_has_the_full_budget_and_the_swept_gamma(tmp_path):
    import yaml
    from contractile_gym.agents.agent_config import load_agent_config
    from contractile_gym.agents.sweep import write_results

    cfg = _sweep_config()
    trials = [{"values": {"gamma": 0.985, "learning_rate": 1e-4}, "score": 2.0,
               "evaluated": True},
              {"values": {"gamma": 0.95, "learning_rate": 1e-3}, "score": 1.0,
               "evaluated": True},
              {"values": {"gamma": 0.999, "learning_rate": 1e-5}, "score": 9.0,
               "evaluated": False}]  # stopped by ASHA: not ranked
    doc = write_results(cfg, tmp_path, trials, "max", 1.0)
    assert doc["best"]["score"] == 2.0
    best = load_agent_config(tmp_path / "best_config.yaml")
    assert best.total_timesteps == 1_000_000  # configs/zoo/ppo.yml's, not the trial's 8000
    assert best.ppo["gamma"] == 0.985 and best.normalize["gamma"] == 0.985
    assert best.ppo["learning_rate"] == 1e-4
    zoo = yaml.safe_load((tmp_path / "best_zoo.yml").read_text())["ContractileCrawl-v0"]
    assert zoo["n_timesteps"] == 1_000_000 and zoo["gamma"] == 0.985
    # the trials themselves train on the trial budget, with the same reward gamma
    trial = cfg.trial_config({"gamma": 0.985})
    assert trial.total_timesteps == 8000 and trial.normalize["gamma"] == 0.985


def test_sweep_writes_no_best_config_when_no_trial_finished(tmp_path):
    from contractile_gym.agents.sweep import write_results

    doc = write_results(_sweep_config(), tmp_path, [{"values": {}, "score": None,
                                                     "evaluated": False}], "max", 1.0)
    assert doc["best"] is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.json"]
