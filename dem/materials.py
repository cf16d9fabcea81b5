"""Materials and material-pair interaction properties for non-bonded contacts.

As in LIGGGHTS and EDEM, every particle and every wall carries a material
index (``ParticleState.material``, ``Wall.material``). A material holds the
elastic constants; a pair of materials holds the interaction coefficients
(restitution, sliding and rolling friction). The table turns both into the
effective pair properties of spec section 6.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .validation import check_positive, check_range


@dataclass(frozen=True)
class Material:
    """Elastic constants of a particle or wall material.

    ``E`` Young's modulus (Pa), ``nu`` Poisson's ratio (-1, 0.5), ``density``
    (kg/m^3, informative: particles take their own density from the state).
    """

    name: str
    E: float
    nu: float
    density: float = float("nan")

    def __post_init__(self):
        check_positive(f"E of material {self.name!r} (Pa)", self.E)
        check_range(f"nu of material {self.name!r}", self.nu, -1.0, 0.5,
                    low_inclusive=False, high_inclusive=False)

    @property
    def G(self) -> float:
        """Shear modulus ``E / (2 (1 + nu))`` (Pa)."""
        return self.E / (2.0 * (1.0 + self.nu))


@dataclass(frozen=True)
class Interaction:
    """Coefficients of a material pair: restitution in (0, 1], friction >= 0, rolling >= 0."""

    restitution: float = 0.5
    friction: float = 0.5
    rolling_friction: float = 0.0

    def __post_init__(self):
        check_range("restitution", self.restitution, 0.0, 1.0, low_inclusive=False)
        check_range("friction (mu_s)", self.friction, 0.0, None)
        check_range("rolling_friction (mu_r)", self.rolling_friction, 0.0, None)


class MaterialTable:
    """Materials (by index) and the interaction of every pair.

    >>> tab = MaterialTable()
    >>> steel = tab.add(Material("steel", 200e9, 0.3))
    >>> tab.set_interaction(steel, steel, restitution=0.9, friction=0.3)

    Pairs not set explicitly use ``default`` (an :class:`Interaction`).
    """

    def __init__(self, materials=(), default: Interaction | None = None):
        self.materials: list[Material] = []
        self.default = default if default is not None else Interaction()
        self._pairs: dict[tuple[int, int], Interaction] = {}
        for m in materials:
            self.add(m)

    def add(self, material: Material) -> int:
        """Append a material; return its index."""
        if not isinstance(material, Material):
            raise InputError(f"material must be a dem.materials.Material; got {material!r}")
        self.materials.append(material)
        return len(self.materials) - 1

    def __len__(self) -> int:
        return len(self.materials)

    def index(self, key) -> int:
        """Index of a material given by index or name."""
        if isinstance(key, str):
            for k, m in enumerate(self.materials):
                if m.name == key:
                    return k
            raise InputError(f"material {key!r} is not in the table "
                             f"({[m.name for m in self.materials]})")
        k = int(key)
        if not 0 <= k < len(self.materials):
            raise InputError(f"material index {k} is outside the allowed range "
                             f"[0, {len(self.materials) - 1}]")
        return k

    def set_interaction(self, a, b, *, restitution: float | None = None,
                        friction: float | None = None,
                        rolling_friction: float | None = None) -> None:
        """Set the coefficients of the pair ``(a, b)`` (symmetric); unset ones keep the default."""
        a, b = self.index(a), self.index(b)
        old = self.interaction(a, b)
        new = Interaction(
            old.restitution if restitution is None else float(restitution),
            old.friction if friction is None else float(friction),
            old.rolling_friction if rolling_friction is None else float(rolling_friction))
        self._pairs[(min(a, b), max(a, b))] = new

    def interaction(self, a: int, b: int) -> Interaction:
        return self._pairs.get((min(a, b), max(a, b)), self.default)

    def effective_moduli(self, a: int, b: int) -> tuple[float, float]:
        """``(E*, G*)`` of spec section 6 (Pa)."""
        ma, mb = self.materials[a], self.materials[b]
        inv_e = (1 - ma.nu**2) / ma.E + (1 - mb.nu**2) / mb.E
        inv_g = (2 * (2 - ma.nu) * (1 + ma.nu) / ma.E
                 + 2 * (2 - mb.nu) * (1 + mb.nu) / mb.E)
        return 1.0 / inv_e, 1.0 / inv_g

    def check_indices(self, name: str, idx) -> None:
        """Raise unless every material index in ``idx`` exists in the table."""
        idx = np.asarray(idx)
        if idx.size and (idx.min() < 0 or idx.max() >= len(self)):
            bad = idx[(idx < 0) | (idx >= len(self))].ravel()[0]
            raise InputError(f"{name} = {int(bad)} is outside the allowed range "
                             f"[0, {len(self) - 1}] of the material table")
