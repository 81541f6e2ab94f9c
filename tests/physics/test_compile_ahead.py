"""The compile-ahead helper (physics/speed/compile_ahead.py): when it starts, what it reports,
and that a cold first env loads the stepper it compiled, with the same results."""

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics import batch
from contractile_gym.physics.speed import compile_ahead, compile_helper
from contractile_gym.threads import available_cores

ROOT = Path(__file__).resolve().parents[2]
MULTI_CPU = available_cores() >= 2


def _dispatcher(tmp_path: Path, compiled: bool = False, cached: bool = False):
    """A stand-in for a numba dispatcher with what _worth_a_helper reads."""
    folder = tmp_path / f"cache{len(list(tmp_path.iterdir()))}"  # a new one each call
    folder.mkdir()
    index = folder / "kernel.nbi"
    if cached:
        index.write_bytes(b"")
    cache_file = SimpleNamespace(_index_path=str(index), _cache_path=str(folder))
    return SimpleNamespace(overloads={"sig": None} if compiled else {},
                           _cache=SimpleNamespace(_cache_file=cache_file))


@pytest.mark.skipif(not MULTI_CPU, reason="a helper needs a second CPU")
def test_a_helper_is_worth_it_only_for_a_kernel_neither_compiled_nor_cached(tmp_path,
                                                                              monkeypatch):
    monkeypatch.delenv(compile_ahead.SWITCH, raising=False)
    assert compile_ahead._worth_a_helper(_dispatcher(tmp_path))
    assert not compile_ahead._worth_a_helper(_dispatcher(tmp_path, compiled=True))
    assert not compile_ahead._worth_a_helper(_dispatcher(tmp_path, cached=True))
    assert not compile_ahead._worth_a_helper(SimpleNamespace(overloads={}))  # no cache
    monkeypatch.setattr(sys, "executable", "/opt/blender/blender")  # embeds Python
    assert not compile_ahead._worth_a_helper(_dispatcher(tmp_path))
    monkeypatch.setattr(sys, "executable", "/usr/bin/python3.11")
    assert compile_ahead._worth_a_helper(_dispatcher(tmp_path))
    monkeypatch.setenv(compile_ahead.SWITCH, "0")
    assert not compile_ahead._worth_a_helper(_dispatcher(tmp_path))


def test_no_helper_starts_for_a_kernel_compiled_here():
    from contractile_gym import paper

    model, y0 = paper.fig9_crawler()
    batch.BodyBatch([model], y0[None]).advance(1e-4)  # compiled (or loaded) here
    # a helper an earlier env started may still be compiling (the lanes take longest)
    before = set(compile_ahead.pending())
    batch.compile_ahead_for(1)
    after = set(compile_ahead.pending())
    assert after == before and "advance_serial" not in after


def test_the_helper_reports_each_kernel_once_it_is_cached(capsys):
    assert compile_helper.main(["advance_serial"]) == 0
    assert capsys.readouterr().out == "advance_serial\n"
    assert compile_helper.main(["no_such_kernel"]) == 2


def test_a_failing_helper_releases_its_waiter():
    helper = compile_ahead._Helper(["no_such_kernel"])
    assert helper.ready["no_such_kernel"].wait(120)  # set when the process ends
    helper.reader.join(10)
    assert helper.proc.returncode == 2


COLD_RUN = """
import json, sys
import numpy as np
import gymnasium as gym
import contractile_gym
from contractile_gym.envs.crawl import crawl_reward
from contractile_gym.envs.features import features
from contractile_gym.physics.speed import compile_ahead
from contractile_gym.physics.model.actuation import apply_commands
from contractile_gym.physics.speed.lane_stepper import advance_serial
step_kernels = (apply_commands, features, crawl_reward)
waits, real_wait = [], compile_ahead.wait
def wait(name, warm=None):  # what the step's kernels are when each wait returns
    real_wait(name, warm)
    waits.append([name] + [len(k.signatures) for k in step_kernels])
compile_ahead.wait = wait
env = gym.make("ContractileCrawl-v0")
env.reset(seed=3)
obs, reward, *_ = env.step(np.full(env.action_space.shape, 0.5, dtype=np.float32))
print(json.dumps({"loaded": sum(advance_serial.stats.cache_hits.values()),
                  "compiled": sum(advance_serial.stats.cache_misses.values()),
                  "pending": list(compile_ahead.pending()), "first_wait": waits[0],
                  "signatures": [len(k.signatures) for k in step_kernels],
                  "obs": obs.astype(float).tolist(), "reward": float(reward)}))
"""


