"""The lane kernels compile to packed double instructions, for a fixed CPU target.

LLVM's choice to vectorize a loop depends on the CPU it compiles for (its cost model and
features), so counting the host's instructions would make the test pass or fail with the
machine.  Each target here is named in full (``NUMBA_CPU_NAME`` and
``NUMBA_CPU_FEATURES``) and compiled in a subprocess with its own empty cache; the code is
only inspected, never run, so any x86-64 host can compile for any target.  A branch or a
call left in a lane loop (see lanes.py), or an alias the compiler cannot rule out, would
leave the loop scalar silently: that is what this catches.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest

from tests.physics.cpu_targets import TARGETS

pytestmark = pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64"),
                                reason="counts x86 vector instructions")

F64 = "float64[::1]"
W8 = "UniTuple(int64, 8)"  # the lanes' width token (solver/block.py)
ND5 = "UniTuple(int64, 5)"  # a soft body's coordinates token
PLANE = "UniTuple(int64, 2)"  # the plane body's kind token (solver/bodies.py)
# (module, kernel, signature) of every lane kernel
KERNELS = [
    ("lanes", "_rhs_couple", f"({F64},)"),
    ("lanes", "_rhs_prescribed", f"({F64},)"),
    ("lanes", "_rhs_frozen", f"({F64},)"),
    ("lanes", "_geometry", f"({F64},)"),
    ("lanes", "_energy_prescribed", f"({F64},)"),
    ("lanes", "_energy_shape", f"({F64},)"),
    ("step_phases", "factor_step_matrix", f"({W8}, {ND5}, {F64})"),
    ("step_phases", "admissible", f"({W8}, {PLANE}, {F64})"),
    ("step_phases", "stage_increment", f"({W8}, {PLANE}, {ND5}, {F64}, int64)"),
    ("step_phases", "stage_value", f"({W8}, {PLANE}, {F64}, int64)"),
    ("step_phases", "error_estimate", f"({W8}, {PLANE}, {F64}, float64, boolean)"),
    ("lane_jacobian", "_frame", f"({F64},)"),
    ("lane_jacobian", "_circle3", f"({F64}, int64)"),
    ("lane_jacobian", "_columns", f"({F64}, int64, int64, int64, int64)"),
    ("step_phases", "assemble_jacobian", f"({W8}, {ND5}, {F64})"),
]
# (target, kernel) that LLVM's cost model leaves scalar: stage_value for haswell (0
# packed against 186 scalar instructions) is packed for skylake-avx512, where masked
# stores are cheap; its lanes then run scalar on such a CPU, with the same results
SCALAR_ON = {("haswell", "stage_value")}

_COUNT = """
import importlib, json, sys
from numba import njit
packed_ops = ("vmul", "vadd", "vsub", "vdiv", "vblendv", "vmax", "vand", "vcmp")
scalar_ops = ("vmul", "vadd", "vsub", "vdiv", "vmax")
out = {}
for module, name, signature in json.loads(sys.argv[1]):
    layer = "solver" if module == "step_phases" else "speed"
    kernel = getattr(importlib.import_module(f"contractile_gym.physics.{layer}.{module}"), name)
    fresh = njit(error_model="numpy")(kernel.py_func)
    fresh.compile(signature)
    asm = "".join(fresh.inspect_asm().values())
    out[name] = [sum(asm.count(op + "pd") for op in packed_ops),
                 sum(asm.count(op + "sd") for op in scalar_ops)]
print(json.dumps(out))
"""


def count_instructions(target: str, tmp_path_factory) -> dict[str, list[int]]:
    """{kernel: [packed, scalar] double instructions} compiled for ``target``."""
    env = {**os.environ, "NUMBA_CPU_NAME": target, "NUMBA_CPU_FEATURES": TARGETS[target],
           "NUMBA_CACHE_DIR": str(tmp_path_factory.mktemp(f"numba-{target}")),
           "CONTRACTILE_GYM_COMPILE_AHEAD": "0"}
    done = subprocess.run([sys.executable, "-c", _COUNT, json.dumps(KERNELS)], env=env,
                          capture_output=True, text=True, timeout=900, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module", params=["haswell", "skylake-avx512"])
def counts(request, tmp_path_factory):
    return request.param, count_instructions(request.param, tmp_path_factory)


def test_the_lane_kernels_compile_to_packed_code(counts):
    target, got = counts
    assert set(got) == {name for _, name, _ in KERNELS}
    for name, (packed, scalar) in got.items():
        if (target, name) in SCALAR_ON:
            continue
        assert packed > 4 * scalar, (target, name, packed, scalar)

