"""Figures of the benchmark results: run time against error (``accuracy.png``).

Drawn from ``results.json`` by :func:`write_figures`, which :mod:`benchmarks.run` calls
after each section; ``python -m benchmarks.figures [folder]`` redraws them.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

_MARKERS = {0.3: "o", 0.8: "s"}
_COLOURS = {"TBBM corotational": "C0", "TBBM incremental": "C1", "legacy EDEM": "C3"}


def _cantilever(ax, rows: list[dict]) -> None:
    for bond, colour in _COLOURS.items():
        sel = [r for r in rows if r["bond"] == bond]
        for f in sorted({r["dt_factor"] for r in sel}):
            pts = sorted((r for r in sel if r["dt_factor"] == f), key=lambda r: r["particles"])
            ax.loglog([r["wall_s"] for r in pts], [r["rel_error"] for r in pts], "-",
                      marker=_MARKERS.get(f, "^"), color=colour, mfc="none",
                      label=f"{bond}, dt factor {f:g}")
            for r in pts:
                ax.annotate(str(r["particles"]), (r["wall_s"], r["rel_error"]), fontsize=6,
                            xytext=(3, 2), textcoords="offset points", color=colour)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative error of the tip deflection")
    ax.set_title("Case C cantilever (labels: particles)", fontsize=9)
    ax.legend(fontsize=6, loc="center left")


def _compression(ax, rows: list[dict]) -> None:
    keys = (("f_c_rel_error", "f_c", "o"), ("eps_c_rel_error", "eps_c", "s"),
            ("E_c04_rel_error", "E_c(0.4)", "^"))
    def group(r):
        model = r.get("bond_model", "tbbm")
        return r["diameter_mm"], r["formulation"] if model == "tbbm" else "legacy EDEM bond"

    groups = sorted({group(r) for r in rows})
    for g, (d, form) in enumerate(groups):
        sel = sorted((r for r in rows if group(r) == (d, form) and r[keys[0][0]] > 0),
                     key=lambda r: r["wall_s"])
        for key, name, marker in keys:
            ax.loglog([r["wall_s"] for r in sel], [r[key] for r in sel], "-", marker=marker,
                      color=f"C{g}", mfc="none", label=f"{name}, {d:g} mm, {form}")
        for r in sel:
            ax.annotate(f"{r['dt_s']:g}", (r["wall_s"], r[keys[0][0]]), fontsize=6,
                        xytext=(3, 2), textcoords="offset points", color=f"C{g}")
    ax.set_xlabel("wall time, one thread (s)")
    ax.set_ylabel("relative difference from the TBBM at the smallest step")
    ax.set_title("Compression test (labels: dt in s)", fontsize=9)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))


def write_figures(res: dict, out: Path) -> list[Path]:
    """Draw the figures whose sections are in ``res`` into ``out``; returns the files."""
    sec = res.get("sections", {})
    acc = sec.get("accuracy", {}).get("result", {}).get("rows")
    comp = sec.get("compress_accuracy", {}).get("result", {}).get("rows")
    if not acc and not comp:
        return []
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    if acc:
        _cantilever(axes[0], acc)
    if comp and "diameter_mm" in comp[0]:
        _compression(axes[1], comp)
    fig.tight_layout()
    path = Path(out) / "accuracy.png"
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return [path]


if __name__ == "__main__":
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent)
    print(write_figures(json.loads((folder / "results.json").read_text()), folder))
