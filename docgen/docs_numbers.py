"""Measure the numbers that docs/envs.md and agents/pretrained/README.md quote, and write
docs/numbers.json.

    .venv/bin/python docgen/docs_numbers.py            # prints them, writes docs/numbers.json
    .venv/bin/python docgen/docs_numbers.py --check    # prints them, compares with the JSON

Every episode is seeded (``reset(seed=s)``; random actions from
``numpy.random.default_rng(s).uniform(-1, 1)``), at the environments' default keywords
unless a row says otherwise, so the numbers are reproducible on any machine up to
round-off (about 20 s, most of it compiling).  The pretrained controllers' figures are
read from their ``evaluation.json`` (written by ``pretrained_tools refresh``).
``tests/test_docs_numbers.py`` checks that the docs quote exactly what the JSON holds and
recomputes a cheap subset.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the environments)
from contractile_gym.paper import Fig8Couple, Fig9Gait

ROOT = Path(__file__).resolve().parents[1]
JSON_PATH = ROOT / "docs" / "numbers.json"
PRETRAINED = ROOT / "agents" / "pretrained"
CRAWL, JUMP = "ContractileCrawl-v0", "ContractileJump-v0"
SEEDS = tuple(range(6))  # the seeded episodes behind every mean and range
FIG9_STEPS = 230  # 4 periods of 1.15 s at dt = 0.02 s
FIG8_STEPS = 100  # 2 s
PAPER_BETA_F = 1.6e10  # the paper's Fig. 4 friction, beta_f * d0^-6

# Sentences of docs/envs.md, each with the keys of the numbers it quotes (formatted as
# below); the test checks that each appears in the docs, so the docs and the JSON agree.
QUOTES = {
    "docs/envs.md": [
        "in 10 s random actions move it between {random_crawl_x_10s_min} and "
        "{random_crawl_x_10s_max} m along x and hop its lowest point "
        "{random_crawl_peak_10s_min}–{random_crawl_peak_10s_max} m",
        "crawl: random {random_crawl_return_mean} on average "
        "({random_crawl_return_min} to {random_crawl_return_max}), zero action "
        "{zero_crawl_return_mean}, the Fig. 9 gait {fig9_crawl_return_mean}",
        "jump: random {random_jump_return_mean} ({random_jump_return_min} to "
        "{random_jump_return_max}), zero action {zero_jump_return_mean}, the Fig. 8 gait "
        "{fig8_jump_return_mean}",
        "random actions hop its lowest point {random_jump_peak_min}–{random_jump_peak_max} m, "
        "the Fig. 8 gait {fig8_jump_peak_min}–{fig8_jump_peak_max} m",
        "x = +{fig9_x} m ({fig9_x_tol1e-4} m at tol 1e-4), return {fig9_return}; hops to "
        "{fig9_peak_cm} cm",
        "x = {fig9_frictionless_x} m",
        "lowest point up to {fig8_peak_mm} mm ({fig8_peak_over_rest}× rest), return "
        "{fig8_return}",
        "no lift-off ({fig8_paper_friction_peak_mm} mm)",
        "rests with its lowest point at {rest_clearance_mm} mm",
        "at {fig9_break_even_ctrl_weight} the Fig. 9 gait's control cost equals its forward "
        "reward",
    ],
    "agents/pretrained/README.md": [
        "distance **{crawl_ctrl_distance_mean} ± {crawl_ctrl_distance_std} m** in 20 s "
        "({crawl_ctrl_distance_min}–{crawl_ctrl_distance_max}), cost of transport "
        "**{crawl_ctrl_cot_mean}**",
        "at `tol` 1e-4: {crawl_base_distance_mean} ± {crawl_base_distance_std} m, cost of "
        "transport {crawl_base_cot_mean}",
        "peak clearance **{jump_ctrl_metric_mean} m** mean, every episode jumps "
        "({jump_ctrl_metric_min}–{jump_ctrl_metric_max} m)",
        "at `tol` 1e-3: {jump_base_metric_mean} ± {jump_base_metric_std} m",
        "climbs **{climb_ctrl_metric_mean} ± {climb_ctrl_metric_std} m** up the wall in 20 s "
        "({climb_ctrl_metric_min} at least), return {climb_ctrl_return_mean} ± "
        "{climb_ctrl_return_std}",
        "at `tol` 1e-3: {climb_base_metric_mean} ± {climb_base_metric_std} m, return "
        "{climb_base_return_mean} ± {climb_base_return_std}",
        "ends **{reach_ctrl_metric_mean} ± {reach_ctrl_metric_std} m** from its target "
        "({reach_ctrl_metric_min}–{reach_ctrl_metric_max};",
        "return {reach_ctrl_return_mean} ± {reach_ctrl_return_std}",
        "at `tol` 1e-3: {reach_base_metric_mean} ± {reach_base_metric_std} m, return "
        "{reach_base_return_mean} ± {reach_base_return_std}",
    ],
}


def _fmt(x: float, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures, plain notation, minus sign as '−'."""
    text = f"{float(f'{x:.{digits}g}'):,}" if abs(x) >= 1 else f"{x:.{digits}g}"
    if text.endswith(".0"):
        text = text[:-2]
    return text.replace("-", "−")


