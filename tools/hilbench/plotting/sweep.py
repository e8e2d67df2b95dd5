"""sweep.png: heat maps over a grid of control rates × command latencies."""
import os

import numpy as np
from matplotlib.colors import LogNorm, Normalize
from matplotlib.patches import Rectangle

from . import style
from .data import (CONTROLLER_NAMES, SWEEP_COLUMNS, BadInput, metric, read_columns,
                   read_metrics, warn)
from .style import plt


def _grid(path, columns):
    """Rates, latencies, one (latency × rate) array per value column, and which cells the
    file gives (a given cell may hold inf/NaN: a diverged run)."""
    rates = np.unique(columns["rate_hz"][np.isfinite(columns["rate_hz"])])
    latencies = np.unique(columns["latency_s"][np.isfinite(columns["latency_s"])])
    if rates.size == 0 or latencies.size == 0:
        raise BadInput(path, "no finite rate_hz / latency_s values")
    values = {}
    seen = set()
    given = np.zeros((latencies.size, rates.size), dtype=bool)
    for name in SWEEP_COLUMNS[2:]:
        values[name] = np.full((latencies.size, rates.size), np.nan)
    for row in range(len(columns["rate_hz"])):
        rate, latency = columns["rate_hz"][row], columns["latency_s"][row]
        if not (np.isfinite(rate) and np.isfinite(latency)):
            warn(f"{path}: row {row + 2} has no rate/latency; skipped")
            continue
        i, j = np.searchsorted(latencies, latency), np.searchsorted(rates, rate)
        if (i, j) in seen:
            warn(f"{path}: rate {rate:g} Hz, latency {latency:g} s appears twice; "
                 "the later row is shown")
        seen.add((i, j))
        given[i, j] = True
        for name in values:
            values[name][i, j] = columns[name][row]
    return rates, latencies, values, given


def _text_colour(rgba):
    r, g, b = rgba[:3]
    return "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"


def _heat_map(fig, ax, grid, given, norm, cmap, fmt, title, rates, latencies, colour_label):
    cmap = plt.get_cmap(cmap).copy()
    cmap.set_bad("0.85")
    image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto",
                      cmap=cmap, norm=norm, interpolation="nearest")
    n_cells = grid.size
    font = 8 if n_cells <= 40 else 6 if n_cells <= 120 else 5
    for (i, j), value in np.ndenumerate(grid):
        if np.isfinite(value):
            text, colour = fmt(value), _text_colour(cmap(norm(value)))
        elif given[i, j]:  # inf or NaN in the file: the run diverged
            text, colour = "diverged", style.LIMIT_COLOUR
        else:
            text, colour = "n/a", "0.3"
        ax.text(j, i, text, ha="center", va="center", fontsize=font, color=colour)
    ax.set_xticks(range(len(rates)), [f"{r:g}" for r in rates],
                  rotation=45 if len(rates) > 6 else 0)
    ax.set_yticks(range(len(latencies)), [f"{1e3 * lat:g}" for lat in latencies])
    ax.set_xlabel("control rate (Hz)")
    ax.set_ylabel("command latency (ms)")
    ax.set_title(title, fontsize=9)
    ax.grid(False)
    bar = fig.colorbar(image, ax=ax, shrink=0.9)
    bar.set_label(colour_label, fontsize=8)
    return bar


def _rms_norm(grid):
    positive = grid[np.isfinite(grid) & (grid > 0)]
    if positive.size == 0:
        return Normalize(0, 1)
    lo, hi = positive.min(), positive.max()
    if hi <= lo * 1.0001:
        lo, hi = lo / 2, hi * 2
    return LogNorm(lo, hi, clip=True)


