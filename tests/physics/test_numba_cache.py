"""The numba cache never serves code compiled from older sources.

numba keys a cached function on its own file only; ``contractile_gym._numba_cache`` drops
the package's whole cache when any jitted module (or a package module it imports)
changes.  The end-to-end test edits a callee in a copy of the package and checks that a
fresh process computes with the edit, and with the original again after the revert.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from contractile_gym import _numba_cache

PACKAGE = Path(_numba_cache.__file__).resolve().parent


@pytest.fixture
def copy(tmp_path: Path) -> Path:
    """A copy of the package's sources (no caches) in ``tmp_path/contractile_gym``."""
    shutil.copytree(PACKAGE, tmp_path / "contractile_gym",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path / "contractile_gym"


def _fake_cache(folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    files = [folder / "contact.wrench_from_moments-180.py311.nbi",
             folder / "contact.wrench_from_moments-180.py311.1.nbc"]
    for f in files:
        f.write_bytes(b"compiled")
    return files


def test_jitted_modules_and_their_imports_are_found_generically(copy):
    jitted, sources = _numba_cache.numba_sources(copy)
    names = {p.relative_to(copy).as_posix() for p in sources}
    assert {"physics/model/contact.py", "physics/model/dynamics.py", "physics/solver/integrator.py",
            "envs/features.py"} <= {p.relative_to(copy).as_posix() for p in jitted}
    assert "physics/model/layout.py" in names  # no numba, but its constants are compiled in
    assert not names & {"cli.py", "plots.py", "envs/sb3.py", "_numba_cache.py"}
    # a new jitted module and its helper are picked up without a list to maintain
    (copy / "extra").mkdir()
    (copy / "extra" / "__init__.py").write_text("")
    (copy / "extra" / "consts.py").write_text("K = 2.0\n")
    (copy / "extra" / "fast.py").write_text(
        "from numba import njit\nfrom .consts import K\n\n\n@njit(cache=True)\n"
        "def f(x):\n    return K * x\n")
    jitted, sources = _numba_cache.numba_sources(copy)
    assert copy / "extra" / "fast.py" in jitted and copy / "extra" / "consts.py" in sources


def test_a_source_change_drops_the_cache_and_nothing_else_does(copy):
    cache = copy / "physics" / "model" / "__pycache__"
    files = _fake_cache(cache)
    assert _numba_cache.check(copy) == 2  # no stamp yet: cache of unknown origin
    files = _fake_cache(cache)
    assert _numba_cache.check(copy) == 0 and all(f.exists() for f in files)
    (copy / "cli.py").write_text((copy / "cli.py").read_text() + "\n# edit\n")
    assert _numba_cache.check(copy) == 0 and all(f.exists() for f in files)
    layout = copy / "physics" / "model" / "layout.py"
    layout.write_text(layout.read_text() + "\n# edit\n")
    assert _numba_cache.check(copy) == 2 and not any(f.exists() for f in files)
    assert (cache / _numba_cache.STAMP_NAME).exists()
    assert (copy / "envs" / "__pycache__" / _numba_cache.STAMP_NAME).exists()


def test_cache_folders_are_the_ones_numba_uses(copy, tmp_path, monkeypatch):
    numba_caching = pytest.importorskip("numba.core.caching")
    import numba

    source = copy / "physics" / "model" / "contact.py"

    def func():
        pass

    def numba_folder(locator_class) -> Path:
        return Path(locator_class.from_function(func, str(source)).get_cache_path())

    assert _numba_cache.cache_dir(source.parent) == numba_folder(
        numba_caching.InTreeCacheLocator)
    # a read-only install: numba and the check both fall back to the user-wide folder
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    in_tree = _numba_cache._writable
    monkeypatch.setattr(_numba_cache, "_writable",
                        lambda f: "__pycache__" not in f.parts and in_tree(f))
    folder = _numba_cache.cache_dir(source.parent)
    assert folder == numba_folder(numba_caching.UserWideCacheLocator)
    assert folder.is_relative_to(tmp_path / "xdg")
    files = _fake_cache(folder)
    assert _numba_cache.check(copy) == 2 and not any(f.exists() for f in files)
    # NUMBA_CACHE_DIR wins over both
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "numba-dir"))
    assert _numba_cache.cache_dir(source.parent) == numba_folder(
        numba_caching.UserProvidedCacheLocator)
    # nothing writable: no crash, nothing to do
    monkeypatch.setattr(_numba_cache, "_writable", lambda f: False)
    assert _numba_cache.check(copy) == 0


RUN = """
import numpy as np
import contractile_gym
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material
from contractile_gym.physics.model.shapes import disk
from contractile_gym.physics.model.state import initial_state

assert contractile_gym.__file__.startswith({root!r}), contractile_gym.__file__
m = BodyModel(shape=disk(1.0), material=Material(density=400, c1=6e4, mu=100, mu_v=1e3),
              contact=Contact(d0=0.002, nu_r=8, nu_f=6, beta_f=1.6e10 * 0.002**6),
              drive=Drive(kind="rotating_contraction", gamma0=1.2, omega=2 * np.pi / 1.15,
                          spin=0.87 * np.pi / 1.15))
batch = BodyBatch([m], initial_state(m, clearance=1.3e-3)[None])
batch.advance(0.3)
print(repr(float(batch.state[0, 0])))
"""


def _run(root: Path) -> tuple[float, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = str(root)  # the copy, ahead of the installed package
    out = subprocess.run([sys.executable, "-c", RUN.format(root=str(root))], cwd=root,
                         env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return float(out.stdout.strip().splitlines()[-1]), out.stderr


@pytest.mark.slow
def test_editing_a_callee_changes_the_next_run_and_reverting_restores_it(copy):
    root = copy.parent
    contact = copy / "physics" / "model" / "contact.py"
    original = contact.read_text()
    line = "    beta_f = prm[layout.P_BETA_F]\n"
    assert original.count(line) == 1  # the friction coefficient of wrench_from_moments

    x0, err = _run(root)
    assert "recompiled" not in err
    x, err = _run(root)
    assert x == x0 and "recompiled" not in err  # unchanged: served from the cache, silently
    contact.write_text(original.replace(line, "    beta_f = 2.0 * prm[layout.P_BETA_F]\n"))
    x1, err = _run(root)
    assert x1 != x0  # callers in dynamics/jacobian/integrator were recompiled too
    assert "will be recompiled" in err
    contact.write_text(original)
    x2, err = _run(root)
    assert x2 == x0 and "will be recompiled" in err
