"""Robustness maps of a hil-sweep table (docs/sweep.md "The table").

For two axes of the sweep (x, y), one PNG per figure of merit, the controllers side
by side (SP-SD, Z00, PD, as the table holds them):

  maps_rms.png         RMS x̄ after 5 s [rad], log colour scale
  maps_saturated.png   share of periods with |Δ u| >= T
  maps_peak_tau.png    peak |τ| / T
  maps_diverged.png    1 where the run diverged (non-finite, or RMS after 5 s > 1 rad)

Over every panel: the certified region (never saturated and RMS after 5 s below
--rms-bound), outlined in solid black; on the SP-SD panels, the design checker's
predictions: the sampled-data check at that rate and latency (design_sampling_ok), dashed
white, and Proposition 1's full guarantee (design_guaranteed: ε bound, input bound and
sampling), dotted magenta. A cell that more
than one run falls into (a sweep with more axes than the two drawn, or seeded samples)
shows the worst of them (largest RMS, share, peak; diverged if any diverged; certified
only if all are; predicted only if all are), and the title says so.

maps.json: per controller, the cells, which are certified and predicted, and the share of
predicted cells that are certified ("where the theory is conservative / wrong").
"""
import csv
import json
import math
import os

import numpy as np
from matplotlib.colors import LogNorm, Normalize

from . import style
from .data import BadInput
from .style import plt

FIRST_AXIS_AFTER = "controller"  # axis columns sit between these two
LAST_AXIS_BEFORE = "completed"
DIVERGED_RMS_RAD = 1.0
CONTROLLER_ORDER = ("spsd", "z00", "pd")
CONTROLLER_LABEL = {"spsd": "SP-SD", "z00": "Z00", "pd": "PD"}


def read_table(path):
    """(header, rows as dicts of strings, axis names) of a hil-sweep sweep.csv."""
    if not os.path.isfile(path):
        raise BadInput(path, "file not found (hil-sweep SPEC --out DIR writes DIR/sweep.csv)")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        rows = list(reader)
    for needed in ("run", FIRST_AXIS_AFTER, LAST_AXIS_BEFORE, "rms_error_after_5s_rad",
                   "saturated_fraction", "peak_abs_tau_Nm", "torque_limit_Nm"):
        if needed not in header:
            raise BadInput(path, f"no column {needed!r}: not a hil-sweep table")
    axes = header[header.index(FIRST_AXIS_AFTER) + 1:header.index(LAST_AXIS_BEFORE)]
    if not rows:
        raise BadInput(path, "no rows")
    return header, rows, axes


def _number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _axis_values(rows, name):
    values = [r[name] for r in rows]
    numeric = all(not math.isnan(_number(v)) for v in values)
    unique = sorted(set(values), key=_number if numeric else str)
    return unique, numeric


def _cells(rows, x, y, xs, ys, rms_bound):
    """Per controller: arrays (y × x) of worst RMS, share, peak/T, diverged, certified,
    predicted, and the number of runs per cell."""
    out = {}
    shape = (len(ys), len(xs))
    for row in rows:
        c = row["controller"]
        if c not in out:
            out[c] = {k: np.full(shape, np.nan) for k in ("rms", "saturated", "peak_tau")}
            out[c].update({k: np.zeros(shape, dtype=bool) for k in ("diverged", "given")})
            for k in ("certified", "sampling_ok", "guaranteed"):
                out[c][k] = np.ones(shape, dtype=bool)
            out[c]["runs"] = np.zeros(shape, dtype=int)
        m = out[c]
        i, j = ys.index(row[y]), xs.index(row[x])
        rms = _number(row["rms_error_after_5s_rad"])
        sat = _number(row["saturated_fraction"])
        peak = _number(row["peak_abs_tau_Nm"]) / _number(row["torque_limit_Nm"])
        diverged = (not math.isfinite(rms)) or rms > DIVERGED_RMS_RAD or row["completed"] != "1"
        m["rms"][i, j] = np.fmax(m["rms"][i, j], rms if math.isfinite(rms) else math.inf)
        m["saturated"][i, j] = np.fmax(m["saturated"][i, j], sat)
        m["peak_tau"][i, j] = np.fmax(m["peak_tau"][i, j], peak)
        m["diverged"][i, j] |= diverged
        m["given"][i, j] = True
        m["runs"][i, j] += 1
        m["certified"][i, j] &= (not diverged) and sat == 0 and rms < rms_bound
        m["sampling_ok"][i, j] &= row.get("design_sampling_ok") == "1"
        m["guaranteed"][i, j] &= row.get("design_guaranteed") == "1"
    for m in out.values():
        for k in ("certified", "sampling_ok", "guaranteed"):
            m[k] &= m["given"]
    return out


