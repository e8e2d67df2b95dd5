"""tools/demo's comparison figure: SP-SD against Z00 on one page (the paper's Figs. 3-4).

Top: |x̄(t)| of both controllers (log scale: the two differ by a factor ~20).
Bottom: computed u and actuator output τ of both, with ±T; Δ(t) < 1 shaded in both.
"""
import numpy as np

from . import style
from .data import metric
from .style import plt

# Per controller: (colour of u, colour of τ).
COLOURS = (("tab:blue", "navy"), ("tab:orange", "darkred"), ("tab:green", "darkgreen"))


def _label(run, key, unit, spec):
    value = metric(run.metrics, key)
    return "n/a" if value is None else f"{value:{spec}} {unit}"


def comparison_figure(runs, out_dir, name="demo_compare.png", title=None):
    """One PNG: error and u vs τ of every run in `runs` (Run objects), overlaid."""
    fig, (ax_e, ax_u) = plt.subplots(2, 1, figsize=(9, 7.5), sharex=True,
                                     layout="constrained")
    t0, delta0 = runs[0].log["t_s"], runs[0].log["delta"]
    for ax in (ax_e, ax_u):
        style.shade_delta(ax, t0, delta0, annotate=ax is ax_e, legend=ax is ax_e)
    T_Nm = next((r.T_Nm for r in runs if r.T_Nm is not None), None)
    for run, (c_u, c_tau) in zip(runs, COLOURS):
        log = run.log
        err = np.abs(log["x_err_rad"])
        err = np.where(err > 0, err, np.nan)  # log scale: an exact 0 is a gap
        rms = _label(run, "rms_error_after_5s_rad", "rad", ".3g")
        style.line(ax_e, log["t_s"], err, color=c_u, linewidth=0.9,
                   label=f"{run.label}: RMS after 5 s {rms}")
        sat = metric(run.metrics, "saturated_fraction")
        sat_text = "n/a" if sat is None else f"{100 * sat:.2g} %"
        style.line(ax_u, log["t_s"], log["u_Nm"], color=c_u, linewidth=0.7, alpha=0.8,
                   label=f"{run.label}: u (computed)")
        style.line(ax_u, log["t_s"], log["tau_Nm"], color=c_tau, linewidth=1.0,
                   linestyle="--",
                   label=f"{run.label}: τ, peak |τ| "
                         f"{_label(run, 'peak_abs_tau_Nm', 'N·m', '.3g')}, saturated {sat_text}")
    style.limit_lines(ax_u, T_Nm)
    ax_e.set_yscale("log")
    ax_e.set_ylabel(r"$|\bar{x}| = |x - x_d|$ (rad)")
    ax_e.set_title(title or "SP-SD vs Z00 over vcan0 (lockstep): position error")
    ax_e.legend(loc="upper right", fontsize=7)
    ax_u.set_ylabel("N·m")
    ax_u.set_xlabel("t (s)")
    ax_u.set_title("computed input u vs actuator output τ (saturates at ±T)")
    if T_Nm is not None:
        lo, hi = ax_u.get_ylim()
        ax_u.set_ylim(min(lo, -1.15 * T_Nm), max(hi, 1.15 * T_Nm))
    ax_u.legend(loc="lower center", bbox_to_anchor=(0.5, -0.42), ncol=2, fontsize=7,
                frameon=False)
    return style.save(fig, out_dir, name)