def sweep_figure(sweep_dir):
    path = os.path.join(sweep_dir, "sweep.csv")
    if not os.path.isdir(sweep_dir):
        raise BadInput(sweep_dir, "not a directory")
    columns = read_columns(path, SWEEP_COLUMNS, keep_inf=True)
    rates, latencies, values, given = _grid(path, columns)
    metrics = read_metrics(sweep_dir) if os.path.isfile(
        os.path.join(sweep_dir, "metrics.json")) else {}
    T_Nm = metric(metrics, "T_Nm")

    panel_width = 2.0 + 0.6 * len(rates)  # inches per heat map, room for the cell labels
    fig, axes = plt.subplots(1, 3, figsize=(min(3 * panel_width, 30),
                                            min(2.4 + 0.45 * len(latencies), 16)),
                             layout="constrained")
    rms = values["rms_error_after_5s_rad"]
    _heat_map(fig, axes[0], rms, given, _rms_norm(rms), "viridis", lambda v: f"{v:.2g}",
              r"RMS $\bar{x}$ after 5 s (rad, log colour)", rates, latencies, "rad")

    peak = values["peak_abs_tau_Nm"]
    finite = peak[np.isfinite(peak)]
    hi = max(finite.max() if finite.size else 1.0, T_Nm or 0.0)
    lo = min(finite.min() if finite.size else 0.0, hi)
    peak_norm = Normalize(lo, hi if hi > lo else lo + 1.0)
    bar = _heat_map(fig, axes[1], peak, given, peak_norm, "magma",
                    lambda v: f"{v:.3g}" + (" = T" if T_Nm and v >= T_Nm * (1 - 1e-3) else ""),
                    "peak |τ| (N·m)" + (f", T = {T_Nm:g} N·m (outlined: at T)" if T_Nm else ""),
                    rates, latencies, "N·m")
    if T_Nm is not None:
        bar.ax.axhline(T_Nm, color=style.LIMIT_COLOUR, linewidth=2)
        bar.ax.text(1.05, T_Nm, " T", transform=bar.ax.get_yaxis_transform(),
                    color=style.LIMIT_COLOUR, va="center", fontsize=8)
        at_limit = np.isfinite(peak) & (peak >= T_Nm * (1 - 1e-3))
        for i, j in zip(*np.nonzero(at_limit)):
            axes[1].add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False,
                                        edgecolor=style.LIMIT_COLOUR, linewidth=1.5))

    share = values["saturated_fraction"]
    finite = share[np.isfinite(share)]
    share_max = max(finite.max() if finite.size else 0.0, 0.01)
    _heat_map(fig, axes[2], 100 * share, given, Normalize(0, 100 * share_max), "Reds",
              lambda v: "0" if v == 0 else f"{v:.2g} %", "time saturated (%)", rates,
              latencies, "% of the run")

    about = [metrics.get("scenario"),
             CONTROLLER_NAMES.get(metrics.get("controller"), metrics.get("controller"))]
    about = ", ".join(a for a in about if a) or os.path.basename(os.path.abspath(sweep_dir))
    fig.suptitle(f"Control rate × command latency — {about}", fontsize=10)
    return [style.save(fig, sweep_dir, "sweep.png")]


def compensation_edge_figure(off_dir, on_dir, png):
    """RMS x_err after 5 s against latency, one line per rate, without (off_dir) and with
    (on_dir) latency compensation: where each line leaves the flat floor is the loop's
    stability edge in latency. Returns the file written."""
    fig, (ax, ax_sat) = plt.subplots(1, 2, figsize=(11, 4.2))
    for d, style_line, label in ((off_dir, "-o", "off"), (on_dir, "--s", "compensated")):
        path = os.path.join(d, "sweep.csv")
        cols = read_columns(path, SWEEP_COLUMNS)
        for rate in np.unique(cols["rate_hz"][np.isfinite(cols["rate_hz"])]):
            sel = cols["rate_hz"] == rate
            order = np.argsort(cols["latency_s"][sel])
            lat_ms = 1e3 * cols["latency_s"][sel][order]
            ax.semilogy(lat_ms, cols["rms_error_after_5s_rad"][sel][order], style_line, ms=4,
                        label=f"{rate:.0f} Hz, {label}")
            ax_sat.plot(lat_ms, 100 * cols["saturated_fraction"][sel][order], style_line, ms=4,
                        label=f"{rate:.0f} Hz, {label}")
    ax.set_xlabel("command latency L [ms]")
    ax.set_ylabel("RMS x_err after 5 s [rad]")
    ax.set_title("stability edge in latency")
    ax_sat.set_xlabel("command latency L [ms]")
    ax_sat.set_ylabel("saturated periods [%]")
    for a in (ax, ax_sat):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
