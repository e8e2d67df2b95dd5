"""Drawing helpers shared by the figures: Δ shading, ±T lines, decimation, saving."""
import os

import matplotlib

matplotlib.use("Agg")  # files only, never a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 150
FAULT_COLOUR = "tab:orange"
LIMIT_COLOUR = "tab:red"
REFERENCE_STYLE = dict(color="black", linestyle="--", linewidth=1.0, alpha=0.8)
# Lines longer than this many points are reduced to a min/max envelope before drawing:
# a 10 kHz, 100 s log has 1e6 samples, far more than a 150 dpi figure has pixels.
MAX_POINTS = 6000
DELTA_TOL = 1e-9  # Δ is piecewise constant; anything closer to 1 counts as no fault

plt.rcParams.update({
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "legend.fontsize": 8,
    "legend.framealpha": 0.85,
    "axes.titlesize": 10,
    "agg.path.chunksize": 20000,
})


def envelope(t, y, max_points=MAX_POINTS):
    """(t, y) reduced to at most max_points samples keeping each bucket's min and max.

    Peaks survive (a saturation spike must stay visible), unlike plain striding.
    """
    n = len(t)
    if n <= max_points:
        return t, y
    buckets = max_points // 2
    edges = np.linspace(0, n, buckets + 1).astype(int)
    keep = []
    for start, stop in zip(edges[:-1], edges[1:]):
        chunk = y[start:stop]
        if chunk.size == 0:
            continue
        if np.all(np.isnan(chunk)):
            keep.append(start)
            continue
        lo, hi = start + np.nanargmin(chunk), start + np.nanargmax(chunk)
        keep.extend((lo, hi) if lo <= hi else (hi, lo))
    keep = np.unique(np.asarray(keep))
    return t[keep], y[keep]


def in_window(t, t0=None, t1=None):
    mask = np.ones(len(t), dtype=bool)
    if t0 is not None:
        mask &= t >= t0
    if t1 is not None:
        mask &= t <= t1
    return mask


def line(ax, t, y, t0=None, t1=None, **style):
    """Plot y(t) restricted to [t0, t1], decimated to what the axes can show."""
    mask = in_window(t, t0, t1)
    tt, yy = envelope(t[mask], y[mask])
    return ax.plot(tt, yy, **style)


def delta_segments(t, delta):
    """[(t_start, t_end, Δ)] for each stretch of constant Δ."""
    d = np.where(np.isnan(delta), 1.0, delta)
    change = np.flatnonzero(np.abs(np.diff(d)) > DELTA_TOL) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [len(d) - 1]))
    return [(t[s], t[e], d[s]) for s, e in zip(starts, ends)]


def shade_delta(ax, t, delta, annotate=True, legend=True):
    """Shade where Δ(t) < 1, darker for a deeper loss; label each stretch with its Δ."""
    segments = [s for s in delta_segments(t, delta) if s[2] < 1.0 - DELTA_TOL]
    if not segments:
        return False
    label = "Δ(t) < 1 (loss of effectiveness)" if legend else None
    if len(segments) > 40:  # Δ not piecewise constant: plain band, no labels
        ax.fill_between(t, 0, 1, where=np.nan_to_num(delta, nan=1.0) < 1.0 - DELTA_TOL,
                        transform=ax.get_xaxis_transform(), color=FAULT_COLOUR, alpha=0.15,
                        linewidth=0, label=label)
        return True
    x_span = (t[-1] - t[0]) or 1.0
    for t_start, t_end, value in segments:
        ax.axvspan(t_start, t_end, color=FAULT_COLOUR, alpha=0.08 + 0.3 * (1.0 - value),
                   linewidth=0, label=label)
        label = None
        if annotate and (t_end - t_start) / x_span > 0.04:
            ax.text(0.5 * (t_start + t_end), 0.985, f"Δ = {value:.3g}",
                    transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=7,
                    color="saddlebrown")
    return True


def limit_lines(ax, T_Nm, label=True):
    """Dashed ±T lines (actuator limit)."""
    if T_Nm is None:
        return
    ax.axhline(T_Nm, color=LIMIT_COLOUR, linestyle="--", linewidth=0.9,
               label=f"±T = ±{T_Nm:g} N·m" if label else None)
    ax.axhline(-T_Nm, color=LIMIT_COLOUR, linestyle="--", linewidth=0.9)


def metrics_box(ax, lines, loc="lower right"):
    """A small text box with summary numbers."""
    if not lines:
        return
    positions = {"lower right": (0.99, 0.02, "right", "bottom"),
                 "upper right": (0.99, 0.98, "right", "top"),
                 "lower left": (0.01, 0.02, "left", "bottom"),
                 "upper left": (0.01, 0.98, "left", "top")}
    x, y, ha, va = positions[loc]
    ax.text(x, y, "\n".join(lines), transform=ax.transAxes, ha=ha, va=va, fontsize=7,
            family="monospace", bbox=dict(boxstyle="round", facecolor="white", alpha=0.85,
                                          edgecolor="0.7"))


def save(fig, directory, name):
    """Write fig as directory/name and return the path."""
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, name)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path
