"""Serial and parallel kernel variants keep separate disk caches.

numba keys a cached function by module, name and line, not by ``parallel``; two
dispatchers of one Python function loaded whichever variant compiled first. The
probe records which numba thread ran each iteration of a prange loop, in two fresh
processes sharing one cache directory that call the variants in opposite orders (so
the second process loads both from disk).
"""

import os
import subprocess
import sys
import textwrap

import numba
import pytest

PROBE = textwrap.dedent("""
    import sys
    import numba as nb
    import numpy as np
    sys.path.insert(0, sys.argv[2])
    from probe_kernels import serial, parallel
    nb.get_num_threads()  # starts the thread pool, which get_thread_id reads
    ids = {}
    for name in sys.argv[1].split(","):
        out = np.full(4096, -1, np.int64)
        (serial if name == "serial" else parallel)(out)
        ids[name] = sorted(set(out.tolist()))
    print(ids)
""")

KERNELS = textwrap.dedent("""
    import numba as nb
    from dem.jit import serial_and_parallel

    def _probe(out):
        for i in nb.prange(out.shape[0]):
            s = 0.0
            for k in range(2000):
                s += (i + k) * 1e-9
            out[i] = nb.get_thread_id() + (0 if s >= 0 else 1)

    serial, parallel = serial_and_parallel(_probe)
""")


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_variants_do_not_share_a_cache(tmp_path):
    (tmp_path / "probe_kernels.py").write_text(KERNELS)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), NUMBA_NUM_THREADS="2")
    results = []
    for order in ("serial,parallel", "parallel,serial", "serial,parallel"):
        out = subprocess.run([sys.executable, "-c", PROBE, order, str(tmp_path)], env=env,
                             capture_output=True, text=True, check=True)
        results.append(eval(out.stdout.strip()))
    for ids in results:
        assert ids["serial"] == [0]  # one thread ran every iteration
        assert len(ids["parallel"]) == 2  # both threads took part
    cached = sorted(p.name for p in (tmp_path / "cache").rglob("*.nbi"))
    assert any("__serial" in n for n in cached) and any("__parallel" in n for n in cached)
