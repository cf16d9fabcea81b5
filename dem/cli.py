"""The ``dem`` command line: subcommands registered by name.

Each subcommand lives in its own module exposing ``add_arguments(parser)`` and
``main(args) -> int``, and its module docstring is its help page; this file only
lists them.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import sys

#: subcommand name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "verify": ("dem.verification.command",
               "check the bonds against beam and plate theory (cases A-F), about a minute"),
    "run": ("dem.scene_command",
            "run a scene file (TOML) into runs/<scene name>/, with restart"),
    "compress": ("dem.lab.command",
                 "crush a bonded concrete cylinder between two plates (case G)"),
    "studies": ("dem.lab.studies_command",
                "the thesis' Chapter 5 parametric studies beside its figures and tables"),
}

DESCRIPTION = """\
Bonded-particle DEM for concrete and deformable structures: the Edinburgh Bonded
Particle Model (Timoshenko beam bonds between spheres, Hertz-Mindlin contacts).

Start with:
  dem verify                         the beam-theory checks, printed as a table
  dem run examples/scenes/ring.toml  a scene file; outputs in runs/ring/
  dem compress                       a 50 x 100 mm concrete cylinder to failure
  dem studies --list                 the thesis' parametric studies, run beside its results

'dem COMMAND --help' describes each command and its options."""


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the layout of descriptions and adds ``(default: X)`` to every option that
    has a default worth saying (not None, an off switch or an empty list)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if ("%(default)" in text or default is None or default is False or default == []
                or default is argparse.SUPPRESS or not action.option_strings):
            return text
        return f"{text} (default: %(default)s)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dem", description=DESCRIPTION,
                                     formatter_class=HelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                title="commands")
    for name, (module, help_) in COMMANDS.items():
        mod = importlib.import_module(module)
        doc = (mod.__doc__ or help_).strip()
        p = sub.add_parser(name, help=help_, description=doc, formatter_class=HelpFormatter)
        p.set_defaults(_module=module)
        mod.add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(importlib.import_module(args._module).main(args) or 0)


def entry() -> None:
    """The ``dem`` command: :func:`main`, then the exit. The process ends right after, so
    the heap is frozen first (:func:`gc.freeze`): the interpreter's teardown then skips
    its searches for garbage cycles through every object numba, matplotlib and rerun
    made, which took most of the exit (``benchmarks.next_run``). The at-exit handlers
    and the joins of threads run as ever; an object kept alive only by a reference
    cycle is not finalised (every output of the commands is closed before they
    return)."""
    code = main()
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    entry()
