"""``dem run SCENE.toml --out DIR``: run a scene file, with checkpoint/restart."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import InputError, InstabilityError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scene", type=Path, help="the scene file (TOML)")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (default: the scene's name beside it)")
    parser.add_argument("--resume", action="store_true",
                        help="continue from the newest checkpoint in the output folder")
    parser.add_argument("--check", action="store_true",
                        help="validate the scene and print what it builds, without running")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    from .io.runner import run_scene
    from .io.scene import load_scene

    try:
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
        out = args.out or args.scene.with_suffix("")
        result = run_scene(scene, out, resume=args.resume,
                           progress=False if args.quiet else None)
    except InstabilityError as exc:
        print(f"dem run: {exc}\nWhat was recorded so far is kept in the output folder.",
              file=sys.stderr)
        return 3
    except InputError as exc:
        print(f"dem run: {exc}", file=sys.stderr)
        return 2
    print(result.describe())
    print(f"output in {out}")
    return 0


if __name__ == "__main__":  # python -m dem.scene_command SCENE.toml --out DIR
    _parser = argparse.ArgumentParser(prog="dem run", description=__doc__.splitlines()[0])
    add_arguments(_parser)
    sys.exit(main(_parser.parse_args()))
