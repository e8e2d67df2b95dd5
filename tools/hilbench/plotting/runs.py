"""Figures of closed-loop runs, after the paper's Figs. 1-4.

Per run: error.png (Fig. 1), input.png (Fig. 2), tracking.png, theta.png.
Several runs: compare_error.png (Fig. 3) and compare_input.png (Fig. 4).
"""
import numpy as np

from . import style
from .data import metric, warn
from .style import plt

STEADY_STATE_S = 5.0  # metrics.json's "after 5 s" figures start here
# Candidate places for the steady-state inset, in axes fractions [x0, y0, width, height];
# the first one that covers no data point is used, else the zoom becomes a panel below.
INSET_BOXES = ((0.40, 0.07, 0.57, 0.40), (0.40, 0.53, 0.57, 0.40),
               (0.50, 0.07, 0.47, 0.32), (0.50, 0.61, 0.47, 0.32))
# metrics.json keys shown above a single run's error figure.
ERROR_METRICS = ((r"RMS $\bar{x}$ after 5 s", "rms_error_after_5s_rad"),
                 (r"max $|\bar{x}|$ after 5 s", "max_abs_error_after_5s_rad"),
                 (r"final $|\bar{x}|$", "final_abs_error_rad"))
# What the logged estimates stand for, per controller. SP-SD: the weights of the regressor
# X = [ẍ_d, ẋ_d, tanh(βẋ_d), g(x)], ideally θ*/Δ (docs/paper_notes.md, eq. (5)); Z00 logs its
# scalar φ̂ (f_c estimate) in the first column; PD logs its fixed nominal θ.
THETA_MEANING = {
    "SP-SD": (r"weight of $\ddot{x}_d$, ideally m/Δ", r"weight of $\dot{x}_d$, ideally f_v/Δ",
              r"weight of tanh(β$\dot{x}_d$), ideally f_c/Δ", "weight of g(x), ideally α/Δ"),
    "Z00": (r"$\hat{\phi}$, estimate of f_c", "unused", "unused", "unused"),
    "PD": ("fixed nominal",) * 4,
}
THETA_UNITS = {"SP-SD": ("kg·m²", "N·m·s/rad", "N·m", "N·m"), "Z00": ("N·m", "", "", "")}


def references_for(run, references):
    """The references that belong to a run: by controller id in the file name, else all."""
    if len(references) <= 1:
        return list(references)
    key = str(run.metrics.get("controller", "")).lower()
    matched = [r for r in references if key and key in r.name.lower()]
    return matched or list(references)


def _reference_label(reference, references):
    base = "reference (continuous-time)"
    return base if len(references) == 1 else f"{base}: {reference.name}"


def _legend_below(ax, ncol=None):
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.14),
                  ncol=ncol or min(len(handles), 3), frameon=False)


def _series_error(runs, references, colours):
    """[(t, x̄, style)] for the runs and their references."""
    series = []
    for run, colour in zip(runs, colours):
        label = r"$\bar{x} = x - x_d$" if len(runs) == 1 else run.label
        if len(runs) > 1:
            rms = metric(run.metrics, "rms_error_after_5s_rad")
            if rms is not None:
                label += f" (RMS after 5 s: {rms:.2g} rad)"
        series.append((run.log["t_s"], run.log["x_err_rad"],
                       dict(color=colour, linewidth=1.0, label=label)))
    for reference in references:
        colour = "black"
        if len(runs) > 1:  # colour a reference like the run it belongs to
            owners = [c for run, c in zip(runs, colours)
                      if reference in references_for(run, references)]
            colour = owners[0] if len(owners) == 1 else "black"
        series.append((reference.data["t_s"], reference.data["x_err_rad"],
                       dict(style.REFERENCE_STYLE, color=colour,
                            label=_reference_label(reference, references))))
    return series


def _draw(ax, series, t0=None, t1=None, labels=True):
    for t, y, line_style in series:
        kwargs = dict(line_style)
        if not labels:
            kwargs.pop("label", None)
        style.line(ax, t, y, t0, t1, **kwargs)


def _steady_state_is_small(series):
    """True when a zoom on t ≥ 5 s shows something the full scale hides."""
    t_end = max(np.nanmax(t) for t, _, _ in series)
    if t_end < 3 * STEADY_STATE_S:
        return False
    overall = max(np.nanmax(np.abs(y)) for _, y, _ in series)
    late = max(np.nanmax(np.abs(y[t >= STEADY_STATE_S]), initial=0.0) for t, y, _ in series)
    return overall > 0 and late < 0.25 * overall


