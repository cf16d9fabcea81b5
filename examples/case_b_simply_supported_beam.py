"""Case B (thesis Section 3.4, Tables 3.1-3.2): simply supported beam, central load.

    python examples/case_b_simply_supported_beam.py
"""

from dem.verification import beams
from dem.verification.report import format_table

if __name__ == "__main__":
    print(f"Theory {beams.case_b_theory() * 1e3:.4f} mm (linear), "
          f"{beams.case_b_nonlinear() * 1e3:.4f} mm (geometrically exact beam)")
    print(format_table(beams.case_b()))
