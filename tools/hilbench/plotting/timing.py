"""Real-time behaviour of a run: firmware wake-up latency, compute time, command latency."""
import os

import numpy as np

from . import style
from .data import (CONTROLLER_NAMES, CYCLICTEST_COLUMNS, TIMING_COLUMNS, BadInput,
                   read_columns, read_latency, read_metrics)
from .style import plt

MARKS = (("p50", 50.0), ("p99", 99.0), ("p99.9", 99.9))


def _marks(values):
    finite = values[np.isfinite(values)]
    marks = [(name, np.percentile(finite, q)) for name, q in MARKS]
    marks.append(("max", finite.max()))
    return marks


def _draw_marks(ax, marks, unit, colour="black"):
    """Vertical lines at the percentiles, labelled at staggered heights."""
    for k, (name, value) in enumerate(marks):
        ax.axvline(value, color=colour, linestyle=":" if name != "max" else "--",
                   linewidth=1.0)
        ax.text(value, 0.97 - 0.09 * k, f" {name} {value:.4g} {unit}",
                transform=ax.get_xaxis_transform(), fontsize=7, ha="left", va="top",
                color=colour, bbox=dict(facecolor="white", alpha=0.7, edgecolor="none",
                                        pad=0.5))


def _bins(*samples, count=150):
    finite = np.concatenate([s[np.isfinite(s)] for s in samples])
    lo, hi = finite.min(), finite.max()
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    return np.linspace(lo, hi, count + 1)


def _share_hist(ax, values, bins, **kwargs):
    finite = values[np.isfinite(values)]
    ax.hist(finite, bins=bins, weights=np.full(finite.size, 1.0 / finite.size), **kwargs)


def _label_histogram(ax, xlabel, title):
    """Log share axis, labels, legend below."""
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("share of periods per bin")
    ax.set_title(title)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)


def _timing_block(metrics):
    block = metrics.get("timing")
    if not isinstance(block, dict):
        return []
    lines = [f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}"
             for k, v in block.items() if isinstance(v, (int, float, str))]
    return ["metrics.json timing:"] + lines[:10] if lines else []


def _name(run_dir, metrics):
    controller = metrics.get("controller")
    parts = [metrics.get("scenario"), CONTROLLER_NAMES.get(controller, controller)]
    return " — ".join(p for p in parts if p) or os.path.basename(os.path.abspath(run_dir))


def histogram_figure(run_dir, timing, metrics):
    wake_us = timing["wake_latency_ns"] / 1e3
    overruns = int(np.count_nonzero(np.nan_to_num(timing["overrun"])))
    cyclictest_path = os.path.join(run_dir, "cyclictest.csv")
    cyclictest = None
    if os.path.isfile(cyclictest_path):
        cyclictest = read_columns(cyclictest_path, CYCLICTEST_COLUMNS)["latency_us"]

    fig, ax = plt.subplots(figsize=(8, 4.4), layout="constrained")
    bins = _bins(wake_us, *([cyclictest] if cyclictest is not None else []))
    _share_hist(ax, wake_us, bins, color="tab:blue", alpha=0.75,
                label=f"firmware wake-up latency ({wake_us.size} periods, "
                      f"{overruns} overruns)")
    if cyclictest is not None:
        ct = _marks(cyclictest)
        _share_hist(ax, cyclictest, bins, histtype="step", color="tab:red", linewidth=1.2,
                    label=f"cyclictest ({cyclictest.size} samples): p99 {ct[1][1]:.4g} µs, "
                          f"max {ct[3][1]:.4g} µs")
    _draw_marks(ax, _marks(wake_us), "µs")
    _label_histogram(ax, "wake-up latency (µs)", f"Wake-up latency — {_name(run_dir, metrics)}")
    style.metrics_box(ax, _timing_block(metrics), loc="upper right")
    return style.save(fig, run_dir, "timing_hist.png")


def trace_figure(run_dir, timing, metrics):
    index = timing["period"]
    over = np.nan_to_num(timing["overrun"]) != 0
    panels = (("wake_latency_ns", "wake-up latency (µs)", "tab:blue"),
              ("compute_ns", "compute time (µs)", "tab:green"),
              ("period_ns", "period (µs)", "tab:purple"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 6.4), sharex=True,
                             layout="constrained")
    for ax, (column, label, colour) in zip(axes, panels):
        values = timing[column] / 1e3
        style.line(ax, index, values, color=colour, linewidth=0.6)
        finite = values[np.isfinite(values)]
        ax.set_ylabel(label)
        ax.set_title(f"median {np.median(finite):.4g} µs, max {finite.max():.4g} µs",
                     fontsize=8, loc="right")
        if over.any():
            ax.plot(index[over], values[over], "x", color=style.LIMIT_COLOUR, markersize=4,
                    label=f"overrun ({int(over.sum())})")
            ax.legend(loc="upper left", fontsize=7)
    axes[-1].set_xlabel("control period (index)")
    fig.suptitle(f"Per-period timing — {_name(run_dir, metrics)}"
                 + ("" if over.any() else " (no overruns)"), fontsize=10)
    return style.save(fig, run_dir, "timing_trace.png")


def latency_figure(run_dir, latency_s, source, metrics):
    latency_ms = latency_s * 1e3
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    finite = latency_ms[np.isfinite(latency_ms)]
    if finite.size == 0:
        raise BadInput(source, "no finite command latency values")
    _share_hist(ax, latency_ms, _bins(latency_ms, count=100), color="tab:orange",
                alpha=0.8, label=f"command latency ({finite.size} periods, "
                                 f"from {os.path.basename(source)})")
    _draw_marks(ax, _marks(latency_ms), "ms")
    _label_histogram(ax, "command latency (ms)", f"Command latency — {_name(run_dir, metrics)}")
    return style.save(fig, run_dir, "latency_hist.png")


def timing_figures(run_dir):
    if not os.path.isdir(run_dir):
        raise BadInput(run_dir, "not a directory")
    timing = read_columns(os.path.join(run_dir, "timing.csv"), TIMING_COLUMNS)
    metrics = read_metrics(run_dir) if os.path.isfile(
        os.path.join(run_dir, "metrics.json")) else {}
    written = [histogram_figure(run_dir, timing, metrics),
               trace_figure(run_dir, timing, metrics)]
    latency_s, source = read_latency(run_dir)
    if latency_s is not None:
        written.append(latency_figure(run_dir, latency_s, source, metrics))
    return written
