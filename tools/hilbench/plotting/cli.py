"""Command line of tools/plot."""
import argparse
import os
import sys

from .data import BadInput, Reference, Run, read_latency

USAGE_EPILOG = """\
figures:
  RUN_DIR...        error.png, input.png, tracking.png, theta.png in each run directory
                    (and latency_hist.png when log.csv has latency_s); with several run
                    directories also compare_error.png and compare_input.png in --out
  --sweep DIR       DIR/sweep.csv -> DIR/sweep.png (T from DIR/metrics.json if present)
  --maps DIR        a hil-sweep table DIR/sweep.csv -> DIR/maps_{rms,saturated,peak_tau,
                    diverged}.png and DIR/maps.json: the controllers side by side over two
                    axes (--x, --y; default the spec's first two), the certified region
                    (never saturated, RMS after 5 s < --rms-bound) and the design check's
                    prediction outlined
  --timing DIR      DIR/timing.csv (+ cyclictest.csv, latency.csv) -> DIR/timing_hist.png,
                    DIR/timing_trace.png, DIR/latency_hist.png

exit codes: 0 figures written, 2 bad input (missing file/column: the message names both)
"""


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog="tools/plot", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="PNG figures (150 dpi) of hil-sim / hil-plant runs, like the paper's "
                    "Figs. 1-4.", epilog=USAGE_EPILOG)
    parser.add_argument("run_dirs", nargs="*", metavar="RUN_DIR",
                        help="run directory with log.csv and metrics.json")
    parser.add_argument("--out", metavar="DIR",
                        help="where compare_*.png go (default: the run directories' "
                             "common parent); with a single RUN_DIR, where its figures go")
    parser.add_argument("--reference", metavar="CSV", action="append", default=[],
                        help="continuous-time reference (t_s,x_err_rad,u_Nm,tau_Nm) drawn "
                             "dashed on the error and input figures; repeatable: with "
                             "several, a run gets those whose file name holds its "
                             "controller id (e.g. example2_z00.csv for z00)")
    parser.add_argument("--sweep", metavar="SWEEP_DIR", action="append", default=[],
                        help="draw SWEEP_DIR/sweep.csv as heat maps (repeatable)")
    parser.add_argument("--maps", metavar="SWEEP_DIR", action="append", default=[],
                        help="robustness maps of a hil-sweep table (repeatable)")
    parser.add_argument("--x", metavar="AXIS", help="--maps: the axis across")
    parser.add_argument("--y", metavar="AXIS", help="--maps: the axis up")
    parser.add_argument("--rms-bound", type=float, default=0.01, metavar="RAD",
                        help="--maps: RMS x_err after 5 s below this [rad] is certified "
                             "(with no saturation); default 0.01")
    parser.add_argument("--timing", metavar="RUN_DIR", action="append", default=[],
                        help="draw RUN_DIR/timing.csv histograms and traces (repeatable)")
    parser.add_argument("--first-seconds", type=float, default=3.0, metavar="S",
                        help="length of the input figures' first-seconds panel (default 3)")
    parser.add_argument("--compare-only", action="store_true",
                        help="with several run directories, skip the per-run figures")
    args = parser.parse_args(argv)
    if not (args.run_dirs or args.sweep or args.timing or args.maps):
        parser.error("nothing to draw: give RUN_DIR(s), --sweep DIR, --maps DIR or --timing DIR")
    if (args.x is None) != (args.y is None):
        parser.error("give both --x and --y, or neither")
    if args.first_seconds <= 0:
        parser.error("--first-seconds must be positive")
    return args


def _compare_dir(run_dirs, out):
    if out:
        return out
    parents = [os.path.dirname(os.path.abspath(os.path.normpath(d))) for d in run_dirs]
    return os.path.commonpath(parents)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    # Imported here so that --help works without matplotlib.
    from . import runs as run_plots
    from .maps import robustness_maps
    from .sweep import sweep_figure
    from .timing import latency_figure, timing_figures

    written = []
    try:
        references = [Reference(path) for path in args.reference]
        loaded = [Run(d) for d in args.run_dirs]
        for sweep_dir in args.sweep:
            written += sweep_figure(sweep_dir)
        for sweep_dir in args.maps:
            written += robustness_maps(sweep_dir, args.x, args.y, args.rms_bound)
        for run_dir in args.timing:
            written += timing_figures(run_dir)
        # One run: --out (if given) receives its figures. Several: each run's own figures
        # stay in its directory and --out receives the overlays.
        single_out = args.out if len(loaded) == 1 else None
        for run in loaded:
            if len(loaded) > 1 and args.compare_only:
                break
            out_dir = single_out or run.dir
            written += run_plots.run_figures(run, references, args.first_seconds, out_dir)
            if run.dir not in args.timing:  # --timing draws it already
                latency_s, source = read_latency(run.dir, run.log)
                if latency_s is not None:
                    written.append(latency_figure(out_dir, latency_s, source, run.metrics))
        if len(loaded) > 1:
            written += run_plots.compare_figures(
                loaded, references, _compare_dir(args.run_dirs, args.out), args.first_seconds)
    except BadInput as e:
        for path in written:
            print(path)
        print(f"plot: error: {e}", file=sys.stderr)
        return 2
    for path in written:
        print(path)
    return 0
