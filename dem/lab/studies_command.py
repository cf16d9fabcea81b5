"""Run the thesis' parametric studies (its Chapter 5) and write them beside the thesis'.

  dem studies                         every Chapter 5 study on the 50 x 100 mm specimen
  dem studies --only S_T,S_S          two studies
  dem studies --choice-draws 5        each model choice on five strength draws, paired
  dem studies --size thesis           E_b, S_T, S_S, eta, lam, CoV, E_p, mu_pp at thesis size
  dem studies --only initial          Fig 4.18: the start of loading at 1 and 0.01 /s (long)
  dem studies --list                  the studies, with the thesis' figures and tables
  dem studies --choice-draws 5 --cache docs/studies/records --out docs
                                      the committed page again, from its committed records

Each run (one compression test) is cached in --cache as soon as it finishes, keyed by its
inputs and stamped with the model's source code: an interrupted study resumes, and a
repeated one only writes the page again. Writes --out/thesis-studies.md, with every study
cached at that size (after --only too), and one figure per study in --out/studies/ (at
thesis size: thesis-studies-thesis-size.md and studies-thesis-size/). Runs go to a local
process pool (one numba thread per run), or to a Dask cluster with --scheduler.
"""

from __future__ import annotations

import argparse
import sys
import time

#: dem.lab.studies.NOISE_SEEDS (not imported here: the parser is built on every dem command)
NOISE_SEEDS = 5


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--only", default=None, metavar="ID1,ID2",
                   help="study ids to run (see --list); default: all at this size")
    p.add_argument("--size", default="small", choices=("small", "thesis"),
                   help="specimen: small = 50 x 100 mm, thesis = 100 x 200 mm")
    p.add_argument("--seeds", type=int, default=1, metavar="N",
                   help="packings and strength draws per value, 1-20")
    p.add_argument("--noise-seeds", type=int, default=NOISE_SEEDS, metavar="N",
                   help="reference runs that measure the scatter, 2-20")
    p.add_argument("--choice-draws", type=int, default=1, metavar="N",
                   help="strength draws each model choice runs on, each paired with its "
                        "own reference run, 1 to --noise-seeds (the committed small page: "
                        "5)")
    p.add_argument("--all-values", action="store_true",
                   help="also the values left out for their cost (strain rate 0.01 /s)")
    p.add_argument("--out", default="runs/studies", metavar="DIR",
                   help="folder of the page and its figures (docs/ regenerates the "
                        "committed page)")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="folder of cached runs and specimens (default: $DEM_STUDIES_CACHE, "
                        "else runs/studies/cache; docs/studies/records holds the records "
                        "of the committed page)")
    p.add_argument("--processes", type=int, default=None, metavar="N",
                   help="local worker processes (default: the CPU count)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask scheduler (tcp://host:8786) to run on instead of the pool")
    p.add_argument("--rerun-stale", action="store_true",
                   help="run again the cached runs made by other model source code")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: write the page from the runs cached so far")
    p.add_argument("--list", action="store_true", help="list the studies and exit")


def main(args: argparse.Namespace) -> int:
    from ..errors import InputError
    from ..validation import check_range

    try:
        check_range("seeds", args.seeds, 1, 20)
        check_range("noise-seeds", args.noise_seeds, 2, 20)
        check_range("choice-draws", args.choice_draws, 1, args.noise_seeds)
        if args.processes is not None:
            check_range("processes", args.processes, 1, 256)
        from .studies import EXPENSIVE, THESIS_SIZE, cached_results, plan, run_studies
        from .studies_report import write_report
        from .thesis_data import thesis_studies

        if args.list:
            for sid, s in thesis_studies().items():
                where = "small + thesis" if sid in THESIS_SIZE else "small"
                vals = ", ".join(f"{v:g}" for v in s.values) or "(derived / summary)"
                print(f"{sid:<14} {s.section:<7} {s.title}: {vals} {s.unit}  [{where}]; "
                      f"Figs {', '.join(s.figures) or '-'}, Tables {', '.join(s.tables) or '-'}")
            for sid, (vals, why) in EXPENSIVE.items():
                print(f"left out without --all-values: {sid} = {vals}: {why}")
            return 0
        only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else None
        plan(only, args.size, args.seeds, args.noise_seeds, args.all_values,
             args.choice_draws)  # checks first
        t0 = time.perf_counter()
        res = run_studies(only, args.size, seeds=args.seeds, noise_seeds=args.noise_seeds,
                          all_values=args.all_values, choice_draws=args.choice_draws,
                          rerun_stale=args.rerun_stale,
                          report_only=args.report_only,
                          cache=args.cache,
                          processes=args.processes, scheduler=args.scheduler)
        cmd = ("dem studies" + (f" --size {args.size}" if args.size != "small" else "")
               + (f" --seeds {args.seeds}" if args.seeds != 1 else "")
               + (f" --noise-seeds {args.noise_seeds}" if args.noise_seeds != NOISE_SEEDS
                  else "")
               + (f" --choice-draws {args.choice_draws}" if args.choice_draws != 1 else "")
               + (f" --cache {args.cache}" if args.cache else ""))
        # the page carries everything cached at this size, not only what was just run
        # (Fig 4.18's runs too, which only --only initial runs)
        shown = cached_results(
            args.size, seeds=args.seeds, noise_seeds=args.noise_seeds,
            all_values=args.all_values, choice_draws=args.choice_draws, cache=args.cache)
        page = write_report(shown, args.out, command=cmd + " --out docs")
        print(f"studies: {len(res.rows)} runs in {time.perf_counter() - t0:.0f} s; "
              f"wrote {page} and its figures")
        return 0
    except InputError as exc:
        print(f"dem studies: {exc}", file=sys.stderr)
        return 2
