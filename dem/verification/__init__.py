"""Verification against beam theory: the thesis' cases A-F, large rotation, invariance.

Each case module returns :class:`~dem.verification.report.Row` objects (reference,
ours, relative error, tolerance, the thesis' own DEM error), shared by the
tests, the ``examples/case_*.py`` scripts and ``dem verify``.
"""

from .report import Row, format_table

__all__ = ["Row", "format_table"]
