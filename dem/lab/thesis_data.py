"""The thesis' parametric results as data: its tables, and its figures' trends as claims.

``dem/lab/data/thesis_studies.toml`` holds what the EBPM thesis reports for each study of
its Chapter 5 (and the reference run of Chapter 4): the parameter varied, the values it
ran, its tables' numbers in the order of those values, and each statement it makes on a
trend (``direction``: increasing, decreasing, none, peak, saturating or nonlinear), with
the sentence it comes from. :func:`thesis_studies` reads it into :class:`ThesisStudy`
objects; the study runner (:mod:`dem.lab.studies`) sets our results beside them.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from ..errors import InputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - python 3.10
    import tomli as tomllib

DATA = Path(__file__).parent / "data" / "thesis_studies.toml"

#: the trend shapes a claim may state
DIRECTIONS = ("increasing", "decreasing", "none", "peak", "saturating", "nonlinear",
              "linear")
#: the bulk quantities a claim or a table column may name, with their units
QUANTITIES = {"f_c": "MPa", "eps_c": "", "E_c": "GPa", "nu": "", "broken": "%",
              "tension_share": "%", "failure_mode": "", "residual": "MPa", "other": ""}


@dataclass(frozen=True)
class Claim:
    """One statement of the thesis on how a quantity moves with a study's parameter."""

    quantity: str
    direction: str
    text: str
    figure: str = ""
    change: float | None = None
    at: str = ""
    parameter: str = ""  # the row of a summary table the claim is about
    over: tuple[float, float] | None = None  # the values ``change`` is between (thesis'
    # units; default: the study's first and last value)


@dataclass(frozen=True)
class ThesisStudy:
    """One study of the thesis: the parameter, its values (thesis units), its tables
    (``table``: column -> values in the order of ``values``) and its claims."""

    id: str
    title: str
    section: str
    parameter: str
    unit: str
    to_si: float
    reference_value: float | None
    values: tuple[float, ...]
    values_note: str = ""
    figures: tuple[str, ...] = ()
    figure_titles: tuple[str, ...] = ()
    tables: tuple[str, ...] = ()
    table: dict[str, tuple[float, ...]] = field(default_factory=dict)
    table_source: str = ""
    claims: tuple[Claim, ...] = ()
    base: tuple[tuple[str, float], ...] = ()  # changes of the reference every run makes

    @property
    def runnable(self) -> bool:
        """Whether the study varies a parameter with values (summaries do not)."""
        return bool(self.parameter) and len(self.values) > 0

    def thesis_column(self, name: str) -> tuple[float, ...] | None:
        """A table column, or None when the table does not have it."""
        col = self.table.get(name)
        return None if col is None else tuple(float(v) for v in col)


def _claim(d: dict, where: str) -> Claim:
    for key in ("quantity", "direction", "text"):
        if key not in d:
            raise InputError(f"{where}: a claim lacks {key!r}")
    if d["direction"] not in DIRECTIONS:
        raise InputError(f"{where}: direction {d['direction']!r} is not one of {DIRECTIONS}")
    change = d.get("change")
    over = d.get("over")
    if over is not None and not (isinstance(over, list | tuple) and len(over) == 2
                                 and all(isinstance(v, int | float) for v in over)
                                 and change is not None):
        raise InputError(f"{where}: a claim's 'over' must be two of the study's values, "
                         f"with a 'change' (got over = {over!r})")
    return Claim(quantity=str(d["quantity"]), direction=str(d["direction"]),
                 text=str(d["text"]), figure=str(d.get("figure", "")),
                 change=None if change is None else float(change), at=str(d.get("at", "")),
                 parameter=str(d.get("parameter", "")),
                 over=None if over is None else (float(over[0]), float(over[1])))


def _study(d: dict) -> ThesisStudy:
    where = f"study {d.get('id', '?')!r}"
    values = tuple(float(v) for v in d.get("values", ()))
    table_raw = dict(d.get("table", {}))
    source = str(table_raw.pop("source", ""))
    table = {}
    for name, col in table_raw.items():
        if not isinstance(col, list):
            continue  # notes and other scalars of the table
        if values and len(col) != len(values):
            raise InputError(f"{where}: table column {name!r} has {len(col)} entries for "
                             f"{len(values)} values")
        table[name] = tuple(float(v) if v is not None else math.nan for v in col)
    ref = d.get("reference_value")
    return ThesisStudy(
        id=str(d["id"]), title=str(d.get("title", d["id"])), section=str(d.get("section", "")),
        parameter=str(d.get("parameter", "")), unit=str(d.get("unit", "")),
        to_si=float(d.get("to_si", 1.0)),
        reference_value=None if ref is None or ref == "" else float(ref), values=values,
        values_note=str(d.get("values_note", "")),
        figures=tuple(str(f) for f in d.get("figures", ())),
        figure_titles=tuple(str(f) for f in d.get("figure_titles", ())),
        tables=tuple(str(t) for t in d.get("tables", ())), table=table, table_source=source,
        claims=_claims(d, where, values))


def _claims(d: dict, where: str, values: tuple[float, ...]) -> tuple[Claim, ...]:
    claims = tuple(_claim(c, where) for c in d.get("claim", ()))
    for c in claims:
        if c.over is not None and not all(any(math.isclose(v, w) for w in values)
                                          for v in c.over):
            raise InputError(f"{where}: a claim's 'over' {c.over} must be two of the "
                             f"study's values {values}")
    return claims


@lru_cache(maxsize=4)
def _load(path: str) -> dict:
    with open(path, "rb") as fh:
        return tomllib.load(fh)


def thesis_data(path: str | Path = DATA) -> dict:
    """The whole data file as parsed TOML (a fresh copy)."""
    import copy

    return copy.deepcopy(_load(str(path)))


def thesis_studies(path: str | Path = DATA) -> dict[str, ThesisStudy]:
    """Every study of the data file, by id, in the file's order."""
    out: dict[str, ThesisStudy] = {}
    for d in thesis_data(path).get("study", []):
        s = _study(d)
        if s.id in out:
            raise InputError(f"study id {s.id!r} appears twice in {path}")
        out[s.id] = s
    return out


def thesis_reference(path: str | Path = DATA) -> dict[str, float]:
    """The thesis' reference run (``f_c`` MPa, ``eps_c``, ``E_c`` GPa, ``nu``...)."""
    ref = thesis_data(path).get("reference", {})
    return {k: float(v) for k, v in ref.items() if isinstance(v, int | float)}
