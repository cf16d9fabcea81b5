"""Large rotation: a slender cantilever with P L^2 / EI = 1 against the elastica.

    python examples/large_rotation.py
"""

from dem.verification import beams
from dem.verification.report import format_table

if __name__ == "__main__":
    print("Elastica (Bisshopp and Drucker): tip 0.3017 L transverse, 0.0564 L shortening")
    for n in (6, 11, 21):
        print(format_table(beams.large_rotation(n=n)))
