"""Decode a `candump -L` log of the bench's CAN traffic with the DBC file (hilbench.codec).

    tools/decode-candump LOG [--dbc FILE] [-o OUT.csv] [--split-dir DIR]
                             [--summary-json FILE] [--max-delta N] [--fail-on-invalid]

Reads lines such as `(1700000000.123456) vcan0 021#AABBCC...` (candump -L, also
the `candump -l` file format), decodes each frame with the signals of
common/protocol/hil_bench.dbc (start bit, length, sign, factor, offset; Intel
byte order) and checks it as the receivers do:

  unknown_id     11-bit id whose message id (id >> 4) is not in the DBC, or an
                 extended id
  bad_length     DLC differs from the DBC's
  bad_crc        byte 0 is not CRC-8 SAE J1850 over [E2EDataId low, high,
                 bytes 1..DLC-1] (the BA_ "E2EDataId" of the message)
  out_of_range   a signal outside its DBC [min|max] or not in its VAL_ table
  repeated       same counter as the last accepted frame of that id (lockstep
                 re-sends are repeats; the values are still decoded)
  ok_some_lost   counter jumped by 2..max-delta (frames lost in between)
  wrong_sequence counter jumped further
  error_frame, remote_frame, fd_frame, unparsed: not data frames of ours

Writes a CSV (time_s, interface, can_id, node, message, status, then every
signal name of the DBC) to OUT or stdout, optionally one CSV per message in
DIR, and prints a summary (frames per message and per status, invalid total)
on stderr. Scaled values are printed so that they parse to the same double
the C++ decoder gives (raw / 10^k for a factor 10^-k). Standard library only.
(The code of tools/decode-candump.)
"""

import argparse
import csv
import json
import os
import sys
from collections import Counter

from . import codec

INVALID = set(codec.REJECTED) | {"error_frame", "remote_frame", "fd_frame", "unparsed"}


def format_value(value):
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="tools/decode-candump",
        description="Decode a candump -L log of the hil_bench protocol with its DBC.",
        epilog="exit codes: 0 decoded (invalid frames are counted, not fatal); 2 bad arguments "
               "or an unreadable DBC/log; 3 --fail-on-invalid and at least one invalid frame")
    ap.add_argument("log", help="candump -L / -l log file ('-' for stdin)")
    ap.add_argument("--dbc", default=codec.DEFAULT_DBC, help="DBC file (default: %(default)s)")
    ap.add_argument("-o", "--output", help="CSV of every frame (default: stdout)")
    ap.add_argument("--split-dir", help="also write DIR/<Message>.csv per message")
    ap.add_argument("--summary-json", help="write the counts as JSON here")
    ap.add_argument("--max-delta", type=int, default=3,
                    help="largest counter step accepted as ok_some_lost (default 3)")
    ap.add_argument("--fail-on-invalid", action="store_true",
                    help="exit 3 if any frame is invalid")
    ap.add_argument("-q", "--quiet", action="store_true", help="no summary on stderr")
    return ap.parse_args(argv)


class SplitFiles:
    """DIR/<Message>.csv per message (no directory: writes nothing)."""

    def __init__(self, dbc, directory):
        self.dbc, self.directory = dbc, directory
        self.writers, self.files = {}, []
        if directory:
            os.makedirs(directory, exist_ok=True)

    def write(self, name, can_id, row_head, values):
        if not self.directory or not name:
            return
        if name not in self.writers:
            f = open(os.path.join(self.directory, f"{name}.csv"), "w", newline="",
                     encoding="utf-8")
            self.files.append(f)
            w = csv.writer(f, lineterminator="\n")
            sig_names = [s.name for s in self.dbc.message_of(can_id).signals]
            w.writerow(["time_s", "can_id", "node", "status"] + sig_names)
            self.writers[name] = (w, sig_names)
        w, sig_names = self.writers[name]
        w.writerow(row_head + [format_value(values[n]) if n in values else "" for n in sig_names])

    def close(self):
        for f in self.files:
            f.close()


class Counts:
    def __init__(self):
        self.total = 0
        self.per_message, self.per_status = Counter(), Counter()
        self.per_message_status = {}

    def summary(self, dbc):
        invalid = sum(n for s, n in self.per_status.items() if s in INVALID)
        return {
            "dbc_version": dbc.version,
            "frames": self.total,
            "invalid": invalid,
            "per_message": dict(self.per_message),
            "per_status": dict(self.per_status),
            "per_message_status": {k: dict(v) for k, v in self.per_message_status.items()},
        }


def decode_log(log, decoder, names, writer, split):
    """Every frame of the log into writer's CSV (and split's files); the counts."""
    counts = Counts()
    for line in log:
        if not line.strip():
            continue
        counts.total += 1
        parsed = codec.parse_candump_line(line)
        if parsed is None:
            counts.per_status["unparsed"] += 1
            counts.per_message["(unparsed)"] += 1
            continue
        time_s, iface, can_id, data, kind = parsed
        name, status, values = decoder.decode(can_id, data, kind)
        label = name or "(unknown)"
        counts.per_message[label] += 1
        counts.per_status[status] += 1
        counts.per_message_status.setdefault(label, Counter())[status] += 1
        std = not (can_id & (codec.CAN_EFF_FLAG | codec.CAN_ERR_FLAG))
        id_text = f"{can_id & 0x7FF:03X}" if std else f"{can_id & 0x1FFFFFFF:08X}"
        node = str(can_id & 0xF) if std else ""
        row = [time_s, iface, id_text, node, name, status]
        row += [format_value(values[n]) if n in values else "" for n in names]
        writer.writerow(row)
        split.write(name, can_id, [time_s, id_text, node, status], values)
    return counts


def print_summary(counts, summary):
    print(f"decode-candump: {summary['frames']} frames, {summary['invalid']} invalid "
          f"({summary['dbc_version']})", file=sys.stderr)
    for label in sorted(counts.per_message):
        detail = ", ".join(f"{s} {n}" for s, n in
                           sorted(counts.per_message_status.get(label, {}).items()))
        print(f"  {label:16s} {counts.per_message[label]:8d}  {detail}", file=sys.stderr)


def main(argv=None):
    args = parse_args(argv)
    try:
        dbc = codec.Dbc(args.dbc)
    except OSError as e:
        print(f"decode-candump: cannot read DBC {args.dbc}: {e}", file=sys.stderr)
        return 2
    decoder = codec.Decoder(dbc, args.max_delta)
    names = dbc.signal_names()
    header = ["time_s", "interface", "can_id", "node", "message", "status"] + names

    try:
        log = sys.stdin if args.log == "-" else open(args.log, encoding="utf-8",
                                                       errors="replace")
    except OSError as e:
        print(f"decode-candump: cannot read log {args.log}: {e}", file=sys.stderr)
        return 2
    out = open(args.output, "w", newline="", encoding="utf-8") if args.output else sys.stdout
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    split = SplitFiles(dbc, args.split_dir)
    with log:
        counts = decode_log(log, decoder, names, writer, split)
    if out is not sys.stdout:
        out.close()
    split.close()

    summary = counts.summary(dbc)
    if args.summary_json:
        with open(args.summary_json, "w", encoding="utf-8") as f:
            json.dump(summary, f, indent=2, sort_keys=True)
            f.write("\n")
    if not args.quiet:
        print_summary(counts, summary)
    if args.fail_on_invalid and summary["invalid"]:
        return 3
    return 0