def _free_inset_box(ax, series, levels=()):
    """The first INSET_BOXES entry under which no data point (nor level line) lies."""
    x_lo, x_hi = ax.get_xlim()
    y_lo, y_hi = ax.get_ylim()
    across = np.linspace(x_lo, x_hi, 400)
    series = list(series) + [(across, np.full_like(across, level), None) for level in levels]
    points = []
    for t, y, _ in series:
        tt, yy = style.envelope(t, y)
        points.append(np.column_stack(((tt - x_lo) / (x_hi - x_lo),
                                       (yy - y_lo) / (y_hi - y_lo))))
    points = np.vstack(points)
    margin = 0.02
    for x0, y0, w, h in INSET_BOXES:
        inside = ((points[:, 0] > x0 - margin) & (points[:, 0] < x0 + w + margin)
                  & (points[:, 1] > y0 - margin) & (points[:, 1] < y0 + h + margin))
        if not inside.any():
            return (x0, y0, w, h)
    return None


def _zoom_limits(ax, series):
    late = np.concatenate([y[t >= STEADY_STATE_S] for t, y, _ in series])
    late = late[np.isfinite(late)]
    if late.size:
        lo, hi = late.min(), late.max()
        pad = 0.1 * (hi - lo) or 1e-6
        ax.set_ylim(lo - pad, hi + pad)
    t_end = max(np.nanmax(t) for t, _, _ in series)
    ax.set_xlim(STEADY_STATE_S, t_end)


def _zoom_inset(ax, series, t, delta, levels=()):
    """Put a steady-state zoom (t ≥ 5 s) where it hides no data; False if nowhere.

    levels: y values of horizontal lines (±T) the zoom must not hide either.
    """
    box = _free_inset_box(ax, series, levels)
    if box is None:
        return False
    inset = ax.inset_axes(box)
    style.shade_delta(inset, t, delta, annotate=False, legend=False)
    _draw(inset, series, t0=STEADY_STATE_S, labels=False)
    _zoom_limits(inset, series)
    inset.set_title(f"zoom: t ≥ {STEADY_STATE_S:g} s", fontsize=7, pad=2)
    inset.tick_params(labelsize=6)
    inset.set_facecolor((1, 1, 1, 0.92))
    return True


def error_figure(runs, references, out_dir, name, title):
    """Position error x̄(t) (Fig. 1 / Fig. 3) with a steady-state zoom when useful."""
    colours = [f"C{i}" for i in range(len(runs))]
    series = _series_error(runs, references, colours)
    t, delta = runs[0].log["t_s"], runs[0].log["delta"]
    zoom = _steady_state_is_small(series)

    def main_axes(ax):
        style.shade_delta(ax, t, delta)
        _draw(ax, series)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(r"$\bar{x} = x - x_d$ (rad)")
        ax.set_title(title)

    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    main_axes(ax)
    if zoom and not _zoom_inset(ax, series, t, delta):
        # No free corner: the zoom goes into its own panel below.
        plt.close(fig)
        fig, (ax, ax_zoom) = plt.subplots(2, 1, figsize=(8, 6.4), layout="constrained",
                                          gridspec_kw=dict(height_ratios=(2, 1)))
        main_axes(ax)
        style.shade_delta(ax_zoom, t, delta, annotate=False, legend=False)
        _draw(ax_zoom, series, t0=STEADY_STATE_S, labels=False)
        _zoom_limits(ax_zoom, series)
        ax_zoom.set_xlabel("t (s)")
        ax_zoom.set_ylabel(r"$\bar{x}$ (rad)")
        ax_zoom.set_title(f"steady state, t ≥ {STEADY_STATE_S:g} s", fontsize=9)
    if len(runs) == 1:
        m = runs[0].metrics
        summary = "   ".join(f"{name}: {metric(m, key):.3g} rad" for name, key in ERROR_METRICS
                               if metric(m, key) is not None)
        ax.text(0.0, 1.0, summary, transform=ax.transAxes, ha="left", va="bottom",
                fontsize=7, color="0.3")
        ax.set_title(title, pad=14)
    _legend_below(ax, ncol=1 if len(runs) > 1 else None)
    return style.save(fig, out_dir, name)


