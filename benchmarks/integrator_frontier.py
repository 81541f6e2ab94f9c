"""The integrator's trade: env steps per second against trajectory error, per method.

For each way of holding a step's energy balance (``--controls``: the energy test, or
relaxation) and each tolerance (``--tols``), one point of the frontier:

* **accuracy**: :mod:`trajectory_error`'s centroid error against resolved runs (tol 1e-9)
  from ``--starts`` states of a crawl env, over ``--duration`` s (median and max, in d0),
  and the integrator steps these runs took;
* **speed**: a single crawl env with random actions (env steps per second; and a native
  vector env of ``--num-envs``), with Hopper-v5's single env measured in the same run as
  the reference when MuJoCo is installed (the ``bench`` extra);
* **safety**: the energy audit's worst relative residual r/E over a few action patterns
  (:func:`energy_audit.run_pattern`, ``--audit-episodes`` episodes of ``--audit-steps``).

Each point is appended to ``--out`` (JSON lines) as it is measured, and a rerun skips the
points already there, so a long sweep can be resumed.  ``--plot FILE.png`` draws the
frontier (one curve per control, the worst r/E beside each point).

    python benchmarks/integrator_frontier.py --tols 1e-2 1e-3 1e-4 1e-5 1e-6 \
        --out benchmarks/results_integrator_frontier.jsonl \
        --plot benchmarks/integrator_frontier.png
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics.model import layout
from contractile_gym.physics.solver.integrator import CONTROLS

sys.path.insert(0, str(Path(__file__).resolve().parent))
import energy_audit  # noqa: E402
import trajectory_error  # noqa: E402

ENV_ID = "ContractileCrawl-v0"
HOPPER = "Hopper-v5"
AUDIT_PATTERNS = ("random", "bang1-all", "const+1")


def _actions(space: gym.spaces.Box, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(space.low, space.high, size=(n, *space.shape)).astype(space.dtype)


def env_speed(env_id: str, steps: int, num_envs: int = 1, control: str | None = None,
              **kw) -> dict:
    """Env steps per second with random actions (the best of 2), and integrator steps per
    env step."""
    if num_envs == 1:
        env = gym.make(env_id, **kw)
    else:
        env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                           **kw)
    batch = getattr(env.unwrapped, "batch", None)
    if control is not None:
        batch.energy_control = control
    acts = _actions(env.action_space, max(steps + 20, 100))
    best = float("inf")
    for rep in range(2):
        env.reset(seed=rep)
        for a in acts[:20]:
            env.step(a)
        t0 = time.perf_counter()
        for a in acts[20:steps + 20]:
            out = env.step(a)
            if num_envs == 1 and (out[2] or out[3]):
                env.reset()
        best = min(best, time.perf_counter() - t0)
    row = {"env_steps_per_s": steps * num_envs / best}
    if batch is not None:
        # untimed; per step and body (a reset zeroes a body's counters)
        accepted = 0
        for a in acts[:100]:
            before = batch.counters[:, 0].copy()
            out = env.step(a)
            accepted += int(np.maximum(batch.counters[:, 0] - before, 0).sum())
            if num_envs == 1 and (out[2] or out[3]):
                env.reset()
        row["accepted_per_env_step"] = accepted / (num_envs * min(100, len(acts)))
    env.close()
    return row


def worst_audit(tol: float, control: str, episodes: int, steps: int) -> dict:
    """The energy audit's extreme r/E over AUDIT_PATTERNS in both action modes."""
    hi, lo = -np.inf, np.inf
    for mode in energy_audit.MODES:
        for pattern in AUDIT_PATTERNS:
            r = energy_audit.run_pattern("crawl", mode, pattern, episodes, steps, tol, 0, control)
            hi, lo = max(hi, r["max_rel"]), min(lo, r["min_rel"])
    return {"audit_max_rel": float(hi), "audit_min_rel": float(lo)}


def accuracy(starts, model, refs, tol: float, control: str, duration: float) -> dict:
    d0 = starts[0][2][layout.P_D0]
    pos, steps = [], []
    for s, (y_ref, _, _) in zip(starts, refs, strict=True):
        y, _, n = trajectory_error.advance_from(s, model, tol, duration, control)
        pos.append(float(np.hypot(*(y[:2] - y_ref[:2]))) / d0)
        steps.append(n)
    return {"centroid_error_d0_median": float(np.median(pos)),
            "centroid_error_d0_max": float(np.max(pos)),
            "steps_per_start": float(np.mean(steps))}


