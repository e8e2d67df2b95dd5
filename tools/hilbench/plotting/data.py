"""Input files of tools/plot: read by column name, checked, returned as numpy arrays.

Every problem with an input file raises BadInput naming the file and the reason; the
command line turns it into exit code 2.
"""
import csv
import json
import math
import os
import sys
import warnings

import numpy as np

LOG_COLUMNS = ("t_s", "x_rad", "x_d_rad", "x_err_rad", "xdot_rad_s", "xdot_d_rad_s",
               "u_Nm", "tau_Nm", "delta",
               "theta_hat1", "theta_hat2", "theta_hat3", "theta_hat4")
LOG_OPTIONAL_COLUMNS = ("latency_s",)
REFERENCE_COLUMNS = ("t_s", "x_err_rad", "u_Nm", "tau_Nm")
REFERENCE_OPTIONAL_COLUMNS = ("x_rad", "x_d_rad")
SWEEP_COLUMNS = ("rate_hz", "latency_s", "rms_error_after_5s_rad", "peak_abs_tau_Nm",
                 "saturated_fraction")
TIMING_COLUMNS = ("period", "wake_latency_ns", "compute_ns", "period_ns", "overrun")
CYCLICTEST_COLUMNS = ("latency_us",)
# latency.csv may give the command latency in any of these units; value = scale to seconds.
LATENCY_UNITS = (("latency_s", 1.0), ("latency_ms", 1e-3), ("latency_us", 1e-6),
                 ("latency_ns", 1e-9))


class BadInput(Exception):
    """An input file is missing, unreadable or lacks what a figure needs."""

    def __init__(self, path, reason):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


def warn(message):
    print(f"plot: warning: {message}", file=sys.stderr)


def read_header(path):
    if not os.path.isfile(path):
        raise BadInput(path, "file not found")
    try:
        with open(path, newline="") as f:
            header = next(csv.reader(f), None)
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput(path, f"cannot read ({e})") from e
    if not header:
        raise BadInput(path, "empty file (no header row)")
    return [name.strip() for name in header]


def read_columns(path, required, optional=(), keep_inf=False):
    """Columns of a CSV file with a header row, by name: {name: float array}.

    Extra columns are ignored; a missing required column raises BadInput naming it.
    ±inf becomes NaN (a gap in a line) unless keep_inf.
    """
    header = read_header(path)
    missing = [c for c in required if c not in header]
    if missing:
        raise BadInput(path, "missing column" + ("s " if len(missing) > 1 else " ")
                       + ", ".join(f"'{c}'" for c in missing)
                       + f" (header has: {', '.join(header)})")
    wanted = list(required) + [c for c in optional if c in header]
    indices = [header.index(c) for c in wanted]
    table = _load_table(path, header, indices)
    if table.shape[0] == 0:
        raise BadInput(path, "no data rows after the header")
    # Diverged runs may log inf; NaN leaves a gap in a line instead of breaking autoscale.
    if not keep_inf:
        table[~np.isfinite(table)] = np.nan
    return {name: table[:, i] for i, name in enumerate(wanted)}


def _cell(text):
    """A CSV cell as a number; an empty cell is a state the project writes (no value for
    that row, e.g. latency_s of a period whose command never came): NaN, a gap."""
    text = text.strip()
    return float(text) if text else math.nan


def _first_bad_field(path, header, indices):
    """(line number, column, text) of the first wanted field that is not a number, whether
    that line is the file's last non-empty one, and the number of data rows."""
    bad, last_line, rows = None, None, 0
    with open(path, newline="") as f:
        reader = csv.reader(f)
        next(reader)
        for line_no, fields in enumerate(reader, start=2):
            if not fields:
                continue
            rows, last_line = rows + 1, line_no
            for i in indices if bad is None else ():
                text = fields[i].strip() if i < len(fields) else None
                try:
                    if text is None:  # a short line: cut off, not an empty cell
                        raise ValueError
                    _cell(text)
                except ValueError:
                    bad = (line_no, header[i], text or "")
                    break
    return bad, bad is not None and bad[0] == last_line, rows


