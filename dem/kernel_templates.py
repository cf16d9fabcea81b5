"""Compiled loops around a law's kernel: one mechanism for every law, cached on disk.

A *template* is a module source (``dem/contacts/contact_loops.py``,
``dem/contacts/bond_loops.py``) whose loops call module-level names it leaves unbound:
the law's jitted kernels; a loop may call another loop's compiled variant by the name
``<loop>_serial`` or ``<loop>_parallel``, and a template's ``OPTIONS`` dict (numba
options such as ``error_model``) applies to all its loops. :func:`loops_for` compiles a
template once per set of kernels and process, serial and parallel variants of each loop:

- where every kernel is importable by name (defined at module level of an importable
  module), as a generated module file that imports them, so numba caches the compiled
  loops on disk like the rest of the package;
- where a kernel lives in a user's script (``__main__``), as a generated module that holds
  the kernel's source and the sources of the script's jitted helpers and constants it
  uses, keyed by a digest of that source, so a script's law is cached on disk too;
- otherwise (a kernel made inside a function, a closure, a global that cannot be written
  out) compiled from the template with the kernels bound in, afresh in each process.

Generated modules live in :func:`loops_dir` and are named by a digest of every source file
of the package and of the kernels' modules, so any source change regenerates and
recompiles them; the :data:`KEEP_LOOP_VERSIONS` most recently used per kernel are kept.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import inspect
import math
import os
import re
import sys
import textwrap
import types
from pathlib import Path

import numba as nb

#: generated loop modules kept per kernel (one per version or clone of the package and of
#: the kernel's module that used it), the most recently used ones
KEEP_LOOP_VERSIONS = 4

_COMPILED: dict = {}
_PACKAGE = Path(__file__).resolve().parent


def loops_dir() -> Path:
    """Where the generated loop modules live: ``$DEM_LOOPS_DIR``, else the user cache
    directory (``$XDG_CACHE_HOME/dem/contact_loops``, ``~/.cache/dem/contact_loops``)."""
    if os.environ.get("DEM_LOOPS_DIR"):
        return Path(os.environ["DEM_LOOPS_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "dem" / "contact_loops"


def loops_for(template: types.ModuleType, loops: tuple[str, ...], kernels: dict) -> dict:
    """``{loop name: (serial, parallel)}`` dispatchers of the functions ``loops`` of the
    module ``template``, with its unbound globals ``kernels`` (name -> jitted function, or
    a number: a compile-time constant such as an array width) bound; compiled once per
    process and, where possible, cached on disk."""
    key = (template.__name__, loops, tuple(sorted(kernels.items(), key=lambda kv: kv[0])))
    if key not in _COMPILED:
        _COMPILED[key] = (_cached(template, loops, kernels)
                          or _fresh(template, loops, kernels))
    return _COMPILED[key]


def kernel_name(kernel) -> tuple[str, str] | None:
    """``(module, name)`` by which ``kernel`` can be imported, or None."""
    py = getattr(kernel, "py_func", None)
    mod, name = getattr(py, "__module__", None), getattr(py, "__qualname__", "")
    if not mod or mod == "__main__" or not name.isidentifier():
        return None
    module = sys.modules.get(mod)
    if module is None or getattr(module, name, None) is not kernel:
        return None
    return mod, name


def sources_digest(template_source: str, kernel_modules: list[str], extra: str = "") -> str:
    """Digest of the template, of every source file of the package and of the kernels'
    modules (and of ``extra`` text): the generated loops are rewritten, and so recompiled,
    when any of them changes, which numba's cache would not notice through an import."""
    h = hashlib.sha256(template_source.encode())
    h.update(extra.encode())
    files = sorted(_PACKAGE.rglob("*.py"))
    for mod in kernel_modules:
        kfile = getattr(sys.modules.get(mod), "__file__", None)
        if kfile:
            files.append(Path(kfile))
    for f in files:
        h.update(str(f).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:20]


def _script_source(kernel, taken: set[str]) -> str | None:
    """Source of a ``__main__`` kernel with the script's jitted helpers, imported modules
    and plain constants it uses (recursively), each function compiled with
    ``numba.njit(cache=True)``; None where some global cannot be written out or a name
    would shadow one of the template's (``taken``)."""
    defs: dict[str, str] = {}
    imports: set[str] = set()

    def visit(disp) -> bool:
        py = disp.py_func
        if py.__name__ in defs:
            return True
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(py)))
        except (OSError, TypeError, SyntaxError):
            return False
        fn = tree.body[0]
        if not isinstance(fn, ast.FunctionDef) or py.__name__ in taken:
            return False
        fn.decorator_list = []
        defs[py.__name__] = ""  # visiting
        for name in _global_names(py.__code__):
            if name not in py.__globals__:
                continue  # a builtin
            value = py.__globals__[name]
            if name in taken and not isinstance(value, types.ModuleType):
                return False
            if isinstance(value, types.ModuleType):
                imports.add(f"import {value.__name__} as {name}")
            elif isinstance(value, (bool, int, float)):
                imports.add(f"{name} = {value!r}")
            elif isinstance(value, nb.core.registry.CPUDispatcher):
                named = kernel_name(value)
                if named is not None:
                    imports.add(f"from {named[0]} import {named[1]} as {name}")
                elif value.py_func.__module__ == "__main__" and value.py_func.__name__ == name:
                    if not visit(value):
                        return False
                else:
                    return False
            else:
                return False
        inline = disp.targetoptions.get("inline", "never")
        defs[py.__name__] = (ast.unparse(fn) + f"\n\n\n{py.__name__} = _dem_script_njit("
                             f"cache=True, inline={inline!r})({py.__name__})\n")
        return True

    if not visit(kernel):
        return None
    return ("import numba as _dem_script_numba  # noqa: E402\n"
            "_dem_script_njit = _dem_script_numba.njit\n" + "\n".join(sorted(imports))
            + "\n\n\n" + "\n\n".join(defs.values()))


