"""Let LLVM compile loops to 512-bit vectors where the processor runs them at full speed.

LLVM's tuning for Intel processors with AVX-512 prefers 256-bit vectors, because on the
first of them (Skylake-SP, Cascade Lake, Cooper Lake) 512-bit instructions lower the
clock. From Ice Lake on they do not, and the TBBM fast pass, whose arithmetic loop is
bound by the latency of one bond's chain of operations, does more bonds per chain with
wider vectors (the vector_width section of ``benchmarks/run.py`` times both widths;
``benchmarks/results.md`` has the figures). The results are the same to the last bit: the
loop has no reduction, so the vector width changes which bonds share an instruction, not
an operation.

:func:`prefer_wide_vectors` adds ``-prefer-256-bit`` to the features numba compiles for.
``import dem`` calls it; it does nothing when ``DEM_VECTOR_WIDTH=256`` is set, when the
numba processor settings (``NUMBA_CPU_NAME``, ``NUMBA_CPU_FEATURES``) are set, or when the
processor has no AVX-512 or is one of those that slow down with it. numba reads the
setting when it compiles its first function, so a process that compiled with numba
before importing ``dem`` keeps 256-bit vectors (the setting is then left alone). numba
keys its cache by the features, so entries compiled either way do not mix.
"""

from __future__ import annotations

import os

#: processors LLVM knows as AVX-512 ones that lower their clock under 512-bit instructions
THROTTLING = ("skylake-avx512", "cascadelake", "cooperlake")


def prefer_wide_vectors() -> bool:
    """Allow 512-bit vectors for numba if it is safe and wanted; True if set now."""
    if os.environ.get("DEM_VECTOR_WIDTH", "").strip() == "256":
        return False
    if os.environ.get("NUMBA_CPU_NAME") or os.environ.get("NUMBA_CPU_FEATURES"):
        return False
    from numba.core import config

    if config.CPU_FEATURES is not None or config.CPU_NAME is not None:
        return False
    from numba.core.registry import cpu_target

    if "_toplevel_target_context" in vars(cpu_target):
        return False  # numba has compiled already: its code generator keeps its features
    import llvmlite.binding as llvm

    features = llvm.get_host_cpu_features().flatten()
    if "+avx512f" not in features.split(",") or llvm.get_host_cpu_name() in THROTTLING:
        return False
    config.CPU_FEATURES = features + ",-prefer-256-bit"
    return True
