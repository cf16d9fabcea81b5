"""Specimens for the lab tests: packed once by collective rearrangement, then reused.

:func:`packed_specimen` returns the :class:`~dem.packing.Packing` of a mould,
reading it from ``cache`` when a specimen made with the same mould, size
distribution, packer and seed is there, and packing (then saving) it otherwise.
The thesis' reference specimen is :func:`reference_cylinder` (100 x 200 mm, radii
uniform in 1.28-3.02 mm); :func:`small_cylinder` is the 50 x 100 mm default.
:func:`cored_cylinder` cuts a cylinder out of the bulk of a wider one: a specimen with
no mould wall at its side, which measures what the layers a mould orders do.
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
    analyse,
    load,
)
from ..validation import check_positive

R_MIN, R_MAX = 1.28e-3, 3.02e-3  # thesis radii (m)
#: how much wider than a cored cylinder its stock is on each side (m): the core's side then
#: lies this far inside the stock's mould wall, past the layers the wall orders (about
#: three mean diameters; the solid fraction settles within two, dem.packing.wall_profile)
CORE_MARGIN = 0.025


def _key(mould: Mould, packer: CollectiveRearrangement, seed: int) -> str:
    desc = {"mould": mould.to_dict(), "packer": packer.parameters(), "seed": seed}
    blob = json.dumps(desc, sort_keys=True, default=float).encode()
    return hashlib.sha1(blob).hexdigest()[:12]


def specimen_path(mould: Mould, cache: str | Path,
                  packer: CollectiveRearrangement | None = None, seed: int = 1) -> Path:
    """Where :func:`packed_specimen` keeps the packing of ``mould`` in ``cache``."""
    packer = packer or CollectiveRearrangement(r_min=R_MIN, r_max=R_MAX)
    return Path(cache) / f"specimen_{mould.kind}_{_key(mould, packer, seed)}.npz"


def packed_specimen(mould: Mould, packer: CollectiveRearrangement | None = None, *,
                    seed: int = 1, cache: str | Path | None = None, verbose: bool = False,
                    meanwhile: Callable[[], AbstractContextManager] | None = None) -> Packing:
    """Pack ``mould`` (default packer: uniform radii 1.28-3.02 mm) or reuse the cached one;
    the packing runs inside the context ``meanwhile()`` where given (e.g. compiling the
    next stage's kernels in another process: :mod:`dem.lab.warmup`)."""
    packer = packer or CollectiveRearrangement(r_min=R_MIN, r_max=R_MAX)
    path = None
    if cache is not None:
        path = specimen_path(mould, cache, packer, seed)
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


def cored_stock(diameter: float, height: float, margin: float | None = None
                ) -> CylinderMould:
    """The mould of the stock a :func:`cored_cylinder` is cut from (``margin`` in m,
    default :data:`CORE_MARGIN`)."""
    check_positive("diameter", diameter)
    margin = float(check_positive("margin", CORE_MARGIN if margin is None else margin))
    return CylinderMould(diameter + 2.0 * margin, height)


def cored_cylinder(diameter: float, height: float, *, margin: float | None = None,
                   seed: int = 1, cache: str | Path | None = None, verbose: bool = False
                   ) -> Packing:
    """A ``diameter`` x ``height`` cylinder (m) cut from the bulk of a wider one.

    The stock (:func:`cored_stock`: ``margin`` wider on each side, default
    :data:`CORE_MARGIN`, the same height) is packed with the thesis' radii in its mould
    (or read from ``cache``); the spheres whose centres lie within ``diameter / 2`` of its
    axis are kept. The core has the mould's end faces but no mould wall at its side: its
    side is a cut through the packing, out of which the cut spheres stand. Its report
    (porosity inside the core's cylinder, bonds per particle) is that of the core."""
    stock = packed_specimen(cored_stock(diameter, height, margin), seed=seed, cache=cache,
                            verbose=verbose)
    core = CylinderMould(diameter, height, base=stock.mould.base)
    rel = stock.positions[:, :2] - core.base[:2]
    keep = np.hypot(rel[:, 0], rel[:, 1]) <= core.radius
    pos = np.ascontiguousarray(stock.positions[keep])
    rad = np.ascontiguousarray(stock.radii[keep])
    meta = {**stock.report.packer, "cored_from": stock.mould.to_dict(),
            "cored_particles_of_stock": [int(keep.sum()), stock.n]}
    return Packing(pos, rad, core, analyse(pos, rad, core, packer=meta), seed,
                   f"{stock.packer} (cored)", dict(stock.parameters))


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
