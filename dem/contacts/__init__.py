"""Contact and bond laws: the bonded-law interface and its implementations."""

from .base import BOND_MODES, BondedLaw
from .timoshenko import TimoshenkoBond

__all__ = ["BOND_MODES", "BondedLaw", "TimoshenkoBond"]