def _load_table(path, header, indices):
    """The wanted columns as a 2-D array; a cut-off last line is dropped with a warning."""
    def load(max_rows=None):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data": reported by caller
            return np.loadtxt(path, delimiter=",", skiprows=1, usecols=indices, ndmin=2,
                              dtype=float, max_rows=max_rows,
                              converters={i: _cell for i in indices})
    try:
        return load()
    except ValueError as e:
        error = e
    # Slow path, only on failure: find the line and column to name.
    bad, is_last, rows = _first_bad_field(path, header, indices)
    if bad is None:
        raise BadInput(path, f"cannot read the data rows: {error}")
    line_no, column, text = bad
    if is_last:  # a run cut off while writing its log
        warn(f"{path}: last line ({line_no}) is incomplete ({column!r} = {text!r}); ignored")
        return load(rows - 1)
    raise BadInput(path, f"line {line_no}, column '{column}': {text!r} is not a number")


def read_metrics(run_dir):
    """metrics.json as a dict; {} (with a warning) when the file is absent."""
    path = os.path.join(run_dir, "metrics.json")
    if not os.path.isfile(path):
        warn(f"{path}: not found; labels from the directory name, no ±T lines")
        return {}
    try:
        with open(path) as f:
            metrics = json.load(f)
    except (OSError, ValueError) as e:
        raise BadInput(path, f"not valid JSON ({e})") from e
    if not isinstance(metrics, dict):
        raise BadInput(path, "top level is not a JSON object")
    return metrics


def metric(metrics, key):
    """A finite number from metrics, or None when absent or not a number."""
    value = metrics.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


CONTROLLER_NAMES = {"spsd": "SP-SD", "z00": "Z00", "pd": "PD"}


class Run:
    """One run directory: log columns, metrics and naming."""

    def __init__(self, run_dir):
        self.dir = run_dir
        self.log_path = os.path.join(run_dir, "log.csv")
        if not os.path.isdir(run_dir):
            raise BadInput(run_dir, "not a directory")
        self.log = read_columns(self.log_path, LOG_COLUMNS, LOG_OPTIONAL_COLUMNS)
        self.metrics = read_metrics(run_dir)
        self.T_Nm = metric(self.metrics, "T_Nm")
        controller = self.metrics.get("controller")
        self.controller = CONTROLLER_NAMES.get(controller, controller) if controller else None
        self.scenario = self.metrics.get("scenario") or None
        self.name = os.path.basename(os.path.normpath(os.path.abspath(run_dir)))

    @property
    def label(self):
        """Legend label: controller and scenario, else the directory name."""
        parts = [p for p in (self.controller, self.scenario) if p]
        return ", ".join(parts) if parts else self.name

    @property
    def title_suffix(self):
        parts = [p for p in (self.scenario, self.controller) if p]
        return " — ".join(parts) if parts else self.name


class Reference:
    """A continuous-time reference trajectory (tests/data/reference/*.csv)."""

    def __init__(self, path):
        self.path = path
        self.data = read_columns(path, REFERENCE_COLUMNS, REFERENCE_OPTIONAL_COLUMNS)
        self.name = os.path.splitext(os.path.basename(path))[0]


def read_latency(run_dir, run_log=None):
    """Command latency per period in seconds, from latency.csv or log.csv's latency_s.

    Returns (array, source path) or (None, None) when the run has neither.
    """
    path = os.path.join(run_dir, "latency.csv")
    if os.path.isfile(path):
        header = read_header(path)
        for column, scale in LATENCY_UNITS:
            if column in header:
                return read_columns(path, (column,))[column] * scale, path
        raise BadInput(path, "missing column: one of "
                       + ", ".join(f"'{c}'" for c, _ in LATENCY_UNITS))
    log_path = os.path.join(run_dir, "log.csv")
    if run_log is None and os.path.isfile(log_path) and "latency_s" in read_header(log_path):
        run_log = read_columns(log_path, ("t_s", "latency_s"))
    if run_log is not None and "latency_s" in run_log:
        return run_log["latency_s"], log_path
    return None, None
