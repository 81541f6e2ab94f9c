"""The committed controllers reproduce their recorded scores and beat the paper's gaits.

Each ``agents/pretrained/NAME/check.json`` is a short deterministic episode recorded when
the controller was packed (agents/pretrained_tools.py); replaying it must give the same
metrics.  ``evaluation.json`` holds the 5-episode comparison with the baseline.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from contractile_gym.agents.pretrained_tools import PRETRAINED, reference_episode

NAMES = sorted(p.name for p in PRETRAINED.iterdir() if (p / "model.zip").exists())
METRICS = ("episode_return", "distance", "peak_clearance", "energy")


def test_every_task_has_a_pretrained_controller():
    from contractile_gym.envs.registry import builtin_env_ids

    tasks = {json.loads((PRETRAINED / n / "check.json").read_text())["env_id"] for n in NAMES}
    assert tasks == set(builtin_env_ids())
    assert "crawl_contraction" in NAMES and "jump_contraction" in NAMES


@pytest.mark.parametrize("name", NAMES)
def test_replayed_episode_matches_the_record_bit_for_bit(name):
    """On any CPU: the physics gives the same bits everywhere (tests/physics/
    test_cross_cpu.py), and so does the policy's fixed-order forward pass
    (agents/portable_policy.py), so a replay equals its record exactly."""
    recorded = json.loads((PRETRAINED / name / "check.json").read_text())
    got = reference_episode(str(PRETRAINED / name))
    where = f"recorded on {recorded['recorded_on']!r}, replayed on {got['recorded_on']!r}"
    assert got["steps"] == recorded["steps"], where
    for m in METRICS:
        assert got[m] == recorded[m], (m, where)


def _evaluation(name: str) -> dict:
    return json.loads((Path(PRETRAINED) / name / "evaluation.json").read_text())


def test_controller_and_baseline_were_evaluated_alike():
    for name in NAMES:
        ev = _evaluation(name)
        ctrl, base = ev["controller"], ev["baseline"]
        assert ctrl["env_id"] == base["env_id"]
        assert ctrl["env_kwargs"].get("tol") == base["env_kwargs"].get("tol")
        assert len(ctrl["episodes"]) == len(base["episodes"]) >= 5


def test_crawler_beats_the_fig9_gait_as_recorded():
    """Issue 5's bar, measured at tol 1e-4 where the motion no longer depends on the
    tolerance (the first crawler's score did: agents/pretrained/README.md)."""
    ev = _evaluation("crawl_contraction")
    assert ev["controller"]["env_kwargs"]["tol"] <= 1e-4
    ctrl, base = ev["controller"]["summary"], ev["baseline"]["summary"]
    assert ctrl["distance"]["mean"] >= 2.0 * base["distance"]["mean"]
    assert ctrl["cost_of_transport"]["mean"] < base["cost_of_transport"]["mean"]


def test_jumper_beats_the_fig8_couple_as_recorded():
    ev = _evaluation("jump_contraction")
    ctrl, base = ev["controller"]["summary"], ev["baseline"]["summary"]
    assert ctrl["peak_clearance"]["mean"] >= 1.5 * base["peak_clearance"]["mean"]


def test_climber_beats_the_shear_gait_as_recorded():
    """The benchmark's best Climb seed climbs higher than the scripted gait in every one of
    the recorded episodes, and earns more."""
    ev = _evaluation("climb_contraction")
    ctrl, base = ev["controller"], ev["baseline"]
    assert ctrl["task_metric"]["name"] == "height_climbed"
    assert min(ctrl["task_metric"]["values"]) > max(base["task_metric"]["values"])
    assert ctrl["summary"]["episode_return"]["mean"] > base["summary"]["episode_return"]["mean"]


def test_reacher_ends_nearer_its_targets_than_the_scripted_gait_as_recorded():
    ev = _evaluation("reach_contraction")
    ctrl, base = ev["controller"], ev["baseline"]
    assert ctrl["task_metric"]["name"] == "final_distance"
    assert ctrl["task_metric"]["mean"] < base["task_metric"]["mean"]
    assert ctrl["summary"]["episode_return"]["mean"] > base["summary"]["episode_return"]["mean"]
