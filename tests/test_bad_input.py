"""Bad input is refused up front with a ValueError (or Gymnasium's ResetNeeded) whose
message names the culprit: run configs (dicts and YAML files), env keywords and misuse of
the env API.  Nothing runs in the compiled core and nothing is written before the error.

The table covers the inputs that once passed validation and failed later, or ran for
ever; the sweeps below feed every numeric key of the config schema and every numeric env
keyword an absurd value, so that a new parameter cannot skip validation.
The command line's own table of bad arguments is in test_cli.py.
"""

from __future__ import annotations

import copy
import math
import re
import time
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.checks import ParameterError
from contractile_gym.envs.env_config import EnvConfig
from contractile_gym.envs.registry import get_task
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout, limits
from contractile_gym.run_config import ConfigError, load_config
from contractile_gym.run_config.schema import DRIVE_KEYS, SECTION_KEYS
from contractile_gym.simulate import simulate
from contractile_gym.yaml_reader import read_yaml

CRAWL, JUMP = "ContractileCrawl-v0", "ContractileJump-v0"
BASE = {"body": {"shape": "disk"}, "initial": {"clearance": 0.01}, "run": {"t_end": 0.02}}


def cfg(**changes) -> dict:
    """BASE with ``section__key=value`` changes."""
    out = copy.deepcopy(BASE)
    for path, value in changes.items():
        section, key = path.split("__")
        out.setdefault(section, {})[key] = value
    return out


def _bomb(levels: int = 9) -> str:
    names = "abcdefghi"[:levels]
    lines = ["a: &a [x,x,x,x,x,x,x,x,x]"]
    for prev, name in zip(names, names[1:], strict=False):
        lines.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    lines.append(f"body: {{shape: disk, size: *{names[-1]}}}")
    return "\n".join(lines) + "\n"


FILES = {
    "bomb.yaml": _bomb(),
    "deep.yaml": "body: " + "[" * 5000 + "]" * 5000 + "\n",
    "deep_map.yaml": "".join(" " * i + f"k{i}:\n" for i in range(40)) + " " * 40 + "x: 1\n",
    "loop.yaml": "body: &b {shape: disk, size: [*b]}\n",
    "binary.yaml": bytes(range(256)) * 8,
    "huge_int.yaml": f"body: {{shape: disk, density: 1{'0' * 400}}}\n",
    "huger_int.yaml": f"body: {{shape: disk, density: 1{'0' * 5000}}}\n",
    "huge.yaml": "# padding\n" * 110_000 + "body: {shape: disk}\n",
    "close.yaml": "body: {shape: disk}\ninitial: {clearance: 1.0e-5}\n",
}


def _vec(n: int = 2):
    return gym.make_vec(CRAWL, num_envs=n, vectorization_mode="vector_entry_point")


def _reset(env, seed: int = 0):
    env.reset(seed=seed)
    return env