def _outline(ax, mask, colour, style_, label):
    """The boundary of a boolean (y × x) mask of cells, drawn along cell edges."""
    drawn = False
    ny, nx = mask.shape
    for i in range(ny):
        for j in range(nx):
            if not mask[i, j]:
                continue
            for di, dj, seg in ((1, 0, ((j - .5, j + .5), (i + .5, i + .5))),
                                (-1, 0, ((j - .5, j + .5), (i - .5, i - .5))),
                                (0, 1, ((j + .5, j + .5), (i - .5, i + .5))),
                                (0, -1, ((j - .5, j - .5), (i - .5, i + .5)))):
                ii, jj = i + di, j + dj
                if 0 <= ii < ny and 0 <= jj < nx and mask[ii, jj]:
                    continue
                ax.plot(seg[0], seg[1], color=colour, linestyle=style_, linewidth=1.6,
                        label=None if drawn else label)
                drawn = True


def _ticks(ax, xs, ys, x, y):
    def labels(values):
        return [f"{_number(v):.4g}" if not math.isnan(_number(v)) else v for v in values]
    step_x = max(1, len(xs) // 8)
    step_y = max(1, len(ys) // 10)
    ax.set_xticks(range(0, len(xs), step_x))
    ax.set_xticklabels(labels(xs)[::step_x], rotation=45, fontsize=7)
    ax.set_yticks(range(0, len(ys), step_y))
    ax.set_yticklabels(labels(ys)[::step_y], fontsize=7)
    ax.set_xlabel(x)
    ax.set_ylabel(y)


FIGURES = (
    ("rms", "maps_rms.png", "RMS x̄ after 5 s [rad]"),
    ("saturated", "maps_saturated.png", "saturated share of periods"),
    ("peak_tau", "maps_peak_tau.png", "peak |τ| / T"),
    ("diverged", "maps_diverged.png", f"diverged (non-finite or RMS after 5 s > {DIVERGED_RMS_RAD:g} rad)"),
)


def _chosen_axes(path, axes, x, y, rms_bound):
    """The (x, y) axes of the maps: the first two of the sweep unless given."""
    if x is None and y is None:
        if len(axes) < 2:
            raise BadInput(path, f"maps need two axes; the table has {axes or 'none'}")
        x, y = axes[0], axes[1]
    for name, flag in ((x, "--x"), (y, "--y")):
        if name not in axes:
            raise BadInput(path, f"{flag} {name!r} is not an axis of the sweep ({', '.join(axes)})")
    if x == y:
        raise BadInput(path, f"--x and --y are the same axis ({x})")
    if not rms_bound > 0:
        raise BadInput(path, f"--rms-bound must be > 0 (got {rms_bound})")
    return x, y


def _colour_scale(cells, controllers, key):
    """One colour scale for a figure's panels: log for the RMS, 0..1 for
    divergence, 0..max otherwise."""
    finite = np.concatenate([cells[c][key][np.isfinite(cells[c][key])].ravel()
                             for c in controllers]) if key != "diverged" else np.array([0, 1])
    if key == "rms":
        positive = finite[finite > 0]
        lo = positive.min() if positive.size else 1e-6
        hi = max(positive.max() if positive.size else 1.0, lo * 10)
        return LogNorm(vmin=lo, vmax=hi)
    if key == "diverged":
        return Normalize(vmin=0, vmax=1)
    return Normalize(vmin=0, vmax=max(finite.max() if finite.size else 1.0, 1e-9))


def _panel(fig, ax, c, m, key, title, norm, axes_values, rms_bound):
    """One controller's map of one figure, with the certified region and the
    design check's regions outlined."""
    xs, ys, x, y = axes_values
    grid = m[key].astype(float)
    if key == "rms":
        grid = np.where(np.isinf(grid), np.nan, grid)
    cmap = plt.get_cmap("viridis" if key != "diverged" else "Reds").copy()
    cmap.set_bad("0.6")
    image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto",
                      cmap=cmap, norm=norm, interpolation="nearest")
    _outline(ax, m["certified"], "black", "-", f"certified (sat 0, RMS < {rms_bound:g} rad)")
    if c == "spsd":
        _outline(ax, m["sampling_ok"], "white", "--", "design check: sampling ok")
        _outline(ax, m["guaranteed"], "magenta", ":", "design check: guaranteed")
    _ticks(ax, xs, ys, x, y)
    ax.set_title(f"{CONTROLLER_LABEL.get(c, c)}: {title}", fontsize=9)
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="upper right", fontsize=6, framealpha=0.7)
    fig.colorbar(image, ax=ax, shrink=0.85)


