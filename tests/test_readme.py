"""Every command and Python snippet of README.md runs as written.

Each line of the README's ```bash blocks is a command.  Most run exactly as written (from
the repository root, with ``.venv/bin/`` meaning the running interpreter's folder); the
few that train for minutes, write into the repository or run this very test suite get
short budgets from their own documented flags instead (``SHORTENED`` says which and why).
A README command that is neither run as written nor shortened here fails the check, so a
new command is covered as soon as it is added.  The ```python blocks run in a fresh
interpreter each.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
BIN = Path(sys.executable).parent  # what the README calls .venv/bin


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", README, flags=re.S | re.M)


def _commands() -> list[str]:
    """The README's shell commands, comments stripped."""
    out = []
    for block in _blocks("bash"):
        for line in block.splitlines():
            cmd = line.split(" #", 1)[0].strip()
            if cmd and not cmd.startswith("#"):
                out.append(cmd)
    return out


# README command -> what the test runs ({tmp}: a fresh folder; {run}: the training run of
# the train command), and why.  Everything else runs as written.
SHORTENED = {
    # sets up .venv from nothing (minutes, ~1 GB of downloads) and runs the whole suite,
    # this test included: CI (.ci/run) runs exactly this pair on a clean clone.  Here:
    # the script parses, and the suite collects.
    "bash .ci/bootstrap.sh && .venv/bin/python -m pytest":
        "bash -n .ci/bootstrap.sh && .venv/bin/python -m pytest --collect-only -q "
        "-p no:cacheprovider",
    # trains for minutes (20,000 SAC steps): 1,200 (200 gradient steps), one episode
    ".venv/bin/contractile-gym quickstart":
        ".venv/bin/contractile-gym quickstart --timesteps 1200 --episodes 1 "
        "--out {tmp}/quickstart",
    # the full 2 s scenario with plots and video: 0.1 s of it, written to a temporary folder
    ".venv/bin/contractile-gym simulate fig4_friction --out out/fig4 --video":
        ".venv/bin/contractile-gym simulate fig4_friction --out {tmp}/fig4 --video "
        "--t-end 0.1",
    # trains 1,000,000 steps: 2048 on 4 bodies, into a temporary run folder
    ".venv/bin/contractile-gym train configs/agents/ppo_crawl.yaml":
        ".venv/bin/contractile-gym train configs/agents/ppo_crawl.yaml --timesteps 2048 "
        "--n-envs 4 --no-progress --out {run}",
    # evaluates 5 full episodes of a run: 1 short one of the run trained above
    ".venv/bin/contractile-gym evaluate runs/<run> --video runs/<run>/ep.mp4 "
    "--plot runs/<run>/curve.png":
        ".venv/bin/contractile-gym evaluate {run} --video {tmp}/ep.mp4 --plot {tmp}/curve.png "
        "--episodes 1 --max-steps 50",
    # 5 full episodes: 1 short one
    ".venv/bin/contractile-gym evaluate baseline:fig9-tuned":
        ".venv/bin/contractile-gym evaluate baseline:fig9-tuned --episodes 1 --max-steps 50",
}


def _shell(cmd: str, tmp: Path) -> str:
    cmd = cmd.format(tmp=shlex.quote(str(tmp)), run=shlex.quote(str(tmp / "run")))
    return cmd.replace(".venv/bin/", f"{shlex.quote(str(BIN))}/")


def _env() -> dict[str, str]:
    return {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}


def test_the_readme_has_commands_and_every_one_is_run():
    commands = _commands()
    assert len(commands) >= 7 and _blocks("python")
    for cmd in commands:
        if cmd in SHORTENED:
            continue
        # run as written: it must be short and must not write into the repository
        assert "--out" not in cmd and "train" not in cmd.split(), cmd
    stale = set(SHORTENED) - set(commands)
    assert not stale, f"shortened commands no longer in README.md: {stale}"


def test_the_python_snippets_compile_and_import():
    for block in _blocks("python"):
        code = compile(block, "README.md", "exec")
        for name in re.findall(r"^from ([\w.]+) import", block, flags=re.M):
            __import__(name)
        assert code is not None


@pytest.mark.slow
def test_the_readme_commands_run(tmp_path):
    # in README order: the train command makes the run the evaluate command reads
    for cmd in _commands():
        shell = _shell(SHORTENED.get(cmd, cmd), tmp_path)
        proc = subprocess.run(["bash", "-c", shell], cwd=ROOT, env=_env(), capture_output=True,
                              text=True, timeout=900)
        assert proc.returncode == 0, f"{shell}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    assert (tmp_path / "fig4" / "run.npz").is_file()
    assert (tmp_path / "quickstart" / "learning_curve.png").is_file()
    assert (tmp_path / "run" / "model.zip").is_file() and (tmp_path / "curve.png").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_the_readme_python_snippets_run(index, tmp_path):
    proc = subprocess.run([sys.executable, "-c", _blocks("python")[index]], cwd=tmp_path,
                          env=_env(), capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
