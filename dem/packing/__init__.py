"""Packers: fill a mould with spheres and report the packing (thesis Chapter 4.3).

Typical use (lengths in m)::

    from dem.packing import CollectiveRearrangement, CylinderMould, load

    mould = CylinderMould(diameter=0.1, height=0.2)
    packing = CollectiveRearrangement(r_min=1.28e-3, r_max=3.02e-3).pack(mould, seed=1)
    print(packing.report.summary())
    packing.save("cylinder_100x200.npz")
    packing = load("cylinder_100x200.npz")      # the same specimen, bit for bit
"""

from .base import Packer, Packing
from .collective_rearrangement import CollectiveRearrangement
from .distributions import Discrete, Monodisperse, Uniform
from .lattice import LatticePacker
from .moulds import BoxMould, CylinderMould, MeshMould, Mould, mould_from_dict
from .random_sequential import RandomSequentialPacker
from .specimen import load, save
from .statistics import PackingReport, analyse
from .wall_profile import WallProfile, wall_profile

__all__ = [
    "BoxMould",
    "CollectiveRearrangement",
    "CylinderMould",
    "Discrete",
    "LatticePacker",
    "MeshMould",
    "Monodisperse",
    "Mould",
    "Packer",
    "Packing",
    "PackingReport",
    "RandomSequentialPacker",
    "Uniform",
    "WallProfile",
    "analyse",
    "load",
    "mould_from_dict",
    "save",
    "wall_profile",
]
