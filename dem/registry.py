"""One registry of named plug-ins: bond laws, contact laws and moulds.

``register(kind, name, obj)`` (or ``@register(kind, name)`` on a class) makes ``obj``
reachable by ``name`` wherever the framework takes a name: scene files (``[bonds] law =
"parallel_bond"``), ``BondedMaterial(bond_model=...)``, ``dem compress --bond-models``,
:func:`dem.packing.moulds.mould_from_dict`. A name of the form ``"package.module:Name"``
imports ``Name`` from that module (and so registers whatever the module registers);
``dem run --plugin MODULE`` imports a module before the scene is read. An unknown name
gets the list of registered ones.
"""

from __future__ import annotations

import difflib
import importlib

from .errors import InputError

KINDS = ("bond", "contact", "mould")
_ENTRIES: dict[str, dict[str, object]] = {k: {} for k in KINDS}


def register(kind: str, name: str, obj: object | None = None):
    """Register ``obj`` as the ``kind`` plug-in ``name``; without ``obj``, a decorator.
    Registering another object under a taken name raises (the same class defined again,
    by a re-imported module, replaces it)."""
    if kind not in KINDS:
        raise InputError(f"plug-in kind = {kind!r} is not one of {KINDS}")
    if not isinstance(name, str) or not name:
        raise InputError("a plug-in name must be a non-empty string")

    def add(o):
        old = _ENTRIES[kind].get(name)
        if old is not None and old is not o and _identity(old) != _identity(o):
            raise InputError(f"the {kind} plug-in name {name!r} is taken by {_qualname(old)}")
        _ENTRIES[kind][name] = o
        return o

    return add if obj is None else add(obj)


def _identity(o) -> tuple:
    """What makes two registrations the same plug-in: its qualified name and the file its
    code is in (a module imported again, or under another name, registers its class
    again)."""
    code = getattr(o, "__code__", None)
    if code is None and isinstance(o, type):
        code = next((f.__code__ for f in vars(o).values() if hasattr(f, "__code__")), None)
    source = code.co_filename if code is not None else _qualname(o)
    return getattr(o, "__qualname__", repr(o)), source


def _qualname(o) -> str:
    return f"{getattr(o, '__module__', '?')}.{getattr(o, '__qualname__', repr(o))}"


def names(kind: str) -> tuple[str, ...]:
    """Registered names of ``kind``, sorted."""
    _load_builtins()
    return tuple(sorted(_ENTRIES[kind]))


def lookup(kind: str, name: str, what: str = "name") -> object:
    """The ``kind`` plug-in called ``name`` (or ``"module:Name"``); :class:`InputError`
    naming ``what`` and the registered names otherwise."""
    _load_builtins()
    if kind not in KINDS:
        raise InputError(f"plug-in kind = {kind!r} is not one of {KINDS}")
    if isinstance(name, str) and ":" in name:
        return import_object(name, what)
    if name in _ENTRIES[kind]:
        return _ENTRIES[kind][name]
    hint = difflib.get_close_matches(str(name), list(_ENTRIES[kind]), 1)
    more = f"; did you mean {hint[0]!r}?" if hint else ""
    raise InputError(f"{what} = {name!r} is not a registered {kind} "
                     f"({', '.join(names(kind))}, or 'package.module:Name'){more}")


def import_object(spec: str, what: str = "name") -> object:
    """``Name`` of ``module`` for ``spec = "module:Name"``."""
    module, _, attr = spec.partition(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise InputError(f"{what} = {spec!r}: cannot import module {module!r} ({exc})") from exc
    obj = mod
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise InputError(f"{what} = {spec!r}: module {module!r} has no {attr!r}")
        obj = getattr(obj, part)
    return obj


def load_plugin(module: str) -> None:
    """Import ``module`` (a dotted name, or a path to a ``.py`` file) so that what it
    registers is available; :class:`InputError` if it cannot be imported."""
    from pathlib import Path

    try:
        if module.endswith(".py"):
            import importlib.util
            import sys

            path = Path(module)
            if not path.is_file():
                raise InputError(f"--plugin {module}: no such file")
            spec = importlib.util.spec_from_file_location(path.stem, path)
            mod = importlib.util.module_from_spec(spec)
            sys.modules[path.stem] = mod
            spec.loader.exec_module(mod)
        else:
            importlib.import_module(module)
    except ImportError as exc:
        raise InputError(f"--plugin {module}: cannot import it ({exc})") from exc


_loaded = False


def _load_builtins() -> None:
    """The package's own plug-ins register when their modules are imported."""
    global _loaded
    if not _loaded:
        _loaded = True
        importlib.import_module("dem.contacts")
        importlib.import_module("dem.packing.moulds")


__all__ = ["KINDS", "import_object", "load_plugin", "lookup", "names", "register"]
