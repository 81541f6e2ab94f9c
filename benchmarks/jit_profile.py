"""Where a stepping env spends its time, by compiled function (perf, with numba's names).

numba's machine code has no symbols that ``perf report`` can read, so this script runs
the workload in a child process, samples it with ``perf record``, and then asks ``gdb``,
attached to the same still-running child, for the function at every sampled address.
The shares are of all samples of the process (the Python and Gymnasium layer, NumPy,
libm and the OpenMP threads included); ``--group`` sums them into the named parts that
docs/speed_history.md discusses (reference counting, transcendental functions, threads).

    python benchmarks/jit_profile.py [--env ContractileCrawl-v0] [--num-envs 1]
        [--warmup 12] [--seconds 6] [--json F]

Needs ``perf`` (and the kernel's permission to sample: ``perf_event_paranoid`` <= 1 or
root) and ``gdb``; says so and exits 2 without them.  Linux only.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from collections import Counter

MAX_SECONDS = 120.0
MAX_NUM_ENVS = 4096

# numba's reference counting; libm's transcendental functions; OpenMP's worker threads
GROUPS = {
    "reference counting (NRT_incref / NRT_decref)": re.compile(r"^NRT_(incref|decref)$"),
    "libm (pow, exp, log, sin, cos, cosh, ...)": re.compile(r"^libm"),
    "OpenMP threads (libgomp)": re.compile(r"^libgomp"),
    "Python, NumPy, Gymnasium": re.compile(r"^(libpython|_multiarray|_dispatcher|_common|"
                                           r"_generator|_pcg64|_helperlib|_nrt_python)"),
}

WORKLOAD = textwrap.dedent("""
    import sys, time
    import gymnasium as gym
    import contractile_gym  # noqa: F401
    env_id, n, seconds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    if n == 1:
        env = gym.make(env_id)
    else:
        env = gym.make_vec(env_id, n, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    env.action_space.seed(0)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        out = env.step(env.action_space.sample())
        if n == 1 and (out[2] or out[3]):
            env.reset()
""")


def parse_samples(script: str) -> Counter:
    """``perf script -F ip,sym,dso`` output as sample counts by (address, symbol, object)."""
    counts: Counter = Counter()
    for line in script.splitlines():
        m = re.match(r"\s*([0-9a-f]+)\s+(.*?)\s+\((.*)\)\s*$", line)
        if m:
            ip, sym, obj = m.groups()
            if "perf-" in obj and obj.endswith(".map") or obj.startswith("[JIT]"):
                obj = "[JIT]"  # numba's machine code: no symbols (named by gdb below)
            counts[ip, sym, os.path.basename(obj)] += 1
    return counts


def function_name(gdb_line: str) -> str:
    """``NAME + OFFSET in section ...`` from gdb's ``info symbol``, as a short name."""
    name = gdb_line.split(" in section")[0]
    name = re.sub(r" \+ \d+$", "", name)
    name = re.sub(r"\[abi:.*", "", name)  # numba's mangled ABI tags and signature
    return name.replace("contractile_gym::physics::", "")


def aggregate(samples: Counter, jit_names: dict[str, str]) -> Counter:
    """Percent of the samples by function: JIT code by its gdb name, the rest by library
    (libm by function)."""
    out: Counter = Counter()
    total = sum(samples.values())
    for (ip, sym, obj), n in samples.items():
        if obj == "[JIT]":
            name = jit_names.get(ip, "unresolved JIT code")
        elif obj.startswith("libm"):
            name = f"libm:{sym}"
        else:
            name = obj.split(".so")[0].split(".cpython")[0]
        out[name] += 100.0 * n / total
    return out


def group(shares: Counter) -> dict[str, float]:
    totals = {name: 0.0 for name in GROUPS}
    for fn, pct in shares.items():
        for name, pattern in GROUPS.items():
            if pattern.search(fn):
                totals[name] += pct
                break
    return totals


def profile(env_id: str, num_envs: int, warmup: float, seconds: float) -> Counter:
    with tempfile.TemporaryDirectory() as tmp:
        script = os.path.join(tmp, "workload.py")
        with open(script, "w") as fh:
            fh.write(WORKLOAD)
        data = os.path.join(tmp, "perf.data")
        child = subprocess.Popen([sys.executable, script, env_id, str(num_envs),
                                  str(warmup + seconds + 30.0)])
        try:
            time.sleep(warmup)  # compiled (or loaded from the cache) and stepping
            if child.poll() is not None:
                raise RuntimeError(f"the workload exited early (code {child.returncode})")
            subprocess.run(["perf", "record", "-F", "2000", "-p", str(child.pid), "-o", data,
                            "--", "sleep", str(seconds)], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            script_out = subprocess.run(["perf", "script", "-i", data, "-F", "ip,sym,dso"],
                                        check=True, capture_output=True, text=True).stdout
            samples = parse_samples(script_out)
            addresses = sorted({ip for ip, _, obj in samples if obj == "[JIT]"})
            cmds = os.path.join(tmp, "cmds.gdb")
            with open(cmds, "w") as fh:
                fh.writelines(f"info symbol 0x{a}\n" for a in addresses)
            gdb = subprocess.run(["gdb", "-p", str(child.pid), "-batch", "-x", cmds],
                                 capture_output=True, text=True).stdout
        finally:
            child.send_signal(signal.SIGKILL)
            child.wait()
    lines = [ln for ln in gdb.splitlines() if " in section " in ln or "No symbol" in ln]
    if len(lines) != len(addresses):  # one answer per address, or the names would shift
        raise RuntimeError(f"gdb named {len(lines)} of {len(addresses)} addresses")
    names = {a: function_name(ln)
             for a, ln in zip(addresses, lines, strict=True) if " in section " in ln}
    return aggregate(samples, names)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default="ContractileCrawl-v0")
    ap.add_argument("--num-envs", type=int, default=1, help="1: gym.make; more: native vector env")
    ap.add_argument("--warmup", type=float, default=12.0, help="seconds before sampling starts")
    ap.add_argument("--seconds", type=float, default=6.0, help="seconds sampled")
    ap.add_argument("--top", type=int, default=25, help="functions listed")
    ap.add_argument("--json", help="write the shares here")
    args = ap.parse_args(argv)
    if not 1 <= args.num_envs <= MAX_NUM_ENVS:
        ap.error(f"--num-envs must be in 1..{MAX_NUM_ENVS}, got {args.num_envs}")
    for name in ("warmup", "seconds"):
        if not 0.0 < getattr(args, name) <= MAX_SECONDS:
            ap.error(f"--{name} must be in (0, {MAX_SECONDS:g}] s, got {getattr(args, name)}")
    missing = [tool for tool in ("perf", "gdb") if shutil.which(tool) is None]
    if missing or not sys.platform.startswith("linux"):
        print(f"jit_profile needs Linux with perf and gdb; missing: {missing or sys.platform}")
        return 2
    shares = profile(args.env, args.num_envs, args.warmup, args.seconds)
    resolved = 100.0 - shares.get("unresolved JIT code", 0.0)
    print(f"{args.env}, {args.num_envs} env(s): {resolved:.1f} % of the samples named")
    for fn, pct in shares.most_common(args.top):
        print(f"{pct:6.2f} %  {fn[:110]}")
    groups = group(shares)
    print()
    for name, pct in groups.items():
        print(f"{pct:6.2f} %  {name}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"env": args.env, "num_envs": args.num_envs, "seconds": args.seconds,
                       "shares_percent": dict(shares.most_common()),
                       "groups_percent": groups}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
