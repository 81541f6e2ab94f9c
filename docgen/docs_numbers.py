"""Measure the numbers that docs/envs.md, docs/physics.md and agents/pretrained/README.md
quote, and write docs/numbers.json.

    .venv/bin/python docgen/docs_numbers.py            # prints them, writes docs/numbers.json
    .venv/bin/python docgen/docs_numbers.py --check    # prints them, compares with the JSON

Every episode is seeded (``reset(seed=s)``; random actions from
``numpy.random.default_rng(s).uniform(-1, 1)``), at the environments' default keywords
unless a row says otherwise, so the numbers are reproducible on any machine up to
round-off (about a minute on 2 cores, a third of it compiling).  docs/physics.md's Fig. 8
figures come from its scenario and from the variant with Fig. 6's body (at tol 1e-6 and
1e-7, several amplitudes); the actuator figures from ``actuator_stats.py``'s default runs,
and the same runs with the bounds docs/envs.md discusses.  The pretrained controllers'
figures are read from their ``evaluation.json`` (written by ``pretrained_tools refresh``).
``tests/test_docs_numbers.py`` checks that the docs quote exactly what the JSON holds and
recomputes all but the full-episode baselines (the tol-1e-4 and changed-friction gait
rows only among the slow tests).
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import json
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the environments)
from contractile_gym.paper import Fig8Couple, Fig9Gait
from contractile_gym.run_config import load_config
from contractile_gym.scenarios import scenario_path
from contractile_gym.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
JSON_PATH = ROOT / "docs" / "numbers.json"
PRETRAINED = ROOT / "agents" / "pretrained"
CRAWL, JUMP = "ContractileCrawl-v0", "ContractileJump-v0"
SEEDS = tuple(range(6))  # the seeded episodes behind every mean and range
FIG9_STEPS = 230  # 4 periods of 1.15 s at dt = 0.02 s
FIG8_STEPS = 100  # 2 s
PAPER_BETA_F = 1.6e10  # the paper's Fig. 4 friction, beta_f * d0^-6
# docs/physics.md, Fig. 8: the scenario with the body of Figs. 6 and 9, from its own rest
# state; each run: (key, Q0/mu_v in 1/s, simulated seconds, tol or None for the scenario's)
FIG8_VARIANT_C1 = 6.0e4
FIG8_VARIANT_REST = {"chi": 0.9956246656, "clearance": 1.2855299e-3}
FIG8_MU_V = 1.0e8  # the scenario's: the couple's amplitude is Q0 = ratio * mu_v
FIG8_VARIANT_RUNS = (
    ("fig8_c1_6e4", 0.95, 3.0, None),
    ("fig8_c1_6e4_tol1e-7", 0.95, 3.0, 1e-7),
    ("fig8_q100", 1.00, 4.0, None),
    ("fig8_q102", 1.02, 4.0, None),
    ("fig8_q104", 1.04, 4.0, None),
    ("fig8_q106", 1.06, 4.0, None),
    ("fig8_q106_tol1e-7", 1.06, 4.0, 1e-7),
    ("fig8_q108", 1.08, 4.0, None),
    ("fig8_q120", 1.20, 3.0, None),
    ("fig8_q120_tol1e-7", 1.20, 3.0, 1e-7),
)
FIG8_PHYSICS_PREFIXES = ("fig8_scenario", "fig8_c1_6e4", "fig8_q")
# the actuator bounds docs/envs.md weighs (Pa, W/m)
ACTUATOR_COUPLE_MAX, ACTUATOR_POWER_MAX = 4.5e4, 3.5e4

# Sentences of the docs, each with the keys of the numbers it quotes (formatted as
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
        "the paper's gait reaches at most {actuator_gait_q_max} Pa and {actuator_gait_p_max} "
        "W/m, random actions {actuator_random_q_max} Pa and {actuator_random_p_max} W/m (p99 "
        "{actuator_random_q_p99} Pa, {actuator_random_p_p99} W/m)",
        "scale {actuator_bounded_random_scaled_percent} % of random steps",
        "the power inside a step still reaches {actuator_bounded_random_p_in_step_max} W/m, "
        "{actuator_random_p_in_step_max} without bounds",
    ],
    "docs/physics.md": [
        "Its lowest point rises to {fig8_scenario_first_mm} mm at $t = {fig8_scenario_first_t}$ "
        "s, in the first period ({fig8_scenario_first_over_rest} times the rest distance), and "
        "to {fig8_scenario_peak_mm} mm at $t = {fig8_scenario_peak_t}$ s",
        "Over 3 s the lowest point reaches {fig8_c1_6e4_peak_mm} mm "
        "({fig8_c1_6e4_tol1e-7_peak_mm} mm at tol $10^{{-7}}$)",
        "$Q_0/\\mu_v = 1.0$ reaches {fig8_q100_peak_mm} mm, 1.02 {fig8_q102_peak_mm} mm, 1.04 "
        "{fig8_q104_peak_mm} mm (at {fig8_q104_peak_t} s), 1.06 {fig8_q106_peak_mm} mm "
        "({fig8_q106_tol1e-7_peak_mm} mm at tol $10^{{-7}}$) and 1.08 {fig8_q108_peak_mm} mm; "
        "1.2 reaches {fig8_q120_peak_mm} mm in 3 s",
        "under the paper's gait (median ${actuator_gait_q_median_tex}$ Pa, 99 % "
        "${actuator_gait_q_p99_tex}$, max ${actuator_gait_q_max_tex}$) as under random actions "
        "(median ${actuator_random_q_median_tex}$, 99 % ${actuator_random_q_p99_tex}$, max "
        "${actuator_random_q_max_tex}$)",
        "gait max ${actuator_gait_p_max_tex}$ W/m, random 99 % ${actuator_random_p_p99_tex}$, "
        "max ${actuator_random_p_max_tex}$",
        "random actions are scaled on {actuator_bounded_random_scaled_percent} % of the steps",
        "inside a step $\\lvert\\mathcal P\\rvert$ still reaches "
        "${actuator_bounded_random_p_in_step_max_tex}$ W/m",
        "({actuator_bounded_random_x_min} to {actuator_bounded_random_x_max} m in 30 s; without "
        "bounds {actuator_free_random_x_min} to {actuator_free_random_x_max} m)",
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


def _fixed(x: float, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures, trailing zeros kept (9.20)."""
    return f"{x:#.{digits}g}".rstrip(".")