def _series_input(run, references):
    """[(t, y, style)] for u, τ and the references' u (and τ where it differs)."""
    log = run.log
    series = [(log["t_s"], log["u_Nm"], dict(color="tab:blue", linewidth=0.9,
                                              label="u (computed)")),
              (log["t_s"], log["tau_Nm"], dict(color="tab:green", linewidth=1.1,
                                                label="τ (actuator output)"))]
    for reference in references:
        data = reference.data
        ref_label = _reference_label(reference, references)
        series.append((data["t_s"], data["u_Nm"],
                       dict(style.REFERENCE_STYLE, label=f"{ref_label}, u")))
        if np.nanmax(np.abs(data["u_Nm"] - data["tau_Nm"])) > 1e-6:  # Δ < 1 or saturated
            series.append((data["t_s"], data["tau_Nm"],
                           dict(style.REFERENCE_STYLE, linestyle=":", label=f"{ref_label}, τ")))
    return series


def _input_summary(run):
    m, log = run.metrics, run.log
    peak_u = metric(m, "peak_abs_u_Nm")
    peak_tau = metric(m, "peak_abs_tau_Nm")
    share = metric(m, "saturated_fraction")
    if peak_u is None:
        peak_u = float(np.nanmax(np.abs(log["u_Nm"])))
    if peak_tau is None:
        peak_tau = float(np.nanmax(np.abs(log["tau_Nm"])))
    text = f"peak |u| {peak_u:.3g} N·m, peak |τ| {peak_tau:.3g} N·m"
    if share is not None:
        text += f", saturated {100 * share:.2g} % of the time"
    return text


def _first_seconds(runs, first_s):
    t_start = min(np.nanmin(r.log["t_s"]) for r in runs)
    duration = max(np.nanmax(r.log["t_s"]) for r in runs) - t_start
    return t_start, t_start + min(first_s, 0.25 * duration if duration > 0 else first_s)


def _fit_limits(axes, runs):
    """Common y-limits that keep ±T visible with a margin."""
    lo, hi = zip(*(ax.get_ylim() for ax in axes))
    lo, hi = min(lo), max(hi)
    limits = [r.T_Nm for r in runs if r.T_Nm is not None]
    if limits:
        T = max(limits)
        lo, hi = min(lo, -1.1 * T), max(hi, 1.1 * T)
    for ax in axes:
        ax.set_ylim(lo, hi)


def input_figure(runs, references_of, out_dir, name, title, first_s):
    """Computed u against actuator output τ (Fig. 2 / Fig. 4), first seconds on the right.

    references_of(run) gives the references drawn with that run. One row per run.
    """
    rows = len(runs)
    fig, axes = plt.subplots(rows, 2, figsize=(10, 2.2 + 2.6 * rows), layout="constrained",
                             gridspec_kw=dict(width_ratios=(3, 1)), squeeze=False,
                             sharex="col")
    t0, t1 = _first_seconds(runs, first_s)
    row_series = [_series_input(run, references_of(run)) for run in runs]
    for (ax, ax_first), run, series in zip(axes, runs, row_series):
        t, delta = run.log["t_s"], run.log["delta"]
        style.shade_delta(ax, t, delta)
        _draw(ax, series)
        style.limit_lines(ax, run.T_Nm)
        style.shade_delta(ax_first, t, delta, annotate=False, legend=False)
        _draw(ax_first, series, t0, t1, labels=False)
        style.limit_lines(ax_first, run.T_Nm, label=False)
        ax_first.set_xlim(t0, t1)
        ax.set_ylabel("torque (N·m)")
        row_title = (run.label + ": " if rows > 1 else "") + _input_summary(run)
        ax.set_title(row_title, fontsize=8, loc="left")
        ax_first.set_title(f"first {t1 - t0:.3g} s", fontsize=8)
    _fit_limits([a for row in axes for a in row], runs)
    for (ax, _), run, series in zip(axes, runs, row_series):
        # Steady-state torques can be orders of magnitude below the start (Example 1):
        # zoom on them where the panel has room, so that u's growth under Δ < 1 shows.
        if _steady_state_is_small(series):
            levels = () if run.T_Nm is None else (run.T_Nm, -run.T_Nm)
            _zoom_inset(ax, series, run.log["t_s"], run.log["delta"], levels)
    _legend_below(axes[-1][0])
    axes[-1][0].set_xlabel("t (s)")
    axes[-1][1].set_xlabel("t (s)")
    fig.suptitle(title, fontsize=10)
    return style.save(fig, out_dir, name)


