"""``dem compress``: crush a bonded concrete cylinder (verification case G).

    dem compress                      # 50 x 100 mm specimen, about a minute
    dem compress --seeds 5            # five strength seeds, the table beside Table 4.6
    dem compress --full --seeds 5     # the thesis-size specimen (hours)
"""

from __future__ import annotations

import argparse


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--full", action="store_true",
                   help="thesis-size specimen: 100 x 200 mm, about 20,500 particles")
    p.add_argument("--seeds", type=int, default=1, help="strength seeds to run (default 1)")
    p.add_argument("--out", default="runs/compress", help="output folder")
    p.add_argument("--cache", default=None,
                   help="folder of packed specimens (default $DEM_CACHE or ~/.cache/dem)")
    p.add_argument("--max-strain", type=float, default=0.004, help="stop at this strain")
    p.add_argument("--post-peak", type=float, default=0.6,
                   help="stop when the stress falls below this fraction of f_c")
    p.add_argument("--dt", type=float, default=None,
                   help="time step (s); default 2e-7 (small) or 1e-7 (full)")
    p.add_argument("--no-record", action="store_true", help="skip the rerun recording")
    p.add_argument("--threads", type=int, default=None, help="numba threads")


def main(args: argparse.Namespace) -> int:
    from ..errors import InputError
    from ..validation import check_range

    check_range("--seeds", args.seeds, 1, 100)
    if args.threads is not None:
        import numba

        check_range("--threads", args.threads, 1, numba.config.NUMBA_NUM_THREADS)
        numba.set_num_threads(int(args.threads))
    from .reference import case_g

    try:
        case_g(full=args.full, seeds=int(args.seeds), out=args.out, cache=args.cache,
               record=not args.no_record, max_strain=args.max_strain,
               post_peak=args.post_peak, dt=args.dt)
    except InputError as e:
        print(f"dem compress: {e}")
        return 2
    return 0
