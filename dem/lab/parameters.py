"""Input parameters of a bonded-specimen test (thesis Tables 4.3-4.5 and 6.3-6.4).

:class:`BondedMaterial` holds every model parameter of a test: the bond fabric
(``eta``, ``lam``), the TBBM bond stiffness and strengths, the Hertz-Mindlin
particle and plate properties, and the numerical parameters (time step, loading
rate, damping, seed). :meth:`BondedMaterial.reference` is verification case G
(thesis Chapter 4), :meth:`BondedMaterial.calibration` the fixed part of case H
(Chapter 6). :func:`dataclasses.replace` (or :meth:`BondedMaterial.with_`) varies
one parameter, which is how a parametric study is written.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

from ..errors import InputError
from ..validation import check_range

#: parameter -> (low, high, low inclusive, high inclusive); None = unbounded
_RANGES: dict[str, tuple] = {
    "eta": (1.0, 3.0, True, True),
    "lam": (0.0, 5.0, False, True),
    "E_b": (0.0, None, False, True),
    "nu_b": (-1.0, 0.5, False, True),
    "S_C": (0.0, None, False, True),
    "S_T": (0.0, None, False, True),
    "S_S": (0.0, None, False, True),
    "cov_C": (0.0, 3.0, True, True),
    "cov_T": (0.0, 3.0, True, True),
    "cov_S": (0.0, 3.0, True, True),
    "density": (0.0, None, False, True),
    "E_p": (0.0, None, False, True),
    "nu_p": (-1.0, 0.5, False, False),
    "e_pp": (0.0, 1.0, False, True),
    "mu_pp": (0.0, None, True, True),
    "mur_pp": (0.0, None, True, True),
    "E_g": (0.0, None, False, True),
    "nu_g": (-1.0, 0.5, False, False),
    "e_pg": (0.0, 1.0, False, True),
    "mu_pg": (0.0, None, True, True),
    "dt": (0.0, 1e-3, False, True),
    "strain_rate": (0.0, 1e4, False, True),
    "damping": (0.0, 1.0, True, False),
}


#: the bond laws the package ships that a test can use (any registered law with
#: ``from_material`` works too: :mod:`dem.registry`)
BOND_MODELS = ("tbbm", "edem", "parallel_bond")


@dataclass(frozen=True)
class BondedMaterial:
    """Model parameters of a bonded-particle concrete test (SI units).

    Bond fabric: ``eta`` contact radius multiplier (>= 1), ``lam`` bond radius
    multiplier (``r_b = lam min(r_A, r_B)``). Bonds (TBBM): ``E_b`` (Pa),
    ``nu_b``, mean strengths ``S_C``, ``S_T``, ``S_S`` (Pa) and their CoVs.
    Particles (HMCM): ``density`` (kg/m^3), ``E_p`` (Pa), ``nu_p``, restitution
    ``e_pp``, sliding and rolling friction ``mu_pp``, ``mur_pp``. Plates:
    ``E_g`` (Pa), ``nu_g``, particle-plate restitution ``e_pg`` and friction
    ``mu_pg``. Numerics: ``dt`` (s), ``strain_rate`` (1/s, both plates together),
    global ``damping`` in [0, 1), strength ``seed``, TBBM ``formulation``, and the
    ``strengths`` distribution (``"truncated"`` normal, the thesis', or ``"capped"``;
    see :mod:`dem.lab.strengths`). ``bond_model`` ``"tbbm"`` (default) or ``"edem"``: the
    legacy EDEM bond for comparison (:func:`dem.lab.compression.bond_law`).
    ``reference_overlap``: ``"creation"`` (default, spec section 5) keeps each bonded
    pair's overlap at bonding as its contact reference, so a broken bond's pair
    separates with no kick; ``"none"`` lets the contact act on the full overlap after a
    break (:func:`dem.bonding.create_bonds`).
    """

    eta: float = 1.2
    lam: float = 1.0
    E_b: float = 35e9
    nu_b: float = 0.2
    S_C: float = 500e6
    S_T: float = 60e6
    S_S: float = 60e6
    cov_C: float = 0.8
    cov_T: float = 0.8
    cov_S: float = 0.8
    density: float = 2700.0
    E_p: float = 40e9
    nu_p: float = 0.25
    e_pp: float = 0.5
    mu_pp: float = 1.0
    mur_pp: float = 0.0
    E_g: float = 200e9
    nu_g: float = 0.3
    e_pg: float = 1e-4
    mu_pg: float = 1.0
    dt: float = 1e-7
    strain_rate: float = 1.0
    damping: float = 0.0
    seed: int = 0
    formulation: str = "corotational"
    strengths: str = "truncated"
    bond_model: str = "tbbm"
    reference_overlap: str = "creation"

    def __post_init__(self):
        for name, (lo, hi, li, hi_inc) in _RANGES.items():
            check_range(name, getattr(self, name), lo, hi, low_inclusive=li,
                        high_inclusive=hi_inc)
        if self.formulation not in ("corotational", "incremental"):
            raise InputError(f"formulation = {self.formulation!r} is not one of "
                             "('corotational', 'incremental')")
        if self.reference_overlap not in ("creation", "none"):
            raise InputError(f"reference_overlap = {self.reference_overlap!r} is not one of "
                             "('creation', 'none'); see dem.bonding.create_bonds")
        if self.strengths not in ("truncated", "capped"):
            raise InputError(f"strengths = {self.strengths!r} is not one of "
                             "('truncated', 'capped'); see dem.lab.strengths")
        from ..contacts.bonded_law import BondedLaw
        from ..registry import lookup

        cls = lookup("bond", self.bond_model, "bond_model")  # names the registered ones
        if cls.from_material.__func__ is BondedLaw.from_material.__func__:
            raise InputError(f"bond_model = {self.bond_model!r}: {cls.__name__} defines no "
                             "from_material(mat, mean_length), so a test cannot build it")
        if int(self.seed) != self.seed:
            raise InputError(f"seed = {self.seed!r} must be an integer")

    # ------------------------------------------------------------------ presets
    @classmethod
    def reference(cls, **changes) -> BondedMaterial:
        """Verification case G: the thesis' reference case (Tables 4.3-4.5)."""
        return cls(**changes)

    @classmethod
    def calibration(cls, E_b: float, S_T: float, **changes) -> BondedMaterial:
        """Verification case H (Tables 6.3-6.4): eta 1.1, E_p 70 GPa, mu_pp 0.5,
        S_C = 5 S_T, S_S = S_T, CoV_C = 0, CoV_T = CoV_S = 0.8; ``E_b``, ``S_T`` in Pa."""
        base = dict(eta=1.1, lam=1.0, E_b=E_b, nu_b=0.2, S_C=5.0 * S_T, S_T=S_T, S_S=S_T,
                    cov_C=0.0, cov_T=0.8, cov_S=0.8, E_p=70e9, mu_pp=0.5, mu_pg=1.0)
        base.update(changes)
        return cls(**base)

    def with_(self, **changes) -> BondedMaterial:
        """A copy with ``changes`` (names checked: an unknown one is an error)."""
        known = {f.name for f in fields(self)}
        for k in changes:
            if k not in known:
                import difflib

                close = difflib.get_close_matches(k, known, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise InputError(f"unknown material parameter {k!r}{hint}")
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)
