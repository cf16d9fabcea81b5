"""Contact and bond laws: the bonded and non-bonded interfaces and their implementations,
each registered by name (:mod:`dem.registry`)."""

from ..registry import register
from .bonded_law import BOND_MODES, BondedLaw
from .edem_bond import EdemBond
from .hertz_mindlin import HertzMindlin
from .nonbonded import NonBondedLaw
from .parallel_bond import ParallelBond
from .timoshenko import TimoshenkoBond

for _law in (TimoshenkoBond, EdemBond, ParallelBond):
    register("bond", _law.name, _law)
register("bond", "tbbm", TimoshenkoBond)
register("bond", "edem", EdemBond)
register("contact", HertzMindlin.name, HertzMindlin)

__all__ = ["BOND_MODES", "BondedLaw", "EdemBond", "HertzMindlin", "NonBondedLaw",
           "ParallelBond", "TimoshenkoBond"]
