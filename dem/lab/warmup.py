"""Compile the crush's kernels in other processes while this one packs the specimen.

A first run of ``dem compress`` packs the specimen (one core) and then compiles the
kernels of the crush. :func:`crush_kernels_meanwhile` starts ``python -m dem.lab.warmup``
beside the packing: it builds the same compression test on a stand-in specimen (a cubic
lattice of as many spheres in the same mould, so that every stage picks the same serial
or parallel variant) and compiles those kernels into numba's disk cache, which the main
process then loads instead of compiling. The work is split in parts (:data:`PARTS`):
the crush's first steps, whose step begins with the bond stage, and beside them the
contact loops (both variants: the contacts grow as the bonds break) and the integrator,
which are then in the cache before the first part's step reaches them; once the packing
is done, the recording's kernels on the core it freed. Nothing of the stand-in reaches
the results; if a warm-up fails or is slow, the main process compiles what is missing
itself. ``DEM_WARM_UP=0`` in the environment turns it off.
"""

from __future__ import annotations

import contextlib
import math
import os
import subprocess
import sys
import time
from collections.abc import Iterator

import numba as nb
import numpy as np

#: the longest wait (s) for the warm-up, both parts, once the packing is done
WAIT_S = 300.0


#: the warm-up's parts: all but the last run beside the packing, the last once it is done
PARTS = ("steps", "loops", "later")


@contextlib.contextmanager
def crush_kernels_meanwhile(diameter: float, height: float, dt: float) -> Iterator[None]:
    """Run the body (the packing) while other processes compile the kernels of the crush
    of a ``diameter`` x ``height`` (m) cylinder at time step ``dt`` (s), one per part of
    :data:`PARTS`, the last once the body is done; on leaving, wait for them all. Runs
    the body alone where numba has one thread (one core, or ``--threads 1``) or with
    ``DEM_WARM_UP=0``."""
    if nb.get_num_threads() < 2 or os.environ.get("DEM_WARM_UP") == "0":
        yield
        return
    args = [repr(diameter), repr(height), repr(dt)]
    procs = [_start(args, part) for part in PARTS[:-1]]
    try:
        yield
        procs.append(_start(args, PARTS[-1]))  # the packing done: the freed core
        if procs[0].poll() is None:  # still compiling: spend the wait on what comes next
            import_what_the_crush_imports()
        deadline = time.monotonic() + WAIT_S
        for proc in procs:
            try:
                proc.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass  # killed below
    finally:  # an error or an interrupt: the warm-up is not waited for
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()


def _start(args: list[str], part: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "dem.lab.warmup", *args, part],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


def import_what_the_crush_imports() -> None:
    """Import the recording and plotting libraries the crush and its outputs use
    (rerun, matplotlib on Agg): on a first run Python byte-compiles them as it imports
    them, which then overlaps the wait for the warm-up instead of following it."""
    with contextlib.suppress(ImportError):
        import rerun  # noqa: F401
    from ..io.figures import pyplot

    pyplot()


def stand_in(diameter: float, height: float, r: float):
    """A simple cubic lattice of touching spheres of radius ``r`` (m) inside the cylinder
    (about as many spheres as a packing of mean radius ``r``)."""
    from ..packing import CylinderMould
    from ..packing.base import Packing

    n_xy, n_z = math.ceil(diameter / (2 * r)), math.ceil(height / (2 * r))
    g = (np.arange(n_xy) - (n_xy - 1) / 2) * 2 * r
    x, y, z = np.meshgrid(g, g, (np.arange(n_z) + 0.5) * 2 * r, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    inside = (np.hypot(pos[:, 0], pos[:, 1]) <= diameter / 2 - r) & (pos[:, 2] <= height - r)
    pos = np.ascontiguousarray(pos[inside])
    return Packing(pos, np.full(len(pos), r), CylinderMould(diameter, height), report=None)


def main(argv: list[str]) -> int:
    """``diameter height dt [part ...]``: build the test on the stand-in and compile the
    kernels of each ``part`` (:data:`PARTS`; default all): ``steps`` runs its first steps
    and asks for the end loads and local forces, ``loops`` compiles the contact loops and
    the integrator, ``later`` the recording's kernels."""
    from ..contacts.tbbm_kernels import local_stresses
    from .compression import CompressionTest
    from .diagnostics import OrientationAtPeak
    from .parameters import BondedMaterial
    from .specimens import R_MAX, R_MIN
    from .stopping import StopCriteria

    diameter, height, dt = (float(a) for a in argv[:3])
    parts = argv[3:] or list(PARTS)
    unknown = set(parts) - set(PARTS)
    if unknown:
        raise SystemExit(f"unknown warm-up part(s) {sorted(unknown)}; choose from {PARTS}")
    test = CompressionTest(stand_in(diameter, height, (R_MIN + R_MAX) / 2),
                           BondedMaterial.reference(dt=dt))
    if "steps" in parts:
        test.sim.add_operation(OrientationAtPeak(lambda s: test.stress_now(s), test.bonds),
                               test.sample_every)
        test.run(StopCriteria(max_steps=1), chunk=test.sample_every)
        test.bonds.end_loads()
        test.bonds.local_forces()
    if "loops" in parts:
        # beside the first part, whose step starts with the bond stage: a contact step on
        # the stand-in (its detection, the variants of the loops the crush starts with,
        # the walls' bookkeeping), the pair loop's parallel variant (for when the contacts
        # grow) and the integrator
        eng = test.sim.contact_laws[0].engine()
        test.sim.pipeline  # noqa: B018 - the stages set up, as a run's first step does
        eng.step(test.sim)
        eng.compile_pair_loops(test.sim, only=((1,), ()))
        test.sim.compile_integrator()
    if "later" in parts:
        # nothing the other parts compile (two processes would compile it twice): the
        # recording's stresses and kinetic energy (the stand-in's bonds breaking in the
        # first part's steps compile the log's kernels there)
        local_stresses(np.zeros((1, 12)), np.ones((1, 4)), 1.0, np.zeros((1, 3)))
        test.sim.kinetic_energy()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
