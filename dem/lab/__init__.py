"""Laboratory tests on bonded concrete specimens (thesis Chapters 4-7).

- :class:`CompressionTest`: a specimen crushed between two plates (Chapter 4), with
  the measures of spec section 9 (:mod:`dem.lab.measures`) and Eurocode 2
  (:mod:`dem.lab.eurocode`);
- :class:`BondedMaterial`: every model parameter; ``reference()`` is case G,
  ``calibration(E_b, S_T)`` case H;
- :func:`compare_bond_models`: one packing through several bond models, one table;
- :func:`parametric_study`: a scene over a grid of parameters, one table;
- :func:`calibrate`: the Chapter 6 procedure (E_b and S_T from a target f_c);
- :mod:`dem.lab.brazilian` and :mod:`dem.lab.impact`: the Section 7.2 specimens.
"""

from .compare import BondModelComparison, compare_bond_models
from .compression import CompressionTest, specimen_area
from .measures import BulkProperties, bulk_properties, summarise
from .parameters import BondedMaterial
from .result import CompressionResult
from .specimens import cored_cylinder, packed_specimen, reference_cylinder, small_cylinder
from .stopping import StopCriteria

__all__ = [
    "BondModelComparison",
    "BondedMaterial",
    "BulkProperties",
    "CompressionResult",
    "CompressionTest",
    "StopCriteria",
    "bulk_properties",
    "compare_bond_models",
    "cored_cylinder",
    "packed_specimen",
    "reference_cylinder",
    "small_cylinder",
    "specimen_area",
    "summarise",
]