# (id, call(tmp_path), exception type, fragment of the message)
ROWS = [
    # --- run configs: passed validation, then failed at t = 0 naming nothing
    ("clearance 1e-5", lambda p: simulate(cfg(initial__clearance=1e-5)), ParameterError,
     "deep inside the contact layer (contact.d0 = 0.002 m)"),
    ("clearance 1e-5 bound", lambda p: simulate(cfg(initial__clearance=1e-5)), ParameterError,
     "start it with initial.clearance >= 0.000"),
    ("square clearance 1e-6", lambda p: simulate(cfg(body__shape="square",
                                                     initial__clearance=1e-6)),
     ParameterError, "initial: the body starts with its nearest point 1e-06 m"),
    ("position inside the layer", lambda p: simulate(
        {"body": {"shape": "disk"}, "initial": {"position": [0.0, 0.5 + 1e-5]}}),
     ParameterError, "deep inside the contact layer"),
    ("density 1e300", lambda p: simulate(cfg(body__density=1e300)), ParameterError,
     "body.density must be <= 1e+06, got 1e+300"),
    ("density 1e-300", lambda p: simulate(cfg(body__density=1e-300)), ParameterError,
     "body.density must be >= 0.001"),
    ("tol 1e-300", lambda p: simulate(cfg(run__tol=1e-300)), ParameterError,
     "run.tol must be >= 1e-12, got 1e-300"),
    ("tol 0.5", lambda p: simulate(cfg(run__tol=0.5)), ParameterError, "run.tol must be <= 0.1"),
    ("tol override", lambda p: simulate(BASE, tol=1e-300), ParameterError, "run.tol must be >="),
    # --- raw exceptions before
    ("size 1e300", lambda p: simulate(cfg(body__size=1e300)), ParameterError,
     "body.size must be <= 1000, got 1e+300"),
    ("size 1e-300", lambda p: simulate(cfg(body__size=1e-300)), ParameterError,
     "body.size must be >= 0.001, got 1e-300"),
    ("d0 1e300", lambda p: simulate(cfg(contact__d0=1e300)), ParameterError,
     "contact.d0 must lie in [1e-05, 0.1] m for body.size 1 m"),
    ("d0 1e-8", lambda p: load_config(cfg(contact__d0=1e-8)), ParameterError,
     "contact.d0 must lie in [1e-05, 0.1] m for body.size 1 m"),
    ("d0 vs calibration_edge", lambda p: load_config(
        cfg(contact__d0=0.05, contact__calibration_edge=0.1)), ParameterError,
     "for contact.calibration_edge 0.1 m"),
    ("polygon 1e300", lambda p: load_config({"body": {"shape": "polygon", "vertices": [
        [0, 0], [1e300, 0], [0, 1]]}}), ParameterError, "body.vertices[1][0] must be <= 1000"),
    ("polygon tiny", lambda p: load_config({"body": {"shape": "polygon", "vertices": [
        [0, 0], [1e-6, 0], [0, 1e-6]]}}), ParameterError,
     "body.vertices (the polygon's diameter) must be >= 0.001"),
    ("c1 1e300", lambda p: simulate(cfg(body__c1=1e300)), ParameterError,
     "body.c1 must be <= 1e+12"),
    ("mu 1e300", lambda p: simulate(cfg(body__mu=1e300)), ParameterError,
     "body.mu must be <= 1e+10"),
    ("mu_v 1e300", lambda p: simulate(cfg(body__mu_v=1e300)), ParameterError,
     "body.mu_v must be <= 1e+12"),
    ("gravity 1e300", lambda p: simulate({**BASE, "gravity": [0.0, -1e300]}), ParameterError,
     "gravity must have a magnitude <= 1000"),
    ("alpha_r 1e-300", lambda p: simulate(cfg(contact__alpha_r=1e-300)), ParameterError,
     "contact.alpha_r 1e-300 is"),
    ("beta_f 1e300", lambda p: simulate(cfg(contact__beta_f_at_d0=1e300)), ParameterError,
     "contact.beta_f_at_d0: beta_f at d0"),
    ("beta_a 1e300", lambda p: simulate(cfg(contact__beta_a=1e300)), ParameterError,
     "contact.beta_a: the adhesion traction"),
    ("velocity 1e300", lambda p: simulate(cfg(initial__velocity=[1e300, 0.0])), ParameterError,
     "initial.velocity[0] must be <= 10000"),
    ("angular_velocity 1e300", lambda p: simulate(cfg(initial__angular_velocity=1e300)),
     ParameterError, "initial.angular_velocity must be <="),
    ("clearance 1e-300", lambda p: simulate(cfg(initial__clearance=1e-300)), ParameterError,
     "initial.clearance 1e-300 m: the body starts at or below the support"),
    ("chi 1e-300", lambda p: simulate(cfg(initial__chi=1e-300)), ParameterError,
     "initial.chi must be >= 0.001"),
    ("support point 1e300", lambda p: simulate({**BASE, "support": {"point": [1e300, 0]}}),
     ParameterError, "support.point[0] must be <= 1e+06"),
    ("couple 1e300", lambda p: simulate({**BASE, "drive": {"kind": "couple", "qc_a": 1e300}}),
     ParameterError, "drive.qc_a must be <= 1e+12"),
    ("omega 1e300", lambda p: simulate({**BASE, "drive": {"kind": "rotating_contraction",
                                                          "gamma0": 1.2, "omega": 1e300}}),
     ParameterError, "drive.omega must be <= 10000"),
    ("table gamma 1e300", lambda p: simulate({**BASE, "drive_table": {
        "mode": "contraction", "times": [0.0, 0.1], "values": [[1.0, 0.0], [1e300, 0.0]]}}),
     ParameterError, "drive_table.values[1]: gamma must lie in [0.01, 100]"),
    ("table couple 1e300", lambda p: simulate({**BASE, "drive_table": {
        "mode": "couple", "times": [0.0], "values": [[1e300, 0.0]]}}),
     ParameterError, "drive_table.values[0][0] must be <= 1e+12"),
    ("ramp rate 1e300", lambda p: simulate({**BASE, "density_ramp": {"rate": 1e300}}),
     ParameterError, "density_ramp.rate: the density would reach"),
    ("ramp interval 1e-300", lambda p: simulate({**BASE, "density_ramp": {
        "rate": 1.0, "interval": 1e-300}}), ParameterError, "density_ramp.interval 1e-300 s"),
    # --- YAML files: unbounded work from tiny inputs, raw exceptions
    ("alias bomb", lambda p: load_config(p / "bomb.yaml"), ParameterError,
     "expands to more than 100000 values once its aliases are expanded"),
    ("deep nesting", lambda p: load_config(p / "deep.yaml"), ParameterError,
     "nested more than 32 levels deep"),
    ("deep mapping", lambda p: load_config(p / "deep_map.yaml"), ParameterError,
     "nested more than 32 levels deep"),
    ("recursive alias", lambda p: load_config(p / "loop.yaml"), ParameterError,
     "nested more than 32 levels deep"),
    ("binary file", lambda p: load_config(p / "binary.yaml"), ParameterError,
     "is not UTF-8 text"),
    ("huge file", lambda p: load_config(p / "huge.yaml"), ParameterError,
     "is larger than 1000000 bytes"),
    ("close start file", lambda p: simulate(p / "close.yaml"), ParameterError,
     "deep inside the contact layer"),
    ("400-digit density", lambda p: load_config(p / "huge_int.yaml"), ParameterError,
     "body.density is too large: an integer of about 401 digits"),
    ("5000-digit integer", lambda p: load_config(p / "huger_int.yaml"), ParameterError,
     "an integer of 5001 characters (line 1) is too large"),
    ("table step 1e-12 s", lambda p: load_config({**BASE, "drive_table": {
        "mode": "contraction", "times": [0.0, 1e-12], "values": [[1.0, 0.0], [1.2, 0.0]]}}),
     ParameterError, "drive_table: the step from times[0] = 0 s to times[1] = 1e-12 s"),
    # --- env keywords
    ("env c1 1e12", lambda p: gym.make(CRAWL, c1=1e12), ParameterError,
     "c1=1e+12 Pa (with density=400 kg/m^3, size=1 m) gives a fastest elastic mode"),
    ("env c1 1e12 bound", lambda p: gym.make(CRAWL, c1=1e12), ParameterError,
     "more than 20000, the most allowed"),
    ("vector env c1 1e12", lambda p: gym.make_vec(CRAWL, num_envs=2, c1=1e12,
                                                 vectorization_mode="vector_entry_point"),
     ParameterError, "integrator steps"),
    ("env d0 1e-8", lambda p: gym.make(CRAWL, d0=1e-8), ParameterError,
     "contact.d0 must lie in [1e-05, 0.1] m"),
    ("env max_couple contraction", lambda p: gym.make(CRAWL, max_couple=5.0), ParameterError,
     "max_couple applies to action_mode 'couple' only"),
    ("env max_couple jump contraction", lambda p: gym.make(JUMP, action_mode="contraction",
                                                           max_couple=5.0),
     ParameterError, "max_couple applies to action_mode 'couple' only"),
    ("env density 1e300", lambda p: gym.make(CRAWL, density=1e300), ParameterError,
     "body.density must be <= 1e+06"),
    ("env size 1e300", lambda p: gym.make(CRAWL, size=1e300), ParameterError,
     "body.size must be <= 1000"),
    ("env gravity 1e300", lambda p: gym.make(CRAWL, gravity=1e300), ParameterError,
     "gravity must be <= 1000"),
    ("env alpha_r tiny", lambda p: gym.make(CRAWL, alpha_r=1e-40), ParameterError,
     "contact.alpha_r 1e-40 is"),
    ("env beta_f 1e300", lambda p: gym.make(CRAWL, beta_f_at_d0=1e300), ParameterError,
     "contact.beta_f_at_d0"),
    ("env polygon without vertices", lambda p: gym.make(CRAWL, shape="polygon"),
     ParameterError, "shape 'polygon' needs vertices"),
    ("env density 400 digits", lambda p: gym.make(CRAWL, density=10**400), ParameterError,
     "body.density is too large"),
    ("env too soft to rest", lambda p: gym.make(CRAWL, c1=100.0, mu=10.0), ParameterError,
     "did not come to rest on its support within 60 s"),
    # --- env API misuse
    ("action (1, d)", lambda p: _reset(gym.make(CRAWL)).step(np.zeros((1, 3))), ValueError,
     "action must be a real (float or int) array of shape (3,)"),
    ("action (d, 1)", lambda p: _reset(gym.make(CRAWL)).step(np.zeros((3, 1))), ValueError,
     "got shape (3, 1)"),
    ("action bool", lambda p: _reset(gym.make(CRAWL)).step(np.ones(3, bool)), ValueError,
     "got dtype bool"),
    ("action str", lambda p: _reset(gym.make(CRAWL)).step(np.array(["0", "0", "0"])),
     ValueError, "got dtype <U1"),
    ("action string", lambda p: _reset(gym.make(CRAWL)).step("abc"), ValueError, "got dtype"),
    ("action complex", lambda p: _reset(gym.make(CRAWL)).step(np.zeros(3, complex)),
     ValueError, "got dtype complex128"),
    ("action object", lambda p: _reset(gym.make(CRAWL)).step([0.0, None, 0.0]), ValueError,
     "got dtype object"),
    ("action couple (3,)", lambda p: _reset(gym.make(JUMP)).step(np.zeros(3)), ValueError,
     "of shape (2,)"),
    ("action nan", lambda p: _reset(gym.make(CRAWL)).step(np.array([np.nan, 0, 0])),
     ValueError, "action contains NaN or inf"),
    ("step before reset", lambda p: gym.make(CRAWL).unwrapped.step(np.zeros(3)), ResetNeeded,
     "Cannot call env.step() before calling env.reset()"),
    ("vector step before reset", lambda p: _vec().step(np.zeros((2, 3))), ResetNeeded,
     "Cannot call env.step() before calling env.reset()"),
    ("vector reset_mask before reset", lambda p: _vec().reset(
        options={"reset_mask": np.ones(2, bool)}), ResetNeeded, "before a full reset()"),
    ("vector seed 1.5", lambda p: _vec().reset(seed=1.5), ValueError,
     "seed must be None or a non-negative integer, got 1.5"),
    ("vector seed list", lambda p: _vec().reset(seed=[0, 1.5]), ValueError,
     "seed[1] must be None or a non-negative integer, got 1.5"),
    ("vector seed -1", lambda p: _vec().reset(seed=-1), ValueError, "seed must be"),
    ("vector seed str", lambda p: _vec().reset(seed="0"), ValueError, "got '0'"),
    ("vector actions (d,)", lambda p: _reset(_vec()).step(np.zeros(3)), ValueError,
     "actions must be a real (float or int) array of shape (2, 3)"),
    ("vector actions (d, N)", lambda p: _reset(_vec()).step(np.zeros((3, 2))), ValueError,
     "got shape (3, 2)"),
    ("vector actions (1, N, d)", lambda p: _reset(_vec()).step(np.zeros((1, 2, 3))),
     ValueError, "got shape (1, 2, 3)"),
    ("vector actions bool", lambda p: _reset(_vec()).step(np.zeros((2, 3), bool)), ValueError,
     "got dtype bool"),
    ("vector actions complex", lambda p: _reset(_vec()).step(np.zeros((2, 3), complex)),
     ValueError, "got dtype complex128"),
]