def _controller_summary(m, xs, ys):
    certified = m["certified"]
    entry = {"cells": int(m["given"].sum()), "certified_cells": int(certified.sum())}
    for k in ("sampling_ok", "guaranteed"):
        # where the theory is right, wrong (predicted but not certified) or
        # conservative (certified but not predicted)
        entry[f"{k}_cells"] = int(m[k].sum())
        entry[f"{k}_and_certified"] = int((m[k] & certified).sum())
        entry[f"{k}_not_certified"] = int((m[k] & ~certified).sum())
        entry[f"certified_not_{k}"] = int((certified & ~m[k]).sum())
    return dict(entry, **{
        "saturated_cells": int((m["saturated"] > 0).sum()),
        "diverged_cells": int(m["diverged"].sum()),
        "certified": [[xs[j], ys[i]] for i, j in zip(*np.nonzero(certified))],
        "saturated": [[xs[j], ys[i]] for i, j in zip(*np.nonzero(m["saturated"] > 0))],
        "sampling_ok": [[xs[j], ys[i]] for i, j in zip(*np.nonzero(m["sampling_ok"]))],
    })


def robustness_maps(sweep_dir, x=None, y=None, rms_bound=0.01, out_dir=None):
    """Writes the maps of SWEEP_DIR/sweep.csv into out_dir (default SWEEP_DIR); returns
    the files written."""
    path = os.path.join(sweep_dir, "sweep.csv")
    _, rows, axes = read_table(path)
    x, y = _chosen_axes(path, axes, x, y, rms_bound)
    xs, _ = _axis_values(rows, x)
    ys, _ = _axis_values(rows, y)
    cells = _cells(rows, x, y, xs, ys, rms_bound)
    controllers = [c for c in CONTROLLER_ORDER if c in cells] + \
        sorted(c for c in cells if c not in CONTROLLER_ORDER)
    others = [a for a in axes if a not in (x, y)]
    many = any(m["runs"].max() > 1 for m in cells.values())
    worst = f"; worst over {', '.join(others) or 'repeated points'}" if many else ""
    out_dir = out_dir or sweep_dir
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for key, name, title in FIGURES:
        fig, axs = plt.subplots(1, len(controllers), figsize=(4.6 * len(controllers), 4.2),
                                squeeze=False, constrained_layout=True)
        norm = _colour_scale(cells, controllers, key)
        for ax, c in zip(axs[0], controllers):
            _panel(fig, ax, c, cells[c], key, title, norm, (xs, ys, x, y), rms_bound)
        fig.suptitle(f"{os.path.basename(os.path.normpath(sweep_dir))}: {len(rows)} runs{worst}",
                     fontsize=10)
        written.append(style.save(fig, out_dir, name))
    summary = {"table": path, "x": x, "y": y, "x_values": xs, "y_values": ys,
               "rms_bound_rad": rms_bound, "diverged_rms_rad": DIVERGED_RMS_RAD,
               "worst_over": others if many else [], "controllers": {}}
    for c in controllers:
        summary["controllers"][c] = _controller_summary(cells[c], xs, ys)
    target = os.path.join(out_dir, "maps.json")
    with open(target + ".tmp", "w") as f:
        json.dump(summary, f, indent=1)
    os.replace(target + ".tmp", target)
    written.append(target)
    return written
