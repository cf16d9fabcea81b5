"""Uniaxial compression of a bonded concrete cylinder (verification case G, thesis Ch. 4).

    python examples/compression_test.py              # 50 x 100 mm, about a minute
    python examples/compression_test.py --seeds 5    # five seeds beside Table 4.6
    python examples/compression_test.py --full       # thesis size: 100 x 200 mm

Writes, per seed, the stress-strain curve against Eurocode 2, broken bonds by mode,
a damage slice through the failure plane, the normalised three-zone plot, the curve
as CSV and a summary JSON; a table of bulk properties (``bulk_properties.csv``) and
a rerun recording of seed 0 (``seed0.rrd``: ``rerun seed0.rrd``).
"""

import argparse

from dem.lab.reference import case_g

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="thesis-size specimen")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--out", default="runs/compression_test")
    ap.add_argument("--no-record", action="store_true")
    a = ap.parse_args()
    case_g(full=a.full, seeds=a.seeds, out=a.out, record=not a.no_record)
