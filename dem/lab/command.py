"""Crush a bonded concrete cylinder between two steel plates (verification case G of
the thesis) and print its strength, stiffness and Poisson ratio beside thesis Table 4.6.

  dem compress                      50 x 100 mm specimen (2,519 particles), under a minute
  dem compress --seeds 5            five strength seeds: mean and CoV
  dem compress --full --seeds 5     the thesis-size 100 x 200 mm specimen (a quarter hour)

Writes to --out: per seed the stress-strain curve (CSV, PNG), broken bonds, a damage
slice, a summary (JSON), and for seed 0 a rerun recording (open it with 'rerun FILE');
over the seeds, bulk_properties.csv and the same table beside Table 4.6 as markdown
(bulk_properties.md). The specimen is packed once and kept in --cache.
"""

from __future__ import annotations

import argparse
import sys


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--full", action="store_true",
                   help="thesis-size specimen: 100 x 200 mm, about 20,500 particles")
    p.add_argument("--seeds", type=int, default=1, metavar="N",
                   help="strength seeds to run, 1-100 (seeds 0 .. N-1, one packing)")
    p.add_argument("--out", default="runs/compress", metavar="DIR", help="output folder")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="folder of packed specimens (default: $DEM_CACHE, else ~/.cache/dem)")
    p.add_argument("--max-strain", type=float, default=0.004, metavar="STRAIN",
                   help="stop at this axial strain (contraction positive)")
    p.add_argument("--post-peak", type=float, default=0.6, metavar="FRACTION",
                   help="stop once the stress has fallen below this fraction of f_c")
    p.add_argument("--dt", type=float, default=None, metavar="SECONDS",
                   help="time step in s (default: 2e-7 for the small specimen, 1e-7 --full)")
    p.add_argument("--no-record", action="store_true",
                   help="skip the rerun recording of seed 0")
    p.add_argument("--bond-models", default=None, metavar="M1,M2,...",
                   help="compare bond models on one packing and strength draw instead: "
                        "registered names (tbbm, edem, parallel_bond) or module:Class; "
                        "writes bond_models.csv and two overlaid plots into --out")
    p.add_argument("--plugin", action="append", default=[], metavar="MODULE",
                   help="import MODULE (dotted name or .py file) first, so the bond laws "
                        "it registers can be named; repeatable")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="numba threads (default: every core)")


def main(args: argparse.Namespace) -> int:
    from ..errors import InputError

    try:
        check_arguments(args)
        from ..registry import load_plugin
        from .reference import case_g

        for module in args.plugin:
            load_plugin(module)
        if args.bond_models:
            return _compare(args)
        case_g(full=args.full, seeds=int(args.seeds), out=args.out, cache=args.cache,
               record=not args.no_record, max_strain=args.max_strain,
               post_peak=args.post_peak, dt=args.dt, warm_up=True)
    except InputError as e:
        print(f"dem compress: {e}", file=sys.stderr)
        return 2
    return 0


def check_arguments(args: argparse.Namespace) -> None:
    """Every argument in its range (one clear line each), the output folder writable, and
    the thread count set, before anything is packed or run."""
    from ..io.runner import prepare_output
    from ..validation import check_range

    check_range("--seeds", args.seeds, 1, 100)
    check_range("--max-strain", args.max_strain, 0.0, 1.0, low_inclusive=False)
    check_range("--post-peak", args.post_peak, 0.0, 1.0, low_inclusive=False,
                high_inclusive=False)
    if args.dt is not None:
        check_range("--dt (s)", args.dt, 0.0, None, low_inclusive=False)
    if args.threads is not None:
        import numba

        check_range("--threads", args.threads, 1, numba.config.NUMBA_NUM_THREADS)
        numba.set_num_threads(int(args.threads))
    prepare_output(args.out)


def _compare(args: argparse.Namespace) -> int:
    """``--bond-models``: :func:`dem.lab.compare.compare_bond_models` on the case G specimen."""
    from .compare import compare_bond_models
    from .parameters import BondedMaterial
    from .reference import default_cache
    from .specimens import reference_cylinder, small_cylinder
    from .stopping import StopCriteria

    models = [m.strip() for m in args.bond_models.split(",") if m.strip()]
    mat = BondedMaterial.reference(dt=args.dt or (1e-7 if args.full else 2e-7))
    for m in models:  # every name checked before packing
        mat.with_(bond_model=m)
    cache = default_cache() if args.cache is None else args.cache
    specimen = (reference_cylinder if args.full else small_cylinder)(seed=1, cache=cache,
                                                                     verbose=True)
    cmp = compare_bond_models(specimen, models, material=mat, out=args.out,
                              stop=StopCriteria(post_peak=args.post_peak,
                                                max_strain=args.max_strain), log=print)
    print(cmp.table())
    for what, path in cmp.files.items():
        print(f"{what}: {path}")
    return 0