@pytest.mark.skipif(not MULTI_CPU, reason="a helper needs a second CPU")
def test_a_cold_first_env_loads_the_stepper_the_helper_compiled(tmp_path):
    import gymnasium as gym

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    env.pop(compile_ahead.SWITCH, None)
    out = subprocess.run([sys.executable, "-c", COLD_RUN], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    cold = json.loads(out.stdout.strip().splitlines()[-1])
    # one line on stderr says that the core compiles, and where it is cached
    said = [line for line in out.stderr.splitlines() if "compiling the numba core" in line]
    assert len(said) == 1 and str(tmp_path / "cache") in said[0], out.stderr
    # the stepper came from the helper through the cache: not compiled in that process
    assert (cold["loaded"], cold["compiled"], cold["pending"]) == (1, 0, [])
    # the step's kernels compiled while the helper did (EnvCore's meanwhile work), for
    # the very argument types of the step's own calls (no second signature later)
    assert cold["first_wait"] == ["advance_serial", 1, 1, 1]
    assert cold["signatures"] == [1, 1, 1]
    # and it is the same machine code: the same step as here, bit for bit
    here = gym.make("ContractileCrawl-v0")
    here.reset(seed=3)
    obs, reward, *_ = here.step(np.full(here.action_space.shape, 0.5, dtype=np.float32))
    assert cold["obs"] == obs.astype(float).tolist() and cold["reward"] == float(reward)
    # warm: nothing to say
    again = subprocess.run([sys.executable, "-c", COLD_RUN], cwd=ROOT, env=env,
                           capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and "compiling the numba core" not in again.stderr


def _finished_helper(monkeypatch, name: str) -> None:
    """A helper for kernel ``name`` that has already reported it cached."""
    ready = {name: compile_ahead.threading.Event()}
    ready[name].set()
    monkeypatch.setitem(compile_ahead._helpers, name, SimpleNamespace(ready=ready))


def test_meanwhile_work_runs_once_in_the_first_wait_for_a_helper(monkeypatch):
    calls = []
    with compile_ahead.meanwhile(lambda: calls.append("work")):
        compile_ahead.wait("advance_serial")  # no helper: nothing to do meanwhile
        assert calls == []
        _finished_helper(monkeypatch, "advance_serial")
        compile_ahead.wait("advance_serial", warm=lambda: calls.append("warm"))
        assert calls == ["warm", "work"]
        _finished_helper(monkeypatch, "advance_serial")
        compile_ahead.wait("advance_serial")  # done once: not again
        assert calls == ["warm", "work"]
    with compile_ahead.meanwhile(lambda: calls.append("late")):
        pass  # the block ended without a wait: its work is dropped
    _finished_helper(monkeypatch, "advance_serial")
    compile_ahead.wait("advance_serial")
    assert calls == ["warm", "work"] and compile_ahead._meanwhile == []


def test_helpers_nobody_waited_for_end_with_their_process(monkeypatch):
    helper = compile_ahead._Helper(["advance_serial"])
    monkeypatch.setitem(compile_ahead._helpers, "advance_serial", helper)
    compile_ahead._stop_helpers()  # what runs at exit
    assert helper.proc.poll() is not None and not helper.reader.is_alive()
    assert compile_ahead.pending() == ()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="fork is POSIX only")
def test_a_forked_child_does_not_wait_for_its_parents_helper(monkeypatch):
    helper = compile_ahead._Helper(["advance_serial"])
    monkeypatch.setitem(compile_ahead._helpers, "advance_serial", helper)
    pid = os.fork()
    if pid == 0:  # the child: the parent's helper never reports here
        os._exit(0 if compile_ahead.pending() == () else 1)
    _, status = os.waitpid(pid, 0)
    helper.stop()
    assert os.waitstatus_to_exitcode(status) == 0
    assert compile_ahead.pending() == ("advance_serial",)  # the parent's own is kept