def _sci(x: float, tex: bool = False) -> str:
    """``x`` to 2 significant figures as 3.9e4, or for LaTeX 3.9\\times10^4."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}\\times10^{int(exponent)}" if tex else f"{mantissa}e{int(exponent)}"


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


def fig8_variant_peak(ratio: float, t_end: float, tol: float | None = None) -> tuple[float, float]:
    """Highest lowest point (m) and its time (s) of the Fig. 8 scenario with the body of
    Figs. 6 and 9, driven at Q0/mu_v = ``ratio`` (docs/physics.md, Fig. 8)."""
    d = copy.deepcopy(load_config(scenario_path("fig8_couple_jump")).data)
    d["body"]["c1"] = FIG8_VARIANT_C1
    d["initial"].update(FIG8_VARIANT_REST)
    d["drive"]["qa_a"] = -ratio * FIG8_MU_V
    tr = simulate(d, t_end=t_end, tol=tol)
    i = int(np.argmax(tr.min_distance))
    return float(tr.min_distance[i]), float(tr.t[i])


def measure_fig8() -> dict[str, float]:
    """docs/physics.md's Fig. 8 figures: the bundled scenario's lift in its first period and
    over its run (at its own tol and at 1e-7), and the runs of the variant with Fig. 6's
    body (FIG8_VARIANT_RUNS)."""
    out: dict[str, float] = {}
    for tol, key in ((None, ""), (1e-7, "_tol1e-7")):
        tr = simulate(scenario_path("fig8_couple_jump"), tol=tol)
        first = tr.t <= Fig8Couple().period
        i, j = int(np.argmax(np.where(first, tr.min_distance, -np.inf))), int(
            np.argmax(tr.min_distance))
        out.update({f"fig8_scenario{key}_first_mm": 1e3 * float(tr.min_distance[i]),
                    f"fig8_scenario{key}_first_t": float(tr.t[i]),
                    f"fig8_scenario{key}_peak_mm": 1e3 * float(tr.min_distance[j]),
                    f"fig8_scenario{key}_peak_t": float(tr.t[j])})
        if not key:
            out["fig8_scenario_first_over_rest"] = float(tr.min_distance[i] / tr.min_distance[0])
    for key, ratio, t_end, tol in FIG8_VARIANT_RUNS:
        peak, t_peak = fig8_variant_peak(ratio, t_end, tol)
        out.update({f"{key}_peak_mm": 1e3 * peak, f"{key}_peak_t": t_peak})
    return out


def _sibling(name: str):
    """A script of this folder as a module (the folder is no package)."""
    spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name(f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _scaled_percent(run: dict[str, np.ndarray]) -> float:
    """Share of a run's steps whose couple or power factor is below 1 (scaled by a bound)."""
    return 100.0 * float(np.mean((run["factors"][:, 1:] < 1.0).any(axis=1)))


