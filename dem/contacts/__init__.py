"""Contact and bond laws: the bonded and non-bonded interfaces and their implementations."""

from .base import BOND_MODES, BondedLaw
from .edem_bond import EdemBond
from .hertz_mindlin import HertzMindlin
from .nonbonded import NonBondedLaw
from .timoshenko import TimoshenkoBond

__all__ = ["BOND_MODES", "BondedLaw", "EdemBond", "HertzMindlin", "NonBondedLaw", "TimoshenkoBond"]
