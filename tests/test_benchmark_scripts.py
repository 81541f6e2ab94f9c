"""The diagnostic benchmark scripts run and report consistent quantities (short runs)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import defect_split  # noqa: E402
import env_overhead  # noqa: E402
import step_parts  # noqa: E402
import trajectory_error  # noqa: E402


def test_defect_split_parts_add_up_to_the_defect():
    """defect = state + dissipation + work + the resolved step's own defect (an identity of
    the split), and the resolved step closes its balance far inside the bound."""
    rows = defect_split.sample("ContractileCrawl-v0", steps=15, seed=1)
    assert len(rows) >= 10
    for r in rows:
        parts = r["state"] + r["dissipation"] + r["work"] + r["reference"]
        assert r["defect"] == pytest.approx(parts, abs=1e-6 + 1e-6 * abs(r["defect"]))
        assert abs(r["reference"]) < 1e-2
        assert r["h"] > 0.0
    table = defect_split.summarize(rows)
    assert sum(row["samples"] for row in table) == len(rows)


def test_env_overhead_and_step_parts_report(tmp_path):
    out = tmp_path / "overhead.json"
    assert env_overhead.main(["--steps", "200", "--repeats", "1", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    # the layer without its physics costs less than the env with it
    assert 0.0 < res["ours_stubbed_bare"] < res["ours_full_wrapped"]
    assert res["trivial_bare"] > 0.0
    out = tmp_path / "parts.json"
    assert step_parts.main(["--calls", "2000", "--repeats", "1", "--json", str(out)]) == 0
    parts = json.loads(out.read_text())
    assert all(parts[k] > 0.0 for k in ("evaluate", "stored_energy", "contact_moments"))


def test_trajectory_error_falls_with_the_tolerance(tmp_path):
    out = tmp_path / "traj.json"
    assert trajectory_error.main(["--tols", "1e-2", "1e-5", "--starts", "4", "--every", "10",
                                  "--json", str(out)]) == 0
    loose, tight = json.loads(out.read_text())["rows"]
    assert tight["centroid_error_d0_median"] < 0.3 * loose["centroid_error_d0_median"]
    assert tight["energy_error_J_median"] < 0.3 * loose["energy_error_J_median"]
    assert tight["steps_per_start"] > loose["steps_per_start"]


@pytest.mark.parametrize("module, argv", [(defect_split, ["--steps", "0"]),
                                          (trajectory_error, ["--tols", "1.0"]),
                                          (env_overhead, ["--steps", "0"]),
                                          (step_parts, ["--calls", "0"])])
def test_scripts_refuse_unbounded_work(module, argv, capsys):
    with pytest.raises(SystemExit) as exc:
        module.main(argv)
    assert exc.value.code == 2
