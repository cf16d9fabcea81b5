"""Case E (thesis Section 7.1.3, Table 7.2): clamped square plate as a grid of bonds.

    python examples/case_e_plate.py            # dynamic up to 8x8, linear for all grids
    python examples/case_e_plate.py --full     # every grid dynamically, up to 64x64 (~15 min)
"""

import argparse

from dem.verification import plate
from dem.verification.report import format_table

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true")
    full = ap.parse_args().full
    print(f"Roark: {plate.roark() * 1e3:.4f} mm")
    print(plate.__doc__)
    dyn = plate.GRIDS if full else (4, 8)
    print(format_table(plate.case_e(dynamic_grids=dyn, linear_check_grids=(4, 8))))