def _files(folder: Path) -> dict[str, int]:
    return {str(f.relative_to(folder)): f.stat().st_size for f in folder.rglob("*")}


@pytest.fixture
def inputs(tmp_path, monkeypatch):
    for name, text in FILES.items():
        path = tmp_path / name
        path.write_bytes(text if isinstance(text, bytes) else text.encode())
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("call, kind, fragment", [r[1:] for r in ROWS],
                         ids=[r[0] for r in ROWS])
def test_bad_input(inputs, call, kind, fragment):
    before = _files(inputs)
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a ResetNeeded row goes through the env checker
        with pytest.raises(kind) as err:
            call(inputs)
    message = str(err.value)
    assert fragment in message, message
    assert len(message) < 700  # a short message, never the repr of a huge input
    # refused up front: raised by Python code, not from inside the compiled core
    assert not any("numba" in str(entry.path) for entry in err.traceback)
    assert "integrator.py" not in "".join(str(e.path) for e in err.traceback)
    assert _files(inputs) == before  # nothing was written
    assert time.perf_counter() - start < 120  # no unbounded work (compilation included)


def test_the_table_covers_configs_env_keywords_and_api_misuse():
    assert len(ROWS) >= 30
    assert len({r[0] for r in ROWS}) == len(ROWS)