def measure_actuators() -> dict[str, float]:
    """docs/envs.md's and docs/physics.md's actuator figures: |Q| and the power at the start
    of each step (and the largest |power| inside it) under the Fig. 9 gait and random
    actions, as ``actuator_stats.py`` runs them; then the share of steps the bounds
    ACTUATOR_COUPLE_MAX / ACTUATOR_POWER_MAX scale, and how far random episodes still go."""
    stats = _sibling("actuator_stats")
    steps, episodes = stats.DEFAULT_STEPS, stats.DEFAULT_EPISODES
    out: dict[str, float] = {}
    for bounded in (False, True):
        bounds = (dict(couple_max=ACTUATOR_COUPLE_MAX, power_max=ACTUATOR_POWER_MAX)
                  if bounded else {})
        gait = stats.run("gait", steps, 0, **bounds)
        rnd = [stats.run("random", steps, s, **bounds) for s in range(episodes)]
        label = "bounded" if bounded else "free"
        finals = [abs(float(r["x"][-1])) for r in rnd]
        out.update({f"actuator_{label}_random_x_min": min(finals),
                    f"actuator_{label}_random_x_max": max(finals)})
        both = {k: np.concatenate([r[k] for r in rnd]) for k in rnd[0]}
        if bounded:
            out.update(actuator_bounded_gait_scaled_percent=_scaled_percent(gait),
                       actuator_bounded_random_scaled_percent=_scaled_percent(both),
                       actuator_bounded_random_p_in_step_max=float(both["p_max"].max()))
            continue
        out.update(_actuator_figures("gait", gait))
        out.update(_actuator_figures("random", both))
    return out


def _actuator_figures(who: str, run: dict[str, np.ndarray]) -> dict[str, float]:
    q, p = run["q_start"], np.abs(run["p_start"])
    return {f"actuator_{who}_q_median": float(np.median(q)),
            f"actuator_{who}_q_p99": float(np.percentile(q, 99)),
            f"actuator_{who}_q_max": float(q.max()),
            f"actuator_{who}_p_p99": float(np.percentile(p, 99)),
            f"actuator_{who}_p_max": float(p.max()),
            f"actuator_{who}_p_in_step_max": float(run["p_max"].max())}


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
    sensitive motion and for standard deviations).  The Fig. 8 runs of docs/physics.md keep
    their trailing zeros (9.20 mm); the actuator figures are written as 3.9e4 in docs/envs.md
    and as ``3.9\\times10^4`` (the key with ``_tex``) in docs/physics.md's formulas, their
    shares in whole percent."""
    digits = {k: 2 for k in values if (k.startswith("random_crawl_") and "_10s_" in k)
              or k.endswith("_std") or k == "fig8_scenario_first_over_rest"
              or (k.startswith("actuator_") and "_x_" in k)}
    out: dict[str, str] = {}
    for k, v in values.items():
        if k.startswith("actuator_") and k.endswith("_percent"):
            out[k] = f"{v:.0f}"
        elif k.startswith("actuator_") and "_x_" not in k:
            out[k], out[f"{k}_tex"] = _sci(v), _sci(v, tex=True)
        elif k.startswith(FIG8_PHYSICS_PREFIXES) and k != "fig8_scenario_first_over_rest":
            out[k] = _fixed(v)
        else:
            out[k] = _fmt(v, digits.get(k, 3))
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true",
                   help="compare with docs/numbers.json instead of writing it")
    args = p.parse_args(argv)
    values = {**measure_gaits(), **measure_baselines(), **measure_fig8(),
              **measure_actuators(), **measure_pretrained()}
    record = {"command": "python docgen/docs_numbers.py", "seeds": list(SEEDS),
              "tol": "the environments' default (1e-3) unless a key says tol1e-4",
              "values": values, "formatted": formatted(values), "quotes": QUOTES}
    for key, text in record["formatted"].items():
        print(f"{key:<32} {text:>10}   ({values[key.removesuffix('_tex')]!r})")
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
