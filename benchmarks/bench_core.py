"""Benchmark of the compiled physics core (contractile_gym.physics).

What is measured (each timing is the best of ``--repeats`` runs):

1. Throughput of the soft contractile disk crawling as in the paper's Fig. 9, for
   N = 1, 64 and 1024 bodies in one BodyBatch.  One control step is one
   ``batch.advance(control_dt)`` plus one ``batch.observe()``, as an environment does.
   The kernels are compiled and the first ``--warmup`` simulated seconds are run
   untimed; the state after the warm-up is saved and restored before every timed
   repeat, so each repeat integrates exactly the same stretch of motion.  Reported:
   simulated s per wall s, control steps per wall s and (for N > 1) body-s per wall s.
   For N > 1 every body gets a slightly different initial clearance and drive phase.
2. Integrator statistics of those runs: accepted / rejected steps per simulated second
   (per body, from ``batch.counters``) and the energy-balance residual relative to the
   energy scale of the run, from t = 0 to the end of the timed run:

       residual = (K+U+Phi+W)(t) - (K+U+Phi+W)(0) - (work - work0) + (diss - diss0)
       scale    = max_t max(K + |U-U0| + Phi + |W-W0|, |work - work0|, diss - diss0)

3. Start-up cost: a fresh ``python`` subprocess that imports the package, builds a
   1-body batch and advances it 0.02 s, with NUMBA_CACHE_DIR pointing at an empty
   temporary directory (cold cache: everything is compiled) and then again in the same
   directory (warm cache: everything is loaded from the cache); and, in another empty
   directory, what a new user of the envs waits for: import, the first
   ``gym.make("ContractileCrawl-v0")``, reset and step, cold then warm.
4. Reference: a rigid disk as in Fig. 4 right (dropped from 0.15 m at 5 m/s, impact
   damping and viscous friction), N = 1 for ``--rigid-seconds`` from t = 0.

Usage::

    python benchmarks/bench_core.py            # table (rich if installed)
    python benchmarks/bench_core.py --json     # only a JSON object on stdout
    python benchmarks/bench_core.py --quick    # short runs, for a smoke test
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from contractile_gym import paper
from contractile_gym.physics.batch import DEFAULT_TOL, BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.solver.integrator import (
    COUNT_ACCEPTED,
    COUNT_ENERGY_LIMITED,
    COUNT_ENERGY_REJECTED,
    COUNT_REJECTED,
)
from contractile_gym.threads import add_threads_argument, set_threads

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

TARGETS = {
    "n1_sim_per_wall": 250.0,  # simulated s per wall s, N = 1
    "n1024_body_per_wall": 1000.0,  # body-s per wall s, N = 1024
    "cold_start_s": 60.0,  # import + first advance, empty cache
    "warm_start_s": 3.0,  # import + first advance, warm cache
    "env_cold_start_s": 20.0,  # first gym.make + reset + step of the crawl env, empty cache
    "env_warm_start_s": 2.0,  # the same, warm cache
}


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- models
def fig9_batch(n: int, tol: float) -> BodyBatch:
    """N Fig. 9 disks; for N > 1 clearance and drive phase are spread slightly."""
    models, states = [], []
    for i in range(n):
        u = i / (n - 1) - 0.5 if n > 1 else 0.0  # in [-0.5, 0.5]
        model, state = paper.fig9_crawler(phase=0.05 * u,
                                          clearance=paper.FIG9_CLEARANCE * (1.0 + 0.05 * u))
        models.append(model)
        states.append(state)
    return BodyBatch(models, np.stack(states), tol=tol)


def fig4_rigid_batch(tol: float) -> BodyBatch:
    """Rigid disk of Fig. 4 right: impact damping + viscous friction, thrown at 5 m/s."""
    model, state = paper.fig4_friction_disk()
    return BodyBatch([model], state[None], tol=tol)


# --------------------------------------------------------------------------- helpers
def snapshot(batch: BodyBatch) -> dict[str, np.ndarray]:
    keys = ("state", "t", "h", "status", "counters", "jac_smooth", "jac_age")
    return {k: getattr(batch, k).copy() for k in keys}


def restore(batch: BodyBatch, snap: dict[str, np.ndarray]) -> None:
    for k, v in snap.items():
        getattr(batch, k)[...] = v


def energy_residual(rows: np.ndarray) -> dict[str, float]:
    """Energy-balance residual of observation rows (T, N, NO), relative to the scale.

    Returns the worst body's max |residual| / scale and final |residual| / scale.
    """
    k, u, phi, w = (rows[..., c] for c in (layout.O_KINETIC, layout.O_GRAVITY, layout.O_ELASTIC,
                                           layout.O_CONTACT))
    work = rows[..., layout.O_WORK] - rows[0, :, layout.O_WORK]
    diss = rows[..., layout.O_DISSIPATED] - rows[0, :, layout.O_DISSIPATED]
    mech = k + u + phi + w
    res = (mech - mech[0]) - work + diss
    scale = np.max(np.maximum.reduce([k + np.abs(u - u[0]) + phi + np.abs(w - w[0]),
                                      np.abs(work), diss]), axis=0)
    rel = np.abs(res) / scale
    return {"max_rel": float(np.max(rel)), "final_rel": float(np.max(rel[-1])),
            "scale_J": float(np.min(scale))}


@dataclass
class Throughput:
    name: str
    n: int
    sim_seconds: float
    warmup_seconds: float
    control_dt: float
    wall_s: list[float] = field(default_factory=list)  # per repeat
    advance_s_all: list[float] = field(default_factory=list)  # per repeat
    observe_s_all: list[float] = field(default_factory=list)  # per repeat
    advance_s: float = 0.0  # of the best repeat
    observe_s: float = 0.0
    accepted: int = 0  # summed over bodies, timed run
    rejected: int = 0
    energy_limited: int = 0  # accepted steps whose next size the energy test set
    energy_rejected: int = 0  # rejections by the energy test alone
    energy: dict[str, float] = field(default_factory=dict)

    @property
    def best_wall(self) -> float:
        return min(self.wall_s)

    def as_dict(self) -> dict:
        steps = round(self.sim_seconds / self.control_dt)
        body_sim = self.n * self.sim_seconds
        return {
            "name": self.name, "n_bodies": self.n, "sim_seconds": self.sim_seconds,
            "warmup_seconds": self.warmup_seconds, "control_dt": self.control_dt,
            "wall_s_best": self.best_wall, "wall_s_all": self.wall_s,
            "advance_s": self.advance_s, "observe_s": self.observe_s,
            "advance_s_all": self.advance_s_all, "observe_s_all": self.observe_s_all,
            "sim_s_per_wall_s": self.sim_seconds / self.best_wall,
            "body_s_per_wall_s": body_sim / self.best_wall,
            "control_steps_per_wall_s": steps / self.best_wall,
            "accepted_per_sim_s": self.accepted / body_sim,
            "rejected_per_sim_s": self.rejected / body_sim,
            "energy_limited_share": self.energy_limited / max(self.accepted, 1),
            "energy_rejected_share": self.energy_rejected / max(self.rejected, 1),
            "us_per_accepted_step": 1e6 * self.advance_s / max(self.accepted, 1),
            "energy_residual": self.energy,
        }


# --------------------------------------------------------------------------- measurements
def measure_throughput(name: str, make_batch, n_bodies: int, sim_seconds: float,
                       warmup_seconds: float, control_dt: float, repeats: int
                       ) -> Throughput:
    """Time control steps (advance + observe) of a batch; best of ``repeats``."""
    # compile (or load from cache) the kernels this batch size uses, on a throw-away batch
    scratch = make_batch()
    scratch.advance(control_dt)
    scratch.observe()

    batch = make_batch()
    rows = [batch.observe()]
    n_warm = round(warmup_seconds / control_dt)
    for _ in range(n_warm):
        batch.advance(control_dt)
        rows.append(batch.observe())
    snap = snapshot(batch)
    warm_rows = rows

    res = Throughput(name, n_bodies, sim_seconds, warmup_seconds, control_dt)
    n_steps = round(sim_seconds / control_dt)
    clock = time.perf_counter
    for _ in range(repeats):
        restore(batch, snap)
        c0 = batch.counters.sum(axis=0).copy()
        rows = []
        t_adv = t_obs = 0.0
        start = clock()
        for _ in range(n_steps):
            a = clock()
            batch.advance(control_dt)
            b = clock()
            rows.append(batch.observe())
            t_obs += clock() - b
            t_adv += b - a
        wall = clock() - start
        if not res.wall_s or wall < res.best_wall:
            res.advance_s, res.observe_s = t_adv, t_obs
        res.wall_s.append(wall)
        res.advance_s_all.append(t_adv)
        res.observe_s_all.append(t_obs)
        counts = batch.counters.sum(axis=0) - c0
        res.accepted, res.rejected = int(counts[COUNT_ACCEPTED]), int(counts[COUNT_REJECTED])
        res.energy_limited = int(counts[COUNT_ENERGY_LIMITED])
        res.energy_rejected = int(counts[COUNT_ENERGY_REJECTED])
    res.energy = energy_residual(np.stack(warm_rows + rows))
    return res


COMPILE_SNIPPET = textwrap.dedent("""
    import time; t = time.perf_counter()
    import json
    import numpy as np
    from contractile_gym.paper import fig9_crawler
    from contractile_gym.physics.batch import BodyBatch
    t_import = time.perf_counter() - t
    m, s = fig9_crawler()
    t1 = time.perf_counter()
    batch = BodyBatch([m], s[None]); batch.advance(0.02)
    t_advance = time.perf_counter() - t1
    t_start = time.perf_counter() - t
    t1 = time.perf_counter()
    batch.observe()
    t_observe = time.perf_counter() - t1
    t1 = time.perf_counter()
    b8 = BodyBatch([m] * 8, np.stack([s] * 8)); b8.advance(0.02)
    t_parallel = time.perf_counter() - t1
    print(json.dumps(dict(import_s=t_import, advance_s=t_advance, start_s=t_start,
                          observe_s=t_observe, parallel_advance_s=t_parallel,
                          total_s=time.perf_counter() - t)))