def _episode(env_id: str, seed: int, actions: Callable[[int, gym.Env], np.ndarray],
             steps: int | None = None, **kwargs) -> dict[str, float]:
    """Return, final x and peak clearance of one seeded episode (or its first ``steps``)."""
    env = gym.make(env_id, **kwargs)
    _, info = env.reset(seed=seed)
    x0, total, peak, n = info["x_position"], 0.0, 0.0, 0
    forward, ctrl = 0.0, 0.0
    try:
        acts = actions(seed, env)
        for a in acts[:steps] if steps else acts:
            _, r, terminated, truncated, info = env.step(a)
            total += float(r)
            peak = max(peak, info["clearance"])
            forward += float(info.get("reward_forward", 0.0))
            ctrl += float(info["reward_ctrl"])
            n += 1
            if terminated or truncated:
                break
    finally:
        env.close()
    return {"return": total, "x": info["x_position"] - x0, "peak": peak, "steps": n,
            "forward": forward, "ctrl": ctrl,
            "ctrl_weight": float(env.unwrapped.config.ctrl_cost_weight)}


def _length(env: gym.Env) -> int:
    return int(env.spec.max_episode_steps)


def random_actions(seed: int, env: gym.Env) -> np.ndarray:
    shape = (_length(env), env.action_space.shape[0])
    return np.random.default_rng(seed).uniform(-1, 1, shape).astype(np.float32)


def zero_actions(seed: int, env: gym.Env) -> np.ndarray:
    return np.zeros((_length(env), env.action_space.shape[0]), np.float32)


def fig9(seed: int, env: gym.Env, steps: int | None = None) -> np.ndarray:
    u = env.unwrapped
    return Fig9Gait(mirror=True).actions(steps or _length(env), u.dt, u.config.max_rate)


def fig8(seed: int, env: gym.Env, steps: int | None = None) -> np.ndarray:
    u = env.unwrapped
    return Fig8Couple().actions(steps or _length(env), u.dt, u.config.max_couple,
                                u.config.mu_v)


def returns(env_id: str, actions, label: str, **kwargs) -> dict[str, float]:
    """Mean, min and max return (and peak clearance range) of full episodes over SEEDS."""
    eps = [_episode(env_id, s, actions, **kwargs) for s in SEEDS]
    r = np.array([e["return"] for e in eps])
    peak = np.array([e["peak"] for e in eps])
    return {f"{label}_return_mean": float(r.mean()), f"{label}_return_min": float(r.min()),
            f"{label}_return_max": float(r.max()), f"{label}_peak_min": float(peak.min()),
            f"{label}_peak_max": float(peak.max())}


def measure_gaits(full: bool = True) -> dict[str, float]:
    """The scripted-gait rows (seed 0, as tests/envs/test_envs.py), the rest clearance; without
    ``full`` only those at the default keywords (the cheap part the fast test recomputes)."""
    out: dict[str, float] = {}
    for tol, key in ((1e-3, ""), (1e-4, "_tol1e-4"))[:2 if full else 1]:
        e = _episode(CRAWL, 0, lambda s, env: fig9(s, env, FIG9_STEPS), tol=tol)
        out[f"fig9_x{key}"] = e["x"]
        if not key:
            out["fig9_return"], out["fig9_peak_cm"] = e["return"], 100 * e["peak"]
            # the ctrl_cost_weight at which the control cost equals the forward reward
            out["fig9_break_even_ctrl_weight"] = e["forward"] / (-e["ctrl"] / e["ctrl_weight"])
    if full:
        out["fig9_frictionless_x"] = _episode(
            CRAWL, 0, lambda s, env: fig9(s, env, FIG9_STEPS), beta_f_at_d0=0.0,
            reset_noise_scale=0.0)["x"]
    e = _episode(JUMP, 0, lambda s, env: fig8(s, env, FIG8_STEPS))
    env = gym.make(JUMP)
    rest = float(env.unwrapped.rest_clearance)
    env.close()
    out.update(fig8_peak_mm=1e3 * e["peak"], fig8_peak_over_rest=e["peak"] / rest,
               fig8_return=e["return"], rest_clearance_mm=1e3 * rest)
    if full:
        out["fig8_paper_friction_peak_mm"] = 1e3 * _episode(
            JUMP, 0, lambda s, env: fig8(s, env, FIG8_STEPS), beta_f_at_d0=PAPER_BETA_F)["peak"]
    return out