def _global_names(code) -> set[str]:
    names = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            names |= _global_names(c)
    return names


def _cached(template, loops, kernels) -> dict | None:
    """The loops as a generated module file that imports the kernels by name or holds the
    script's source, so numba can cache them on disk; None where a kernel can be neither
    or the directory is not writable."""
    tsource = Path(template.__file__).read_text()
    lines, parts, modules, extra = [], [], [], ""
    for bound, kernel in sorted(kernels.items()):
        if isinstance(kernel, (bool, int, float)):  # a compile-time constant of the loops
            lines.append(f"{bound} = {kernel!r}")
            parts.append(f"{bound}{kernel!r}".replace(".", "p").replace("-", "m"))
            continue
        named = kernel_name(kernel)
        if named is not None:
            lines.append(f"from {named[0]} import {named[1]} as {bound}  # noqa: E402")
            parts.append(f"{named[0].replace('.', '_')}_{named[1]}")
            modules.append(named[0])
            continue
        py = getattr(kernel, "py_func", None)
        if getattr(py, "__module__", None) != "__main__":
            return None
        src = _script_source(kernel, set(vars(template)) | set(kernels))
        if src is None:
            return None
        src += f"\n{bound} = {py.__name__}\n"
        extra += src
        lines.append(src)
        parts.append(f"script_{py.__name__}")
    digest = sources_digest(tsource, modules, extra)
    stem = template.__name__.rsplit(".", 1)[-1]
    modname = f"dem_{stem}_{'_'.join(parts)}_{digest}"
    path = loops_dir() / f"{modname}.py"
    options = "".join(f", {k}={v!r}" for k, v in getattr(template, "OPTIONS", {}).items())
    variants = "".join(f"{name}_serial, {name}_parallel = serial_and_parallel({name}"
                       f"{options})\n" for name in loops)
    build = ", ".join(f'"{name}": ({name}_serial, {name}_parallel)' for name in loops)
    text = (f"# generated by dem from {template.__name__} for {', '.join(parts)}\n" + tsource
            + "\n" + "\n".join(lines) + "\nfrom dem.jit import serial_and_parallel  # noqa: E402"
            + f"\n\n{variants}LOOPS = {{{build}}}\n")
    try:
        if not path.is_file() or path.read_text() != text:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".tmp{os.getpid()}")
            tmp.write_text(text)
            os.replace(tmp, path)  # atomic: parallel workers may write the same file
            prune(path.parent, modname[:-len(digest)], KEEP_LOOP_VERSIONS)
        else:
            os.utime(path)  # last use, which pruning goes by
        spec = importlib.util.spec_from_file_location(modname, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[modname] = module
        spec.loader.exec_module(module)
    except (OSError, RuntimeError):  # not writable, or numba finds no cache locator there
        sys.modules.pop(modname, None)
        return None
    return module.LOOPS


def prune(directory: Path, prefix: str, keep: int) -> None:
    """Delete all but the ``keep`` most recently used loop modules named ``prefix<digest>``
    in ``directory``, with numba's cache files beside them (``__pycache__``; under a
    ``NUMBA_CACHE_DIR`` numba's index files stay). A process still using a deleted one
    has it imported already; one about to import it falls back to compiling."""
    def last_use(f: Path) -> float:
        try:
            return f.stat().st_mtime
        except OSError:
            return -math.inf

    ours = re.compile(re.escape(prefix) + "[0-9a-f]{20}")  # not a kernel named prefix...
    files = [f for f in directory.glob(f"{prefix}*.py") if ours.fullmatch(f.stem)]
    for old in sorted(files, key=last_use, reverse=True)[keep:]:
        for f in [old, *(directory / "__pycache__").glob(f"{old.stem}.*")]:
            try:
                f.unlink()
            except OSError:  # removed by another process meanwhile, or not ours
                pass


def _fresh(template, loops, kernels) -> dict:
    """The loops compiled from the template with the kernels bound in (no disk cache)."""
    namespace: dict = {"__name__": f"{template.__name__}_fresh"}
    exec(compile(Path(template.__file__).read_text(), template.__file__, "exec"), namespace)
    namespace.update(kernels)
    for name in loops:  # a loop may call another's variant by name (``<loop>_serial``)
        opts = dict(getattr(template, "OPTIONS", {}))
        namespace[f"{name}_serial"] = nb.njit(**opts)(namespace[name])
        namespace[f"{name}_parallel"] = nb.njit(parallel=True, **opts)(namespace[name])
    return {name: (namespace[f"{name}_serial"], namespace[f"{name}_parallel"])
            for name in loops}
