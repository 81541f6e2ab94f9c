"""CPU targets the tests compile the core for (``NUMBA_CPU_NAME`` and
``NUMBA_CPU_FEATURES``): named in full, so that the code does not depend on the host."""

_BASE = ("+64bit,+sse,+sse2,+sse3,+ssse3,+sse4.1,+sse4.2,+popcnt,+cx16,+xsave,+avx,+avx2,"
         "+fma,+f16c,+bmi,+bmi2,+lzcnt,+movbe")
TARGETS = {
    "x86-64": "+64bit,+sse,+sse2,+cx16",  # the baseline every x86-64 CPU runs
    "haswell": _BASE,  # AVX2 and FMA, no AVX-512: the AMD Zen machines' instruction set
    "skylake-avx512": _BASE + ",+avx512f,+avx512dq,+avx512bw,+avx512vl,+avx512cd",
}
# the Linux flag a host needs to run each target's code
NEEDS = {"haswell": "avx2", "skylake-avx512": "avx512f"}
