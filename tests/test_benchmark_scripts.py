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
import integrator_frontier  # noqa: E402
import jit_profile  # noqa: E402
import lane_divergence  # noqa: E402
import quickstart_seeds  # noqa: E402
import step_parts  # noqa: E402
import threads  # noqa: E402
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
                                          (step_parts, ["--calls", "0"]),
                                          (jit_profile, ["--num-envs", "0"]),
                                          (jit_profile, ["--seconds", "1e9"])])
def test_scripts_refuse_unbounded_work(module, argv, capsys):
    with pytest.raises(SystemExit) as exc:
        module.main(argv)
    assert exc.value.code == 2


PERF_SCRIPT = """\
     7f1dbae4dcdf [unknown] (/tmp/perf-11005.map)
     7f1dbae4dcdf [unknown] (/tmp/perf-11005.map)
     7f1dbae581d0 [unknown] (/tmp/perf-11005.map)
     7f93bf9bb059 [unknown] ([JIT] tid 10406)
     7f005e3bb0aa __sincos_fma (/usr/lib/x86_64-linux-gnu/libm.so.6)
     55d0c0ffee00 _PyEval_EvalFrameDefault (/usr/lib/libpython3.11.so.1.0)
garbage line
"""


def test_jit_profile_names_jit_samples_and_groups_them():
    samples = jit_profile.parse_samples(PERF_SCRIPT)
    assert sum(samples.values()) == 6  # the line that is not a sample is skipped
    names = {
        "7f1dbae4dcdf": jit_profile.function_name(
            "contractile_gym::physics::dynamics::evaluate[abi:v39][abi:c8tJ](double, Array"
            "<double, 1, C, mutable, aligned>) + 1234 in section .text of <in-memory@0x5>"),
        "7f93bf9bb059": jit_profile.function_name(
            "NRT_incref + 9 in section .ltext of <in-memory@0x55562e6fba30>"),
    }
    assert names["7f1dbae4dcdf"] == "dynamics::evaluate"
    shares = jit_profile.aggregate(samples, names)
    assert shares["dynamics::evaluate"] == pytest.approx(100 * 2 / 6)
    assert shares["unresolved JIT code"] == pytest.approx(100 / 6)  # 7f1dbae581d0
    assert shares["libm:__sincos_fma"] == pytest.approx(100 / 6)
    assert sum(shares.values()) == pytest.approx(100.0)
    groups = jit_profile.group(shares)
    assert groups["reference counting (NRT_incref / NRT_decref)"] == pytest.approx(100 / 6)
    assert groups["Python, NumPy, Gymnasium"] == pytest.approx(100 / 6)


def test_the_refilled_lanes_model_counts_rounds_as_the_lane_stepper_takes_bodies():
    """Each lane takes the next body when its own is done; a call lasts until all are."""
    import numpy as np

    work = np.array([1, 1, 1, 5])
    assert lane_divergence.refill_rounds(work, range(4), 2) == 6  # 1+1+... then 5 waits
    assert lane_divergence.refill_rounds(work, [3, 0, 1, 2], 2) == 5  # the long one first
    steps = np.array([[1, 1, 1, 5], [5, 1, 1, 1]])
    claimed = np.array([[3, 0, 1, 2], [1, 2, 3, 0]])  # the long body first, then last
    usage = lane_divergence.refill_usage(steps, claimed, 2)
    assert usage["as numbered"] == pytest.approx(16 / (2 * (6 + 5)))
    assert usage["fastest toward the support first (as claimed)"] == pytest.approx(
        16 / (2 * (5 + 6)))
    assert usage["most steps first (known in advance)"] == pytest.approx(16 / (2 * (5 + 5)))
    assert max(usage.values()) == usage["most steps first (known in advance)"]


def test_quickstart_seeds_reads_the_quickstarts_table():
    text = """training SAC on ContractileCrawl-v0 (contraction mode) for 10000 timesteps ...

metric                 SAC (10000 steps)        Fig. 9 baseline
episode_return              2481 +- 150           975.1 +- 145
distance                   57.86 +- 3.1           20.65 +- 2.9
cost_of_transport          1.204 +- 0.05          4.327 +- 0.56
"""
    table = quickstart_seeds.parse_table(text)
    assert set(table) == {"episode_return", "distance", "cost_of_transport"}
    assert table["distance"] == {"learner": 57.86, "learner_std": 3.1, "gait": 20.65,
                                 "gait_std": 2.9}


def test_threads_table_has_a_row_per_run_and_a_column_per_setup():
    cells = {f"{s}|env|{n}|{t}|{w}": {"env_steps_per_s": 1000.0 * n * t, "layer": "omp"}
             for s in ("omp", "workqueue") for n in (8, 64) for t in (1, 2)
             for w in ("alone", "shared")}
    lines = threads.table(cells).splitlines()
    assert lines[0] == "| run | omp 1T | omp 2T | workqueue 1T | workqueue 2T |"
    assert len(lines) == 2 + 4
    assert lines[2] == "| env N=8 alone | 8,000 | 16,000 | 8,000 | 16,000 |"


def test_integrator_frontier_writes_points_and_resumes(tmp_path):
    out, png = tmp_path / "frontier.jsonl", tmp_path / "frontier.png"
    args = ["--controls", "relaxation", "--tols", "1e-2", "--starts", "2", "--duration", "0.02",
            "--speed-steps", "10", "--num-envs", "2", "--audit-episodes", "1",
            "--audit-steps", "10", "--out", str(out), "--plot", str(png)]
    assert integrator_frontier.main(args) == 0
    rows = integrator_frontier.load(out)
    assert [(r["control"], r["tol"]) for r in rows] == [("relaxation", 1e-2)]
    row = rows[0]
    assert row["centroid_error_d0_median"] <= row["centroid_error_d0_max"]
    assert row["env_steps_per_s"] > 0 and row["accepted_per_env_step"] > 0
    assert abs(row["audit_max_rel"]) < 1e-6  # relaxation closes every step's balance
    assert png.stat().st_size > 0
    assert integrator_frontier.main(args) == 0  # resumed: nothing left to do
    assert len(integrator_frontier.load(out)) == 1
