"""The numbers docs/envs.md and docs/physics.md quote come from ``docgen/docs_numbers.py``.

The script writes them to ``docs/numbers.json`` (values and their quoted form) with the
sentences that quote them.  Here: every such sentence appears in the docs with the JSON's
numbers, and the seed-0 gait rows, the Fig. 8 runs of docs/physics.md and the actuator
figures are recomputed and must agree with the JSON to 0.5 % (the docs quote two or three
significant figures).  After a change of the physics or the environments, run
``python docgen/docs_numbers.py`` and update the sentences it lists.
"""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RECORD = json.loads((ROOT / "docs" / "numbers.json").read_text(encoding="utf-8"))
REL = 5e-3  # recomputed against recorded values
ABS = 1e-9  # for values that are zero (the frictionless crawl's x)


def _script():
    spec = importlib.util.spec_from_file_location("docs_numbers",
                                                  ROOT / "docgen" / "docs_numbers.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _flat(text: str) -> str:
    return re.sub(r"\s+", " ", text)


def _agree(now: dict[str, float]) -> None:
    """Recomputed values agree with the recorded ones."""
    for key, value in now.items():
        assert value == pytest.approx(RECORD["values"][key], rel=REL, abs=ABS), key


def test_the_json_is_what_the_script_writes():
    script = _script()
    assert RECORD["quotes"] == script.QUOTES
    assert RECORD["formatted"] == script.formatted(RECORD["values"])
    assert list(RECORD["seeds"]) == list(script.SEEDS)


@pytest.mark.parametrize("doc", sorted(RECORD["quotes"]))
def test_the_docs_quote_the_recorded_numbers(doc):
    text = _flat((ROOT / doc).read_text(encoding="utf-8"))
    missing = [q.format(**RECORD["formatted"]) for q in RECORD["quotes"][doc]
               if _flat(q.format(**RECORD["formatted"])) not in text]
    assert not missing, f"{doc} does not say (run docgen/docs_numbers.py): {missing}"


@pytest.mark.parametrize("full", [
    False,  # the rows at the default keywords: cheap
    pytest.param(True, marks=pytest.mark.slow),  # also tol 1e-4 and the changed frictions
])
def test_the_gait_rows_recompute(full):
    now = _script().measure_gaits(full)
    assert len(now) >= (10 if full else 7)
    _agree(now)


def test_the_fig8_runs_recompute():
    """docs/physics.md's Fig. 8: the scenario and its variant with Fig. 6's body (a few s)."""
    now = _script().measure_fig8()
    assert len(now) >= 2 * 4 + 2 * 8
    _agree(now)


def test_the_fig8_runs_said_to_agree_at_tol_1e_7_do():
    """physics.md says the scenario's figures, and the variant's at Q0/mu_v = 1.2, are the
    same to the digits quoted at the scenario's tol (1e-6) and at 1e-7."""
    f = RECORD["formatted"]
    for key in ("first_mm", "first_t", "peak_mm", "peak_t"):
        assert f[f"fig8_scenario_tol1e-7_{key}"] == f[f"fig8_scenario_{key}"], key
    assert f["fig8_q120_tol1e-7_peak_mm"] == f["fig8_q120_peak_mm"]


def test_the_actuator_figures_recompute():
    """docs/envs.md's and physics.md's |Q| and power figures (actuator_stats.py's runs,
    about 10 s); the bounds they discuss leave the gait unchanged and scale some random
    steps."""
    now = _script().measure_actuators()
    assert now["actuator_bounded_gait_scaled_percent"] == 0.0
    assert 0.0 < now["actuator_bounded_random_scaled_percent"] < 100.0
    assert now["actuator_gait_q_max"] < now["actuator_random_q_max"]
    _agree(now)


def test_the_pretrained_figures_are_those_of_their_evaluations():
    """agents/pretrained/README.md quotes each controller's evaluation.json: after a
    `pretrained_tools refresh`, run docgen/docs_numbers.py."""
    now = _script().measure_pretrained()
    assert len(now) == 4 * 2 * 4 * 4
    for key, value in now.items():
        assert value == RECORD["values"][key], key


# --- the gallery: docs/gallery.md quotes docs/gallery/gallery.json (docgen/make_gallery.py)
GALLERY = json.loads((ROOT / "docs" / "gallery" / "gallery.json").read_text(encoding="utf-8"))


def _gallery_script():
    spec = importlib.util.spec_from_file_location("make_gallery",
                                                  ROOT / "docgen" / "make_gallery.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_gallery_quotes_its_json():
    script = _gallery_script()
    from contractile_gym.scenarios import scenario_names

    assert sorted(GALLERY["scenarios"]) == sorted(scenario_names())
    text = (ROOT / "docs" / "gallery.md").read_text(encoding="utf-8")
    table = text.split(script.BEGIN, 1)[1].split(script.END, 1)[0].strip()
    assert table == script.run_table(GALLERY), "run docgen/make_gallery.py"
    for name, e in GALLERY["scenarios"].items():
        assert e["residual_text"] == f"{e['residual']:.2g}"
        assert (ROOT / "docs" / "gallery" / f"{name}.png").is_file()
        assert f"![{name}](gallery/{name}.png)" in text


def test_the_quickest_gallery_run_recomputes():
    """The cheapest scenario, run again: the same simulated time, and the residual to 5 %
    (it is quoted to 2 digits); a change of the core that moves it means regenerating the
    gallery."""
    from contractile_gym.scenarios import scenario_path
    from contractile_gym.simulate import simulate

    name = min(GALLERY["scenarios"], key=lambda n: GALLERY["scenarios"][n]["wall_time_s"])
    e = GALLERY["scenarios"][name]
    traj = simulate(scenario_path(name))
    assert float(traj.t[-1]) == pytest.approx(e["t_end"])
    assert traj.relative_energy_residual == pytest.approx(e["residual"], rel=0.05), name
