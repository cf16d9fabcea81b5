"""512-bit vectors where the processor has them: when ``import dem`` allows them, how to
opt out, and that the results do not change by a bit."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import llvmlite.binding as llvm
import pytest

from dem.vector_width import THROTTLING

WIDE_OK = ("+avx512f" in llvm.get_host_cpu_features().flatten().split(",")
           and llvm.get_host_cpu_name() not in THROTTLING)

PROBE = textwrap.dedent("""
    import json, sys
    import numpy as np
    import dem
    from numba.core import config
    from dem.structures import line

    from numba.core.registry import cpu_target

    # what numba's code generator compiles for (its cache key holds the same)
    out = {"features": config.CPU_FEATURES,
           "codegen": cpu_target.target_context.codegen().magic_tuple()[2]}
    if len(sys.argv) > 1:  # a bent cantilever of co-rotational TBBM bonds, 2,000 steps
        s = line(41, 1.0)
        st = dem.ParticleState(s.positions, radius=0.0125, density=7850)
        sim = dem.Simulation(st, dt=2e-7)
        sim.add_bonds(*s.bonds["line"], dem.TimoshenkoBond(E=2e11, nu=0.3, radius=0.0125))
        sim.fix(0, "all")
        sim.add_load(40, force=(0.0, 300.0, 100.0), moment=(5.0, 0.0, 0.0))
        sim.run(2000)
        out["pos"] = st.pos.tobytes().hex()
        out["quat"] = st.quat.tobytes().hex()
    print(json.dumps(out))
""")


def _probe(env_extra: dict, run: bool = False) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("DEM_VECTOR_WIDTH", "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES")}
    env.update(env_extra)
    args = [sys.executable, "-c", PROBE] + (["run"] if run else [])
    p = subprocess.run(args, capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_import_sets_wide_vectors_only_where_safe_and_not_asked_otherwise():
    got = _probe({})
    if WIDE_OK:
        assert got["features"].endswith(",-prefer-256-bit")
        assert "+avx512f" in got["features"]
        assert got["codegen"] == got["features"]
    else:
        assert got["features"] is None
        assert "-prefer-256-bit" not in got["codegen"]
    assert _probe({"DEM_VECTOR_WIDTH": "256"})["features"] is None
    mine = "+sse2,+avx"
    assert _probe({"NUMBA_CPU_FEATURES": mine})["features"] == mine


def test_numba_used_before_dem_keeps_its_settings():
    code = ("import numba; numba.njit(lambda x: x + 1)(1); import dem; "
            "from numba.core import config; print(repr(config.CPU_FEATURES))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=300, env={k: v for k, v in os.environ.items()
                                         if k != "DEM_VECTOR_WIDTH"})
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stdout.strip().splitlines()[-1] == "None"


@pytest.mark.skipif(not WIDE_OK, reason="the processor has no AVX-512 that runs at full clock")
def test_wide_vectors_change_no_bit():
    wide = _probe({}, run=True)
    narrow = _probe({"DEM_VECTOR_WIDTH": "256"}, run=True)
    assert wide["features"] and narrow["features"] is None
    assert wide["pos"] == narrow["pos"] and wide["quat"] == narrow["quat"]