def test_the_alias_bomb_is_small_and_refused_fast(inputs):
    assert len(FILES["bomb.yaml"]) < 400  # 9^9 = 387 million strings once expanded
    start = time.perf_counter()
    with pytest.raises(ConfigError, match="aliases"):
        read_yaml(inputs / "bomb.yaml")
    assert time.perf_counter() - start < 2.0


def test_anchors_and_aliases_of_modest_size_still_load(inputs):
    (inputs / "ok.yaml").write_text("body: &b {shape: disk, size: 1.0}\nplots:\n"
                                    "  points: {A: &p [0.0, -0.5], B: *p}\n"
                                    "initial: {clearance: 0.01}\n")
    cfg_ = load_config(inputs / "ok.yaml")
    assert cfg_.plots.points == {"A": (0.0, -0.5), "B": (0.0, -0.5)}



# --------------------------------------------------------------------------- one tol range

def _tol_in_every_layer(tol: float) -> None:
    """``tol`` as a run config's run.tol, an env keyword and a BodyBatch argument."""
    config = load_config(cfg(run__tol=tol))
    assert config.run.tol == tol
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a tight tol makes the env's cost estimate warn
        assert EnvConfig.for_task(get_task(CRAWL), tol=tol).tol == tol
    assert BodyBatch([config.model], config.state0[None], tol=tol).tol == tol


