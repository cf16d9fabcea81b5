"""Save and reload packed specimens (``.npz``): make a specimen once, reuse it.

The file holds ``positions`` (n, 3) and ``radii`` (n,) in metres, bit for bit, and
a JSON header with the format version, the mould description (a mesh mould's
vertices and faces go in as arrays), the seed, the packer's name and parameters
and the :class:`~dem.packing.statistics.PackingReport`. Loading uses no pickle.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import InputError
from .base import Packing
from .moulds import mould_from_dict
from .statistics import PackingReport

FORMAT = "dem-specimen"
VERSION = 1


def save(packing: Packing, path) -> Path:
    """Write ``packing`` to ``path`` (``.npz`` is appended when missing); returns the path."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    mould = dict(packing.mould.to_dict())
    arrays = {}
    if mould.get("kind") == "mesh":
        arrays["mould_vertices"] = np.asarray(mould.pop("vertices"), float)
        arrays["mould_faces"] = np.asarray(mould.pop("faces"), np.int64)
    header = {"format": FORMAT, "version": VERSION, "mould": mould, "seed": packing.seed,
              "packer": packing.packer, "parameters": packing.parameters,
              "report": packing.report.as_dict()}
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, positions=np.asarray(packing.positions, float),
             radii=np.asarray(packing.radii, float), header=np.array(json.dumps(header)),
             **arrays)
    return path


def load(path) -> Packing:
    """Read a specimen written by :func:`save`."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"specimen file {path} does not exist")
    with np.load(path, allow_pickle=False) as z:
        if "header" not in z.files:
            raise InputError(f"{path} is not a specimen file (no header)")
        header = json.loads(str(z["header"]))
        if header.get("format") != FORMAT:
            raise InputError(f"{path} is not a specimen file (format {header.get('format')!r})")
        if int(header.get("version", 0)) > VERSION:
            raise InputError(f"{path} has specimen format version {header['version']}; this "
                             f"version of dem reads up to {VERSION}")
        mould = dict(header["mould"])
        if mould.get("kind") == "mesh":
            mould["vertices"] = z["mould_vertices"]
            mould["faces"] = z["mould_faces"]
        positions = np.ascontiguousarray(z["positions"])
        radii = np.ascontiguousarray(z["radii"])
    return Packing(positions, radii, mould_from_dict(mould),
                   PackingReport.from_dict(header["report"]), header.get("seed"),
                   header.get("packer", ""), header.get("parameters", {}))
