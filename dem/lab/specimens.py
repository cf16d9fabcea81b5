"""Specimens for the lab tests: packed once by collective rearrangement, then reused.

:func:`packed_specimen` returns the :class:`~dem.packing.Packing` of a mould,
reading it from ``cache`` when a specimen made with the same mould, size
distribution, packer and seed is there, and packing (then saving) it otherwise.
The thesis' reference specimen is :func:`reference_cylinder` (100 x 200 mm, radii
uniform in 1.28-3.02 mm); :func:`small_cylinder` is the 50 x 100 mm default.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
from collections.abc import Callable
from contextlib import AbstractContextManager
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..packing import (
    BoxMould,
    CollectiveRearrangement,
    CylinderMould,
    Monodisperse,
    Mould,
    Packing,
    Uniform,
    load,
)
from ..validation import check_positive

R_MIN, R_MAX = 1.28e-3, 3.02e-3  # thesis radii (m)


def _key(mould: Mould, packer: CollectiveRearrangement, seed: int) -> str:
    desc = {"mould": mould.to_dict(), "packer": packer.parameters(), "seed": seed}
    blob = json.dumps(desc, sort_keys=True, default=float).encode()
    return hashlib.sha1(blob).hexdigest()[:12]


def packed_specimen(mould: Mould, packer: CollectiveRearrangement | None = None, *,
                    seed: int = 1, cache: str | Path | None = None, verbose: bool = False,
                    meanwhile: Callable[[], AbstractContextManager] | None = None) -> Packing:
    """Pack ``mould`` (default packer: uniform radii 1.28-3.02 mm) or reuse the cached one;
    the packing runs inside the context ``meanwhile()`` where given (e.g. compiling the
    next stage's kernels in another process: :mod:`dem.lab.warmup`)."""
    packer = packer or CollectiveRearrangement(r_min=R_MIN, r_max=R_MAX)
    path = None
    if cache is not None:
        path = Path(cache) / f"specimen_{mould.kind}_{_key(mould, packer, seed)}.npz"
        if path.exists():
            if verbose:
                print(f"specimen: reusing {path.name}")
            return load(path)
    if verbose:
        print(f"specimen: packing {mould.describe()} by collective rearrangement ...",
              flush=True)
    with meanwhile() if meanwhile is not None else contextlib.nullcontext():
        packing = packer.pack(mould, seed=seed)
    if path is not None:
        packing.save(path)
    return packing


def reference_cylinder(seed: int = 1, cache: str | Path | None = None,
                       verbose: bool = False,
                       meanwhile: Callable[[], AbstractContextManager] | None = None
                       ) -> Packing:
    """Case G specimen: cylinder 100 mm x 200 mm, radii uniform in 1.28-3.02 mm."""
    return packed_specimen(CylinderMould(0.1, 0.2), seed=seed, cache=cache, verbose=verbose,
                           meanwhile=meanwhile)


def small_cylinder(seed: int = 1, cache: str | Path | None = None, diameter: float = 0.05,
                   verbose: bool = False,
                   meanwhile: Callable[[], AbstractContextManager] | None = None) -> Packing:
    """A cylinder of aspect ratio 2 (default 50 x 100 mm) with the thesis' radii."""
    check_positive("diameter", diameter)
    return packed_specimen(CylinderMould(diameter, 2 * diameter), seed=seed, cache=cache,
                           verbose=verbose, meanwhile=meanwhile)


def thin_disc(diameter: float, thickness: float, particle_radius: float, *, seed: int = 1,
              cache: str | Path | None = None, verbose: bool = False) -> Packing:
    """A disc of mono-sized particles (thesis Section 7.2: 3 mm spheres), axis along z."""
    packer = CollectiveRearrangement(distribution=Monodisperse(particle_radius))
    return packed_specimen(CylinderMould(diameter, thickness), packer, seed=seed, cache=cache,
                           verbose=verbose)


def thin_box(size, particle_radius: float | None = None, *, r_min: float | None = None,
             r_max: float | None = None, seed: int = 1, cache: str | Path | None = None,
             verbose: bool = False) -> Packing:
    """A box specimen (m) of mono-sized (``particle_radius``) or uniform radii."""
    if particle_radius is not None:
        dist = Monodisperse(particle_radius)
    elif r_min is not None and r_max is not None:
        dist = Uniform(r_min, r_max)
    else:
        raise InputError("give particle_radius, or r_min and r_max (m)")
    size = np.asarray(size, float)
    mould = BoxMould(np.zeros(3), size)
    return packed_specimen(mould, CollectiveRearrangement(distribution=dist), seed=seed,
                           cache=cache, verbose=verbose)
