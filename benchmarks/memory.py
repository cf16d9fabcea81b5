"""Peak resident memory of this process, for the benchmarks' child processes."""

from __future__ import annotations

import resource


def peak_mib() -> float:
    """Peak resident set size of this process (MiB).

    Reads ``VmHWM`` from ``/proc/self/status`` where there is one: it belongs to the
    process image and starts afresh at ``exec``. ``ru_maxrss`` does not on Linux; it keeps
    the high-water mark of the parent the benchmark forked from, so a child started after
    a large section would report the parent's peak."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
