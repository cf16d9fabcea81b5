"""The sizes from which a stage runs its compiled loop on numba's thread pool.

Below them a loop's work is too small to pay for waking the threads, so the serial
variant runs (see :func:`dem.jit.serial_and_parallel`). Every stage reads its threshold
here, so they are tuned in one place.
"""

#: bonds of one law from which its bond loop runs in parallel
PARALLEL_BONDS = 4096
#: particle pairs in the contact loop (those no intact bond joins) from which it runs in
#: parallel (``benchmarks.thresholds``)
PARALLEL_CONTACTS = 256
#: particle-wall candidates from which the wall contact loop runs in parallel (more work
#: per contact: the closest point on a triangle; ``benchmarks.thresholds``)
PARALLEL_WALL_CONTACTS = 64
#: particles from which per-particle loops (gathers; the fused small-structure loop runs
#: below it) run in parallel
PARALLEL_PARTICLES = 4096
#: particles from which the integrator runs in parallel: a step's most arithmetic per
#: particle, it pays for the threads at a few hundred (``benchmarks.thresholds``)
PARALLEL_INTEGRATION = 512
#: particles from which a scan over all positions (the Verlet-list displacement check) runs
#: in parallel
PARALLEL_SCAN = 8192