def tracking_figure(run, out_dir, title):
    log = run.log
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    style.shade_delta(ax, log["t_s"], log["delta"])
    style.line(ax, log["t_s"], log["x_d_rad"], color="black", linestyle="--", linewidth=1.0,
               label=r"$x_d$ (desired)")
    style.line(ax, log["t_s"], log["x_rad"], color="tab:blue", linewidth=1.0, label="x")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("position (rad)")
    ax.set_title(title)
    _legend_below(ax)
    return style.save(fig, out_dir, "tracking.png")


def theta_figure(run, out_dir, title):
    """θ̂1..4 in a 2 × 2 grid: the entries differ by orders of magnitude (m vs f_c)."""
    log = run.log
    meaning = THETA_MEANING.get(run.controller)
    units = THETA_UNITS.get(run.controller, ("",) * 4)
    fig, axes = plt.subplots(2, 2, figsize=(9, 5.6), sharex=True, layout="constrained")
    for j, ax in enumerate(axes.flat, start=1):
        values = log[f"theta_hat{j}"]
        style.shade_delta(ax, log["t_s"], log["delta"], annotate=False, legend=(j == 1))
        style.line(ax, log["t_s"], values, color=f"C{j - 1}", linewidth=1.0)
        symbol = rf"$\hat{{\theta}}_{j}$"  # mathtext: the combining hat renders unreliably
        name = symbol + (f": {meaning[j - 1]}" if meaning else "")
        if np.nanmax(np.abs(values), initial=0.0) == 0.0:
            name += " (≡ 0)"
        ax.set_title(name, fontsize=9)
        ax.set_ylabel(symbol + (f" ({units[j - 1]})" if units[j - 1] else ""))
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    if axes[0][0].get_legend_handles_labels()[0]:
        axes[0][0].legend(loc="best", fontsize=7)
    fig.suptitle(title, fontsize=10)
    return style.save(fig, out_dir, "theta.png")


def run_figures(run, references, first_s, out_dir=None):
    """The four per-run figures, written into out_dir (default: the run directory)."""
    refs = references_for(run, references)
    suffix = run.title_suffix
    out_dir = out_dir or run.dir
    return [
        error_figure([run], refs, out_dir, "error.png", f"Position error — {suffix}"),
        input_figure([run], lambda r: refs, out_dir, "input.png",
                     f"Computed input u vs actuator output τ — {suffix}", first_s),
        tracking_figure(run, out_dir, f"Tracking: x and $x_d$ — {suffix}"),
        theta_figure(run, out_dir, rf"Parameter estimates $\hat{{\theta}}$ — {suffix}"),
    ]


def _same_faults(a, b, time_tol_s=0.05):
    """True when two runs have the same Δ stretches (start, end within time_tol_s, value)."""
    def faults(run):
        return [s for s in style.delta_segments(run.log["t_s"], run.log["delta"])
                if s[2] < 1.0 - style.DELTA_TOL]
    fa, fb = faults(a), faults(b)
    return len(fa) == len(fb) and all(
        abs(sa[0] - sb[0]) <= time_tol_s and abs(sa[1] - sb[1]) <= time_tol_s
        and abs(sa[2] - sb[2]) <= 1e-6 for sa, sb in zip(fa, fb))


def compare_figures(runs, references, out_dir, first_s):
    scenarios = sorted({r.scenario for r in runs if r.scenario})
    what = ", ".join(scenarios) if scenarios else "runs"
    controllers = " vs ".join(r.controller or r.name for r in runs)
    if not all(_same_faults(runs[0], r) for r in runs[1:]):
        warn(f"the runs' Δ(t) differ; compare_error.png shades Δ(t) of {runs[0].dir}")
    return [
        error_figure(runs, references, out_dir, "compare_error.png",
                     f"Position error — {what}: {controllers}"),
        input_figure(runs, lambda r: references_for(r, references), out_dir,
                     "compare_input.png", f"Computed input u vs actuator output τ — {what}",
                     first_s),
    ]
