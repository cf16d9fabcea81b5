"""Case A (thesis Appendix A): one bond, five load cases, 23 orientations, breakage.

    python examples/case_a_single_bond.py
"""

from dem.verification import case_a
from dem.verification.report import format_table
from dem.verification.suite import breakage_rows

if __name__ == "__main__":
    th = case_a.theory()
    print("Theory:", ", ".join(f"{k} {v:.6g} {case_a.UNITS[k]}" for k, v in th.items()))
    rows = case_a.run(n_random=20) + breakage_rows()
    print(format_table(rows))