@pytest.mark.parametrize("tol", limits.TOL_RANGE)
def test_every_layer_accepts_the_ends_of_the_tol_range(tol):
    _tol_in_every_layer(tol)


@pytest.mark.parametrize("tol, message", [
    (limits.TOL_RANGE[0] / 2, "tol must be >= 1e-12, got 5e-13"),
    (limits.TOL_RANGE[1] * 2, "tol must be <= 0.1, got 0.2"),
    ("1e-3", "tol must be a number in [1e-12, 0.1], got '1e-3'"),
])
def test_every_layer_refuses_a_tol_outside_the_range_by_name(tol, message):
    config = load_config(BASE)
    with pytest.raises(ParameterError, match=re.escape(f"run.{message}")):
        load_config(cfg(run__tol=tol))
    with pytest.raises(ParameterError, match=re.escape(message)):
        EnvConfig.for_task(get_task(CRAWL), tol=tol)
    with pytest.raises(ParameterError, match=re.escape(message)):
        BodyBatch([config.model], config.state0[None], tol=tol)


# --------------------------------------------------------------------------- sweeps

def _schema() -> list[tuple[str, str, object]]:
    """(section, key, absurd value) for every numeric key of the config schema."""
    rows = []
    for key in ("size", "density", "c1", "mu", "mu_v"):
        rows.append(("body", key, 1e300))
    for key in SECTION_KEYS["contact"]:
        rows.append(("contact", key, 10**30 if key.startswith("nu_") else 1e300))
    for key in SECTION_KEYS["initial"]:
        value = {"position": [1e300, 0.0], "velocity": [1e300, 0.0],
                 "relaxed_shape": [1e300, 0.0, 0.0, 1e-300]}.get(key, 1e300)
        rows.append(("initial", key, value))
    for key in SECTION_KEYS["run"]:
        rows.append(("run", key, 10**30 if key == "max_steps" else 1e300))
    for key in SECTION_KEYS["density_ramp"]:
        rows.append(("density_ramp", key, 1e300))
    for kind, keys in DRIVE_KEYS.items():
        for key in keys:
            rows.append((f"drive:{kind}", key, [1e300, 0, 0, 1e-300] if key == "g0" else 1e300))
    rows.append(("gravity", "", [1e300, 0.0]))
    rows.append(("support", "point", [1e300, 0.0]))
    return rows


def _absurd_config(section: str, key: str, value) -> dict:
    c = copy.deepcopy(BASE)
    if section == "gravity":
        c["gravity"] = value
    elif section.startswith("drive:"):
        kind = section.split(":")[1]
        c["drive"] = {"kind": kind, key: value}
        if kind == "rotating_contraction" and key != "gamma0":
            c["drive"]["gamma0"] = 1.1
    else:
        c.setdefault(section, {})[key] = value
        if section == "density_ramp" and key != "rate":
            c[section]["rate"] = 1.0
        if key in ("beta_a", "beta_a_over_alpha_r"):
            c["contact"]["nu_a"] = 6
    return c