def load(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    hopper = [r["hopper_steps_per_s"] for r in rows if r.get("hopper_steps_per_s")]
    per = (lambda r: r["env_steps_per_s"] / r["hopper_steps_per_s"]) if hopper else (
        lambda r: r["env_steps_per_s"])
    for control in dict.fromkeys(r["control"] for r in rows):
        pts = sorted((r for r in rows if r["control"] == control), key=lambda r: r["tol"])
        x = [r["centroid_error_d0_median"] for r in pts]
        y = [per(r) for r in pts]
        ax.plot(x, y, "o-", label=control)
        for r, xi, yi in zip(pts, x, y, strict=True):
            ax.annotate(f"{r['tol']:g}\nr/E {r['audit_max_rel']:+.0e}", (xi, yi), fontsize=6,
                        textcoords="offset points", xytext=(3, 3))
    ax.set_xscale("log")
    ax.set_xlabel("centroid error against resolved runs, median (d0)")
    ax.set_ylabel("single env steps/s" + (" / Hopper-v5's" if hopper else ""))
    ax.set_title(f"{ENV_ID}: speed against accuracy, per tolerance")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controls", nargs="+", default=list(CONTROLS), choices=list(CONTROLS))
    ap.add_argument("--tols", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4, 1e-5, 1e-6])
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--duration", type=float, default=0.2)
    ap.add_argument("--speed-steps", type=int, default=1000)
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--audit-episodes", type=int, default=4)
    ap.add_argument("--audit-steps", type=int, default=300)
    ap.add_argument("--out", type=Path, required=True, help="JSON lines, appended")
    ap.add_argument("--plot", type=Path)
    args = ap.parse_args(argv)
    if not (all(1e-8 <= t <= 0.1 for t in args.tols) and 1 <= args.starts <= 1000
            and 1 <= args.num_envs <= 4096 and args.speed_steps >= 10):
        ap.error("each tol must be in [1e-8, 0.1], --starts in 1..1000, --num-envs in "
                 "1..4096 and --speed-steps at least 10")
    done = {(r["control"], r["tol"]) for r in load(args.out)}
    todo = [(c, t) for c in args.controls for t in args.tols if (c, t) not in done]
    if todo:
        starts, model = trajectory_error.starts_from_env(ENV_ID, args.starts, 20, 5)
        refs = [trajectory_error.advance_from(s, model, trajectory_error.REFERENCE_TOL,
                                              args.duration) for s in starts]
    for control, tol in todo:
        row = {"control": control, "tol": tol}
        row.update(accuracy(starts, model, refs, tol, control, args.duration))
        row.update(worst_audit(tol, control, args.audit_episodes, args.audit_steps))
        speed = env_speed(ENV_ID, args.speed_steps, 1, control, tol=tol)
        row.update(speed)
        vec = env_speed(ENV_ID, max(args.speed_steps // 10, 20), args.num_envs, control, tol=tol)
        row["num_envs"] = args.num_envs
        row["vector_env_steps_per_s"] = vec["env_steps_per_s"]
        try:
            row["hopper_steps_per_s"] = env_speed(HOPPER, args.speed_steps)["env_steps_per_s"]
        except Exception:  # MuJoCo absent: speeds alone
            row["hopper_steps_per_s"] = None
        with args.out.open("a") as fh:
            fh.write(json.dumps(row) + "\n")
        print(f"{control:12s} tol {tol:7.0e}: error median {row['centroid_error_d0_median']:.2e}"
              f" max {row['centroid_error_d0_max']:.2e} d0; "
              f"{row['accepted_per_env_step']:.1f} steps / env step; "
              f"single {row['env_steps_per_s']:.0f}/s, N={args.num_envs} "
              f"{row['vector_env_steps_per_s']:.0f}/s; r/E {row['audit_min_rel']:+.1e} .. "
              f"{row['audit_max_rel']:+.1e}", flush=True)
    if args.plot:
        plot(load(args.out), args.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