""")


# what a new user of the envs waits for: the first gym.make, reset and step
ENV_SNIPPET = textwrap.dedent("""
    import time; t = time.perf_counter()
    import json
    import gymnasium as gym
    import contractile_gym
    env = gym.make("ContractileCrawl-v0")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    print(json.dumps(dict(start_s=time.perf_counter() - t)))
""")


# the first native vector env of 64: its first step, and when its batch steps in lanes
# (until their kernel is cached it steps with the threaded scalar one: batch.py)
VECTOR_ENV_SNIPPET = textwrap.dedent("""
    import time; t = time.perf_counter()
    import json
    import gymnasium as gym
    import contractile_gym
    from contractile_gym.physics.speed import compile_ahead
    env = gym.make_vec("ContractileCrawl-v0", 64, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    start = time.perf_counter() - t
    while compile_ahead.busy("advance_lanes") and time.perf_counter() - t < 300:
        env.step(env.action_space.sample())
    print(json.dumps(dict(start_s=start, lanes_s=time.perf_counter() - t)))
""")


def run_snippet(cache_dir: str, snippet: str = COMPILE_SNIPPET) -> dict[str, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", snippet], env=env, cwd=REPO_ROOT,
                         capture_output=True, text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["process_s"] = time.perf_counter() - t
    return result


def measure_vector_start(repeats: int) -> dict[str, list[float]]:
    """Cold and warm start of the first native vector env of 64 (VECTOR_ENV_SNIPPET)."""
    out: dict[str, list[float]] = {"cold_start_s_all": [], "cold_lanes_s_all": [],
                                   "warm_start_s_all": []}
    for _ in range(repeats):
        cache = tempfile.mkdtemp(prefix="bench_numba_cache_")
        try:
            cold = run_snippet(cache, VECTOR_ENV_SNIPPET)
            out["cold_start_s_all"].append(cold["start_s"])
            out["cold_lanes_s_all"].append(cold["lanes_s"])
            out["warm_start_s_all"].append(run_snippet(cache, VECTOR_ENV_SNIPPET)["start_s"])
        finally:
            shutil.rmtree(cache, ignore_errors=True)
    return out


def measure_compile(repeats: int) -> dict[str, dict[str, float]]:
    """Cold (empty NUMBA_CACHE_DIR) and warm (same dir, second run) start-up, best of N.

    start_s = import + build a 1-body batch + first advance(0.02) (the target);
    observe_s / parallel_advance_s are the extra first calls an environment makes
    (observe, and advance_parallel, the threaded kernel, timed on a batch of 8).
    """
    cold, warm, env_cold, env_warm = [], [], [], []
    for _ in range(repeats):
        for snippet, c, w in ((COMPILE_SNIPPET, cold, warm), (ENV_SNIPPET, env_cold, env_warm)):
            cache = tempfile.mkdtemp(prefix="bench_numba_cache_")
            try:
                c.append(run_snippet(cache, snippet))
                w.append(run_snippet(cache, snippet))
            finally:
                shutil.rmtree(cache, ignore_errors=True)
    def best(runs):
        return min(runs, key=lambda r: r["start_s"])

    return {"cold": best(cold), "warm": best(warm), "cold_all": cold, "warm_all": warm,
            "cold_start_s_all": [r["start_s"] for r in cold],
            "warm_start_s_all": [r["start_s"] for r in warm],
            "env_cold_start_s_all": [r["start_s"] for r in env_cold],
            "env_warm_start_s_all": [r["start_s"] for r in env_warm]}


# --------------------------------------------------------------------------- report
def verdict(value: float, target: float, smaller_is_better: bool = False) -> str:
    ok = value < target if smaller_is_better else value >= target
    return "PASS" if ok else "MISS"


def build_rows(results: dict) -> list[tuple[str, str, str, str]]:
    """(measurement, value, target, verdict) rows of the summary table."""
    rows = []
    for key, r in results["throughput"].items():
        n = r["n_bodies"]
        label = f"{r['name']}: N={n}, {r['sim_seconds']:g} s sim"
        target = verdict_s = ""
        if key == "fig9_n1":
            target = f">= {TARGETS['n1_sim_per_wall']:g}"
            verdict_s = verdict(r["sim_s_per_wall_s"], TARGETS["n1_sim_per_wall"])
        if key == "fig9_n1024":
            target = f">= {TARGETS['n1024_body_per_wall']:g}"
            verdict_s = verdict(r["body_s_per_wall_s"], TARGETS["n1024_body_per_wall"])
        if n == 1:
            rows.append((f"{label}: sim-s / wall-s", f"{r['sim_s_per_wall_s']:.1f}", target,
                         verdict_s))
        else:
            rows.append((f"{label}: body-s / wall-s", f"{r['body_s_per_wall_s']:.1f}", target,
                         verdict_s))
            rows.append((f"{label}: sim-s / wall-s (batch clock)",
                         f"{r['sim_s_per_wall_s']:.3f}", "", ""))
        rows.append((f"   control steps / wall-s (advance+observe, dt={r['control_dt']:g})",
                     f"{r['control_steps_per_wall_s']:.1f}", "", ""))
        rows.append(("   wall: best / all repeats [s]",
                     f"{r['wall_s_best']:.3f} / " + ", ".join(f"{w:.3f}" for w in r["wall_s_all"]),
                     "", ""))
        steps = round(r["sim_seconds"] / r["control_dt"])
        share = r["observe_s"] / (r["advance_s"] + r["observe_s"])
        rows.append(("   time in advance / observe [s]",
                     f"{r['advance_s']:.3f} / {r['observe_s']:.4f} ({100 * share:.1f}% observe)",
                     "", ""))
        rows.append(("   per control step: advance / observe [ms]",
                     f"{1e3 * r['advance_s'] / steps:.3f} / {1e3 * r['observe_s'] / steps:.3f}",
                     "", ""))
        rows.append(("   accepted / rejected steps per sim-s (per body)",
                     f"{r['accepted_per_sim_s']:.0f} / {r['rejected_per_sim_s']:.0f}", "", ""))
        rows.append(("   of them set / rejected by the energy test",
                     f"{r['energy_limited_share']:.0%} / {r['energy_rejected_share']:.0%}", "", ""))
        rows.append(("   wall per accepted step [us]", f"{r['us_per_accepted_step']:.2f}",
                     "", ""))
        e = r["energy_residual"]
        rows.append(("   energy residual / scale: max, final (worst body)",
                     f"{e['max_rel']:.2e}, {e['final_rel']:.2e}", "", ""))
    c = results.get("compile")
    if c:
        for kind, tkey in (("cold", "cold_start_s"), ("warm", "warm_start_s")):
            r = c[kind]
            rows.append((f"{kind} cache: import + build + 1-body advance(0.02) [s]",
                         f"{r['start_s']:.2f}", f"< {TARGETS[tkey]:g}",
                         verdict(r["start_s"], TARGETS[tkey], smaller_is_better=True)))
            rows.append(("   import / first advance [s]",
                         f"{r['import_s']:.2f} / {r['advance_s']:.2f}", "", ""))
            rows.append(("   + first observe / first 8-body (parallel) advance [s]",
                         f"{r['observe_s']:.2f} / {r['parallel_advance_s']:.2f}", "", ""))
            rows.append(("   whole process incl. interpreter start [s]",
                         f"{r['process_s']:.2f}", "", ""))
            rows.append(("   start-up, all repeats [s]",
                         ", ".join(f"{v:.2f}" for v in c[f"{kind}_start_s_all"]), "", ""))
            if f"env_{kind}_start_s_all" in c:
                best = min(c[f"env_{kind}_start_s_all"])
                target = TARGETS[f"env_{kind}_start_s"]
                rows.append((f"{kind} cache: gym.make + reset + step (crawl env) [s]",
                             f"{best:.2f}", f"<= {target:g}",
                             verdict(best, target + 1e-9, smaller_is_better=True)))
                rows.append(("   all repeats [s]",
                             ", ".join(f"{v:.2f}" for v in c[f"env_{kind}_start_s_all"]),
                             "", ""))
    v = results.get("vector_start")
    if v:
        for label, key in (("cold cache: native vector env of 64, first step [s]",
                            "cold_start_s_all"),
                           ("   ... steps in lanes from [s]", "cold_lanes_s_all"),
                           ("warm cache: native vector env of 64, first step [s]",
                            "warm_start_s_all")):
            rows.append((label, ", ".join(f"{x:.2f}" for x in v[key]), "", ""))
    return rows


def print_table(results: dict) -> None:
    rows = build_rows(results)
    env = results["environment"]
    head = (f"contractile_gym core benchmark - tol={results['tol']:g}, "
            f"numba {env['numba']} ({env['numba_threads']} threads), numpy {env['numpy']}, "
            f"{env['cpu_count']} CPUs, {env['platform']}")
    try:
        from rich.console import Console
        from rich.markup import escape
        from rich.table import Table
    except ImportError:
        print(head)
        w = max(len(r[0]) for r in rows)
        for r in rows:
            print(f"{r[0]:<{w}}  {r[1]:>28}  {r[2]:>8}  {r[3]}")
        return
    table = Table(title=escape(head), show_lines=False)
    for col, just in (("measurement", "left"), ("value", "right"), ("target", "right"),
                      ("", "center")):
        table.add_column(col, justify=just)
    for r in rows:
        style = {"PASS": "green", "MISS": "red"}.get(r[3])
        table.add_row(escape(r[0]), escape(r[1]), escape(r[2]),
                      f"[{style}]{r[3]}[/]" if style else r[3])
    console = Console()
    if not console.is_terminal:
        console = Console(width=140)
    console.print(table)


# --------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tol", type=float, default=DEFAULT_TOL, help="integrator tolerance")
    ap.add_argument("--control-dt", type=float, default=0.02, help="advance() per control step")
    ap.add_argument("--warmup", type=float, default=0.5, help="untimed sim seconds (Fig. 9)")
    ap.add_argument("--sim-seconds-1", type=float, default=4.0, help="timed sim s, N=1")
    ap.add_argument("--sim-seconds-64", type=float, default=1.0, help="timed sim s, N=64")
    ap.add_argument("--sim-seconds-1024", type=float, default=0.25, help="timed sim s, N=1024")
    ap.add_argument("--rigid-seconds", type=float, default=2.0, help="timed sim s, rigid disk")
    ap.add_argument("--repeats", type=int, default=3, help="report the best of this many")
    add_threads_argument(ap)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024],
                    help="batch sizes of the Fig. 9 runs")
    ap.add_argument("--no-compile", action="store_true", help="skip the cold/warm start runs")
    ap.add_argument("--no-rigid", action="store_true", help="skip the rigid Fig. 4 run")
    ap.add_argument("--vector-start", action="store_true",
                    help="also the cold / warm start of a native vector env of 64 (~1 min each)")
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: 10x shorter runs, 1 repeat")
    ap.add_argument("--json", action="store_true", help="print only a JSON object on stdout")
    ap.add_argument("--save", metavar="PATH", help="also write the JSON object to PATH")
    args = ap.parse_args(argv)

    set_threads(args.threads)  # numba and torch; default: every available core
    scale = 0.1 if args.quick else 1.0
    repeats = 1 if args.quick else args.repeats
    sim_seconds = {1: args.sim_seconds_1, 64: args.sim_seconds_64,
                   1024: args.sim_seconds_1024}

    results: dict = {
        "tol": args.tol,
        "targets": TARGETS,
        "repeats": repeats,
        "environment": {
            "numba": numba.__version__, "numpy": np.__version__,
            "python": platform.python_version(), "cpu_count": os.cpu_count(),
            "numba_threads": numba.get_num_threads(),
            "numba_threading_layer": None,
            "platform": platform.platform(), "machine": platform.machine(),
            "processor": platform.processor(), "node": platform.node(),
        },
        "throughput": {},
    }
    log(f"tolerance {args.tol:g}, numba threads {numba.get_num_threads()}")
    for n in args.sizes:
        sims = sim_seconds.get(n, args.sim_seconds_64) * scale
        log(f"Fig. 9 soft disk, N={n}: warm-up {args.warmup * scale:g} s, "
            f"timing {sims:g} s x {repeats}")
        r = measure_throughput("Fig. 9 soft disk", lambda n=n: fig9_batch(n, args.tol), n,
                               sims, args.warmup * scale, args.control_dt, repeats)
        results["throughput"][f"fig9_n{n}"] = r.as_dict()
        if n > 1 and results["environment"]["numba_threading_layer"] is None:
            try:
                results["environment"]["numba_threading_layer"] = numba.threading_layer()
            except ValueError:
                pass
    if not args.no_rigid:
        sims = args.rigid_seconds * scale
        log(f"Fig. 4 rigid disk, N=1: timing {sims:g} s x {repeats}")
        r = measure_throughput("Fig. 4 rigid disk", lambda: fig4_rigid_batch(args.tol), 1,
                               sims, 0.0, args.control_dt, repeats)
        results["throughput"]["fig4_rigid_n1"] = r.as_dict()
    if not args.no_compile:
        log(f"start-up: cold and warm numba cache x {repeats} (subprocesses)")
        results["compile"] = measure_compile(repeats)
    if args.vector_start:
        log(f"start-up of a native vector env of 64: cold and warm x {repeats}")
        results["vector_start"] = measure_vector_start(repeats)

    tp = results["throughput"]
    results["verdicts"] = {}
    if "fig9_n1" in tp:
        results["verdicts"]["n1_sim_per_wall"] = verdict(tp["fig9_n1"]["sim_s_per_wall_s"],
                                                         TARGETS["n1_sim_per_wall"])
    if "fig9_n1024" in tp:
        results["verdicts"]["n1024_body_per_wall"] = verdict(
            tp["fig9_n1024"]["body_s_per_wall_s"], TARGETS["n1024_body_per_wall"])
    if "compile" in results:
        for kind in ("cold", "warm"):
            key = f"{kind}_start_s"
            results["verdicts"][key] = verdict(results["compile"][kind]["start_s"],
                                               TARGETS[key], smaller_is_better=True)
            results["verdicts"][f"env_{key}"] = verdict(
                min(results["compile"][f"env_{kind}_start_s_all"]),
                TARGETS[f"env_{key}"] + 1e-9, smaller_is_better=True)

    if args.save:
        with open(args.save, "w") as fh:
            json.dump(results, fh, indent=2)
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        print_table(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
