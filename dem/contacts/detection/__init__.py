"""Contact detection: broad phases behind one interface (see :class:`Detector`)."""

from .base import Detector, brute_force_pairs
from .cell_list import CellListDetector
from .kdtree import KDTreeDetector

DETECTORS = {"cell": CellListDetector, "kdtree": KDTreeDetector}


def make_detector(spec, skin=None) -> Detector:
    """A detector from an instance or a name (``"cell"`` or ``"kdtree"``)."""
    if isinstance(spec, Detector):
        return spec
    if spec not in DETECTORS:
        from ...errors import InputError

        raise InputError(f"detector = {spec!r} is not one of {tuple(DETECTORS)}")
    return DETECTORS[spec](skin=skin)


__all__ = ["DETECTORS", "CellListDetector", "Detector", "KDTreeDetector",
           "brute_force_pairs", "make_detector"]
