"""Run a scene file (TOML): particles, bonds, walls, loads and recorders described in one
file (see docs/io.md and examples/scenes/).

  dem run examples/scenes/ring.toml            outputs in runs/ring/ (here)
  dem run SCENE.toml --check                   check the file and say what it builds
  dem run SCENE.toml --out DIR --resume        go on from the newest checkpoint in DIR

The output folder receives a copy of the scene, what each recorder writes (a rerun
recording: open it with 'rerun FILE.rrd'), series.png, final.npz and summary.json.

Exit codes: 0 done, 2 bad input (scene, files, arguments; one line, no traceback),
3 the run went unstable, 4 an output file could not be written (disk full, I/O error),
130 interrupted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import InputError, InstabilityError, OutputWriteError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scene", type=Path, help="the scene file (TOML)")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="output folder (default: runs/<scene file name> in the "
                             "current folder)")
    parser.add_argument("--resume", action="store_true",
                        help="continue from the newest checkpoint in the output folder")
    parser.add_argument("--check", action="store_true",
                        help="validate the scene and print what it builds, without running")
    parser.add_argument("--plugin", action="append", default=[], metavar="MODULE",
                        help="import MODULE (a dotted name or a .py file) before reading the "
                             "scene, so the laws it registers can be named in it; repeatable")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress lines (a bar on a terminal, a line every few "
                             "seconds in a log)")


def default_output(scene: Path) -> Path:
    """``runs/<scene file name without .toml>`` in the current folder."""
    return Path("runs") / scene.stem


def main(args: argparse.Namespace) -> int:
    from .io.runner import run_scene
    from .io.scene import load_scene

    try:
        from .registry import load_plugin

        for module in getattr(args, "plugin", []):
            load_plugin(module)
        scene = load_scene(args.scene)
        sim = scene.sim
        if args.check:
            nb = sum(law.n_bonds for law in sim.bond_laws)
            print(f"{scene.title}: {sim.state.n} particles, {nb} bonds, dt = {sim.dt:.4e} s "
                  f"({sim.time_step_estimate()})")
            print("stages: " + " -> ".join(sim.describe()))
            total = scene.total_steps()
            print(f"run: {scene.run}" + (f" ({total} steps)" if total else ""))
            for name, wall in scene.walls.items():
                v = wall.velocity_at(0.0)
                print(f"wall: {name} ({wall.kind}, material {wall.material}"
                      + (f", velocity {v.tolist()} m/s" if v.any() else "") + ")")
            for spec in scene.recorders:
                print(f"recorder: {spec}")
            print("scene OK")
            return 0
        out = args.out or default_output(args.scene)
        result = run_scene(scene, out, resume=args.resume,
                           progress=False if args.quiet else None,
                           report=lambda line: print(f"dem run: {line}", file=sys.stderr))
    except InstabilityError as exc:
        print(f"dem run: {exc}\nWhat was recorded so far is kept in the output folder.",
              file=sys.stderr)
        return 3
    except InputError as exc:
        print(f"dem run: {exc}", file=sys.stderr)
        return 2
    except OutputWriteError as exc:
        print(f"dem run: {exc}. The run stopped; the last good checkpoint and what was "
              "recorded before are kept in the output folder.", file=sys.stderr)
        return 4
    except KeyboardInterrupt:
        print("dem run: interrupted; the state reached is recorded, and --resume continues "
              "from the last checkpoint.", file=sys.stderr)
        return 130
    print(result.describe())
    print(f"output in {out}")
    return 0


if __name__ == "__main__":  # python -m dem.scene_command SCENE.toml --out DIR
    _parser = argparse.ArgumentParser(prog="dem run", description=__doc__.splitlines()[0])
    add_arguments(_parser)
    sys.exit(main(_parser.parse_args()))