@pytest.mark.parametrize("section, key, value", _schema(),
                         ids=[f"{s}.{k}" for s, k, _ in _schema()])
def test_every_config_key_is_bounded(section, key, value):
    """An absurd value is refused naming its key, or the run is harmless: finite, with
    its energy balanced."""
    c = _absurd_config(section, key, value)
    name = section.split(":")[0] if section == "gravity" else (
        f"drive.{key}" if section.startswith("drive:") else f"{section}.{key}")
    try:
        traj = simulate(c)
    except ConfigError as err:
        assert name in str(err) or (key == "period" and "drive.omega" in str(err)), str(err)
        return
    assert traj.status == "ok"
    assert np.all(np.isfinite(traj.states))
    assert traj.relative_energy_residual < 0.05


@pytest.mark.parametrize("section, key, value", _schema(),
                         ids=[f"{s}.{k}" for s, k, _ in _schema()])
def test_every_config_key_refuses_an_integer_no_float_holds(section, key, value):
    """YAML reads 1000...0 as an int; one beyond a float's range is refused naming its key
    (not an OverflowError from deep inside the checks)."""
    huge = 10**400
    value = [huge, *value[1:]] if isinstance(value, list) else huge
    c = _absurd_config(section, key, value)
    name = section if section == "gravity" else (
        f"drive.{key}" if section.startswith("drive:") else f"{section}.{key}")
    with pytest.raises(ConfigError) as err:
        load_config(c)
    assert str(err.value).startswith(name) and "is too large" in str(err.value), str(err.value)


_ENV_NUMERIC = [f.name for f in EnvConfig.__dataclass_fields__.values()
                if f.name not in ("task", "task_values", "action_mode", "body", "shape",
                                  "power_cost", "exclude_current_positions_from_observation")]


@pytest.mark.parametrize("key", _ENV_NUMERIC + ["forward_reward_weight"])
def test_every_env_keyword_is_bounded(key):
    value = 10**30 if key in ("nu_r", "nu_f", "nu_d", "frame_skip", "max_substeps") else 1e300
    if key == "max_couple":
        kwargs = {"action_mode": "couple", key: value}
    else:
        kwargs = {key: value}
    try:
        env = gym.make(CRAWL, **kwargs)
    except ValueError as err:
        assert key in str(err), str(err)
        return
    obs, _ = env.reset(seed=0)
    obs, reward, _, _, info = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs)) and math.isfinite(reward)


# --------------------------------------------------------------------------- accepted

@pytest.mark.parametrize("make", [
    lambda env: env.action_space.sample(),
    lambda env: np.zeros(3),
    lambda env: np.zeros(3, np.float32),
    lambda env: np.zeros(3, np.int64),
    lambda env: [0.5, -2.0, 0],  # out of range: clipped
])
def test_single_env_accepts_real_actions_of_the_exact_shape(make):
    env = gym.make(CRAWL)
    env.reset(seed=0)
    obs, _, _, trunc, _ = env.step(make(env))
    assert obs in env.observation_space and not trunc


def test_vector_env_accepts_sampled_and_float_actions_and_warns_on_render():
    venv = _vec()
    venv.reset(seed=[3, None])
    venv.step(venv.action_space.sample())
    venv.step(np.zeros((2, 3), np.float32))
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert venv.render() is None


def test_a_stiff_env_body_warns_with_its_cost():
    with pytest.warns(UserWarning, match="integrator steps"):
        gym.make(CRAWL, c1=1e10)


def test_step_cost_estimate_matches_the_standard_body():
    config = EnvConfig.for_task(get_task(CRAWL))
    steps = limits.steps_per_interval(config.model, config.dt, config.tol)
    assert 15 < steps < 30  # measured: 16 accepted + 5 rejected (docs/envs.md, Tolerance)


def test_soft_disk_rests_at_rest():
    """c1 = 1e3 Pa: the cached rest state is an equilibrium (it used to sag 4-5 cm)."""
    env = gym.make(CRAWL, c1=1e3, reset_noise_scale=0.0)
    env.reset(seed=0)
    b = env.unwrapped.batch
    y0 = b.state[0, [layout.Q_X, layout.Q_Y]].copy()
    worst = 0.0
    for _ in range(150):  # 3 s
        env.step(np.zeros(3))
        worst = max(worst, float(np.hypot(*(b.state[0, [layout.Q_X, layout.Q_Y]] - y0))))
    assert worst < 1e-3
