"""The ``dem`` command line: subcommands registered by name.

Each subcommand lives in its own module exposing ``add_arguments(parser)`` and
``main(args) -> int``; this file only lists them.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: subcommand name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "verify": ("dem.verification.command", "run the beam-theory verification cases A-F"),
    "run": ("dem.scene_command", "run a scene file: dem run SCENE.toml --out DIR [--resume]"),
    "compress": ("dem.lab.command", "crush a bonded concrete cylinder (case G): dem compress"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dem", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (module, help_) in COMMANDS.items():
        p = sub.add_parser(name, help=help_)
        p.set_defaults(_module=module)
        importlib.import_module(module).add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(importlib.import_module(args._module).main(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
