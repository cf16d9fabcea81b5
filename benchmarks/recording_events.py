"""The compression test's rerun recording on events against a fixed step period.

    python benchmarks/recording_events.py [OUT]

Runs case G's 50 x 100 mm specimen (seed 0) three times in one process: without a
recording, recording every 2000 steps, and on events (the default), and prints for
each the wall time, the frames, the frames between 0.9 f_c before the peak and 0.8 f_c
after it (read back from the .rrd with rerun's dataframe API) and the file size; then
the cost of one captured frame at the end of the run, light (what the peak is held as,
once per check on the rising branch) and with the bond lines, beside one step.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np


def frames_around_peak(path: Path) -> tuple[int, int, float]:
    """(frames, frames strictly between 0.9 f_c before the peak and 0.8 f_c after it,
    peak stress in MPa) of a compression recording."""
    from rerun.chunk import RrdReader

    store = RrdReader(path).store().stream().collect()
    t = store.reader(index="step", contents=["/series/stress_MPa"]).to_arrow_table()
    steps = np.array(t.column("step").to_pylist())
    stress = np.array([v[0] for v in t.column("/series/stress_MPa:Scalars:scalars")
                       .to_pylist()])
    order = np.argsort(steps)
    stress = stress[order]
    k = int(np.argmax(stress))
    fc = stress[k]
    before = np.flatnonzero(stress[:k] < 0.9 * fc)
    after = np.flatnonzero(stress[k:] < 0.8 * fc)
    lo = before[-1] if before.size else -1
    hi = k + after[0] if after.size else stress.size
    return stress.size, int(hi - lo - 1), float(fc)


def main(out: Path) -> None:
    from dem.lab import BondedMaterial, CompressionTest, StopCriteria
    from dem.lab.reference import default_cache
    from dem.lab.specimens import small_cylinder

    out.mkdir(parents=True, exist_ok=True)
    specimen = small_cylinder(seed=1, cache=default_cache())
    mat = BondedMaterial.reference(dt=2e-7)
    stop = StopCriteria(post_peak=0.6, max_strain=0.004)
    runs = {"no recording": {}, "every 2000 steps": {"record": out / "every.rrd",
                                                     "record_every": 2000},
            "on events": {"record": out / "events.rrd"}}
    print(f"{'schedule':<18}{'wall s':>8}{'frames':>8}{'in window':>11}{'MB':>7}")
    for name, kw in runs.items():
        test = CompressionTest(specimen, mat, **kw)
        t0 = time.perf_counter()
        test.run(stop)
        wall = time.perf_counter() - t0
        if "record" in kw:
            frames, window, _ = frames_around_peak(kw["record"])
            size = f"{kw['record'].stat().st_size / 1e6:7.2f}"
        else:
            frames, window, size = 0, 0, f"{'-':>7}"
        print(f"{name:<18}{wall:8.1f}{frames:8d}{window:11d}{size}", flush=True)
    rec, sim = test.recorder, test.sim
    rec.bonds_every = 10**9  # no bond lines in a frame unless it is a key frame
    for key in (False, True):
        t0 = time.perf_counter()
        for _ in range(20):
            rec.capture(sim, key=key)
        cost = (time.perf_counter() - t0) / 20
        t0 = time.perf_counter()
        sim.run(100)
        step = (time.perf_counter() - t0) / 100
        print(f"capture {'with bond lines' if key else 'light':<16}{1e3 * cost:6.2f} ms; "
              f"one step {1e3 * step:.2f} ms", flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", type=Path, default=None,
                        help="folder for the recordings (default: a temporary one)")
    main(parser.parse_args().out or Path(tempfile.mkdtemp()))
