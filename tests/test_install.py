"""The package installed from a wheel (not editable) works outside the repository.

The wheel is built from this checkout and installed into a fresh virtual environment
whose dependencies come from the running one (a ``.pth`` file naming its site-packages:
nothing is downloaded, and the running venv's editable finder is not executed, so the
wheel's own copy of contractile_gym is the one imported).  Then the CLI runs from a
temporary folder, where no ``configs/`` is at hand: everything it needs must ship with
the wheel.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow  # builds a wheel, compiles the core afresh: about a minute


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None, timeout: float = 600
         ) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)
    assert proc.returncode == 0, f"{cmd} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel built from this checkout."""
    wheels = tmp_path_factory.mktemp("wheels")
    # from a copy of the checkout: no stale build/ folder, nothing written into the repo
    source = wheels / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "dist", "runs", "out", "*.egg-info", "__pycache__",
        ".pytest_cache", ".hypothesis", ".ruff_cache"))
    # --no-build-isolation: the running venv has setuptools, so nothing is downloaded
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
          "--wheel-dir", wheels, source], cwd=wheels)
    (built,) = wheels.glob("contractile_gym-*.whl")
    return built


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> tuple[Path, Path, dict[str, str]]:
    """(the new venv's bin folder, a working folder outside the repo, the environment)."""
    tmp = tmp_path_factory.mktemp("install")
    target = tmp / "venv"
    venv.EnvBuilder(with_pip=False).create(target)
    bin_dir = target / ("Scripts" if os.name == "nt" else "bin")
    python = bin_dir / "python"
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                     cwd=tmp).stdout.strip())
    # the dependencies: the running venv's site-packages, after the new venv's own
    (site / "_deps_from_test_venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--quiet", "--no-deps",
          "--no-index", wheel], cwd=tmp)
    work = tmp / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(SDL_VIDEODRIVER="dummy", MPLBACKEND="Agg", PATH=f"{bin_dir}{os.pathsep}"
               f"{env.get('PATH', '')}", NUMBA_CACHE_DIR=str(tmp / "numba_cache"))
    return bin_dir, work, env


def test_the_wheel_ships_the_configs_and_the_pretrained_controllers(wheel):
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
    for name in ("fig4_friction", "fig9_crawl"):
        assert f"contractile_gym/configs/scenarios/{name}.yaml" in names
    for name in ("ppo_crawl", "sac_crawl"):
        assert f"contractile_gym/configs/agents/{name}.yaml" in names
    assert "contractile_gym/agents/pretrained/crawl_contraction/model.zip" in names
    for algo in ("ppo", "sac", "td3"):  # the benchmark and the sweeps read them
        assert f"contractile_gym/configs/zoo/{algo}.yml" in names
    assert "contractile_gym/configs/sweeps/ppo_crawl.yaml" in names
    assert not any(n.startswith(("tests/", "configs/", "agents/")) for n in names)


def test_the_wheel_is_imported_from_the_new_venv(installed):
    bin_dir, work, env = installed
    out = _run([bin_dir / "python", "-c",
                "import json, contractile_gym\n"
                "from contractile_gym import resources as r\n"
                "print(json.dumps([contractile_gym.__file__, str(r.agent_config('ppo_crawl')),"
                " str(r.scenario_config('fig4_friction')),"
                " str(r.pretrained_dir('crawl_contraction') / 'model.zip')]))"],
               cwd=work, env=env).stdout
    venv_dir = bin_dir.parent.resolve()
    for path in json.loads(out.strip().splitlines()[-1]):
        assert Path(path).resolve().is_relative_to(venv_dir), path
        assert Path(path).is_file(), path


def test_cli_runs_from_the_wheel_outside_the_repository(installed):
    bin_dir, work, env = installed
    cli = bin_dir / "contractile-gym"
    listing = _run([cli, "scenarios"], cwd=work, env=env).stdout
    assert "fig4_friction" in listing and "fig9_crawl" in listing
    _run([cli, "simulate", "fig4_friction", "--t-end", "0.05"], cwd=work, env=env)
    out = _run([cli, "evaluate", "baseline:fig9-tuned", "--episodes", "1", "--json"],
               cwd=work, env=env).stdout
    result = json.loads(out[out.index("{"):])
    # the crawl task's tuned gait, not the gait's untuned defaults: the same episode as
    # from this checkout
    from contractile_gym.agents.episodes import evaluate_policy
    from contractile_gym.agents.loading import load_agent

    make_policy, env_id, env_kwargs, normalizer, label = load_agent("baseline:fig9-tuned")
    here = evaluate_policy(make_policy, env_id, env_kwargs, episodes=1, label=label)
    assert result["env_id"] == env_id
    assert result["episodes"][0]["distance"] == pytest.approx(here.episodes[0].distance,
                                                              rel=1e-9)