def measure_baselines() -> dict[str, float]:
    """Random, zero-action and paper-gait returns of full episodes over SEEDS."""
    out: dict[str, float] = {}
    out.update(returns(CRAWL, random_actions, "random_crawl"))
    out.update(returns(CRAWL, zero_actions, "zero_crawl"))
    out.update(returns(CRAWL, fig9, "fig9_crawl"))
    out.update(returns(JUMP, random_actions, "random_jump"))
    out.update(returns(JUMP, zero_actions, "zero_jump"))
    out.update(returns(JUMP, fig8, "fig8_jump"))
    ten_s = [_episode(CRAWL, s, random_actions, steps=500) for s in SEEDS]
    out.update(random_crawl_x_10s_min=min(e["x"] for e in ten_s),
               random_crawl_x_10s_max=max(e["x"] for e in ten_s),
               random_crawl_peak_10s_min=min(e["peak"] for e in ten_s),
               random_crawl_peak_10s_max=max(e["peak"] for e in ten_s))
    return out


def measure_pretrained() -> dict[str, float]:
    """The pretrained controllers' and their baselines' figures, from their evaluations:
    mean, std, min and max over the episodes of distance, task metric, return and cost of
    transport."""
    out: dict[str, float] = {}
    for task in ("crawl", "jump", "climb", "reach"):
        record = json.loads((PRETRAINED / f"{task}_contraction" / "evaluation.json")
                            .read_text())
        for who, key in (("controller", "ctrl"), ("baseline", "base")):
            episodes = record[who]["episodes"]
            series = {"distance": [e["distance"] for e in episodes],
                      "return": [e["episode_return"] for e in episodes],
                      "cot": [e["cost_of_transport"] for e in episodes],
                      "metric": record[who]["task_metric"]["values"]}
            for name, values in series.items():
                v = np.array(values, dtype=float)
                out.update({f"{task}_{key}_{name}_mean": float(v.mean()),
                            f"{task}_{key}_{name}_std": float(v.std()),
                            f"{task}_{key}_{name}_min": float(v.min()),
                            f"{task}_{key}_{name}_max": float(v.max())})
    return out


def formatted(values: dict[str, float]) -> dict[str, str]:
    """The numbers as the docs write them (3 significant figures; 2 for ranges of a
    sensitive motion and for standard deviations)."""
    digits = {k: 2 for k in values if (k.startswith("random_crawl_") and "_10s_" in k)
              or k.endswith("_std")}
    return {k: _fmt(v, digits.get(k, 3)) for k, v in values.items()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true",
                   help="compare with docs/numbers.json instead of writing it")
    args = p.parse_args(argv)
    values = {**measure_gaits(), **measure_baselines(), **measure_pretrained()}
    record = {"command": "python docgen/docs_numbers.py", "seeds": list(SEEDS),
              "tol": "the environments' default (1e-3) unless a key says tol1e-4",
              "values": values, "formatted": formatted(values), "quotes": QUOTES}
    for key, text in record["formatted"].items():
        print(f"{key:<32} {text:>10}   ({values[key]!r})")
    if args.check:
        stored = json.loads(JSON_PATH.read_text())["formatted"]
        drift = {k: (stored.get(k), v) for k, v in record["formatted"].items()
                 if stored.get(k) != v}
        print("no drift" if not drift else f"drift (stored, now): {drift}")
        return 1 if drift else 0
    JSON_PATH.write_text(json.dumps(record, indent=1, ensure_ascii=False) + "\n")
    print(f"wrote {JSON_PATH.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
