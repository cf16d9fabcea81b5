"""Render one frame of a rerun recording (``.rrd``) to a PNG with matplotlib.

    python examples/render_recording.py runs/plate/recording.rrd docs/recording.png [STEP]

Reads the particles (positions, colours, damage), the intact bonds and the cracks
that :class:`dem.io.RerunRecorder` logged up to the last frame (or ``STEP``) and
draws them as the 3D view shows them, with the colour scale of the particles and one
legend entry per failure mode: a picture for a report when no viewer is at hand.
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection  # noqa: E402
from rerun.chunk import RrdReader  # noqa: E402

MODE_NAMES = ("compression", "tension", "shear", "other")


def latest(path, entity: str, column: str, step: int | None):
    """The value of ``column`` of ``entity`` at the last step <= ``step``, and that step."""
    best, best_step = None, -1
    for ch in RrdReader(path).stream():
        if ch.entity_path != entity:
            continue
        rb = ch.to_record_batch()
        if column not in rb.schema.names:
            continue
        steps = rb.column("step").to_pylist() if "step" in rb.schema.names else [-1] * len(rb)
        values = rb.column(column).to_pylist()
        for s, v in zip(steps, values):
            if v is not None and (step is None or s <= step) and s >= best_step:
                best, best_step = v, s
    return best, best_step


def cracks(path, step: int | None) -> dict[str, np.ndarray]:
    """Crack points (midpoints of the broken bonds) logged up to ``step``, by mode: the
    recorder logs each frame's new cracks once, under ``/world/cracks/<mode>/step<N>``."""
    found: dict[str, list] = {}
    for ch in RrdReader(path).stream():
        parts = ch.entity_path.split("/")
        if len(parts) != 5 or parts[2] != "cracks":
            continue
        rb = ch.to_record_batch()
        if "Points3D:positions" not in rb.schema.names:
            continue
        steps = rb.column("step").to_pylist()
        for s, v in zip(steps, rb.column("Points3D:positions").to_pylist()):
            if v and (step is None or s <= step):
                found.setdefault(parts[3], []).extend(v)
    return {mode: np.asarray(v) for mode, v in found.items()}


def unpack_rgba(values) -> np.ndarray:
    c = np.asarray(values, np.uint32)
    return np.column_stack([(c >> 24) & 255, (c >> 16) & 255, (c >> 8) & 255]) / 255.0


def main(src: str, dst: str, step: int | None = None) -> None:
    pos, at = latest(src, "/world/particles", "Points3D:positions", step)
    if pos is None:
        raise SystemExit(f"{src} has no /world/particles positions")
    pos = np.asarray(pos)
    cols, _ = latest(src, "/world/particles", "Points3D:colors", at)
    strips, _ = latest(src, "/world/bonds", "LineStrips3D:strips", at)
    broken = cracks(src, at)
    fig = plt.figure(figsize=(8, 6))
    ax = fig.add_subplot(projection="3d")
    if strips:
        segs = np.asarray(strips, float)
        ax.add_collection3d(Line3DCollection(segs, colors="0.55", linewidths=0.4))
    c = unpack_rgba(cols) if cols is not None else "C0"
    ax.scatter(pos[:, 0], pos[:, 1], pos[:, 2], c=c, s=6, depthshade=False)
    from dem.io.colours import MODE_COLOURS, lut

    for k, mode in enumerate(MODE_NAMES, start=1):
        cp = broken.get(mode)
        if cp is not None and len(cp):
            ax.scatter(cp[:, 0], cp[:, 1], cp[:, 2], color=MODE_COLOURS[k] / 255.0, s=40,
                       marker="x", depthshade=False, label=f"{len(cp)} bonds broken in {mode}")
    if broken:
        ax.legend(loc="upper left", fontsize=8)
    legend_text, _ = latest(src, "/legend", "TextDocument:text", at)
    line = next((ln for ln in (legend_text[0] if isinstance(legend_text, list) else
                               legend_text or "").splitlines()
                 if ln.startswith("- particles:")), None)
    if line is not None and cols is not None:  # the particles' colour scale, as recorded
        import matplotlib as mpl

        what, rest = line[len("- particles: "):].split(" from ", 1)
        lo, hi = (float(x) for x in rest.split(",")[0].split(" to "))
        cmap = mpl.colors.ListedColormap(lut(rest.split(", ")[1].split()[0]) / 255.0)
        fig.colorbar(mpl.cm.ScalarMappable(mpl.colors.Normalize(lo, hi), cmap), ax=ax,
                     shrink=0.6, pad=0.1, label=f"particles: {what}")
    span = np.ptp(pos, axis=0).max()
    mid = pos.mean(axis=0)
    for set_lim, k in ((ax.set_xlim, 0), (ax.set_ylim, 1)):
        set_lim(mid[k] - span / 2, mid[k] + span / 2)
    ax.set_zlim(pos[:, 2].min() - 0.05 * span, pos[:, 2].max() + 0.05 * span)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.view_init(elev=28, azim=-60)
    ax.set_title(f"{src.rsplit('/', 1)[-1]} at step {at}: coloured as recorded")
    fig.savefig(dst, dpi=120, bbox_inches="tight")
    print(f"wrote {dst} (step {at})")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else None)
