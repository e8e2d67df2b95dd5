"""What the Python tests share: their command lines' common flags and how a
check passes or fails. Imported by tests/hil/*.py and, through sys.path, by
tests/qemu and tests/sweep.

  parser(doc, bin_dir=False)  argparse parser with --root SOURCE_DIR (and --bin DIR)
  check(cond, msg)            prints "ok: msg", or fail(msg)
  fail(msg)                   reports "FAIL: msg" and exits 1
  set_report(fn)              fail() reports through fn(line) (default: print)
  Tally                       checks that keep going: each prints ok/FAIL, the
                              failures are counted for the exit status
"""
import argparse
import sys


def _print(line):
    print(line, flush=True)


_report = _print


def set_report(fn):
    global _report
    _report = fn


def fail(msg):
    _report(f"FAIL: {msg}")
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)
    print(f"ok: {msg}", flush=True)


def parser(doc=None, bin_dir=False):
    """--root SOURCE_DIR (required), and --bin DIR (required) with bin_dir."""
    p = argparse.ArgumentParser(description=doc)
    if bin_dir:
        p.add_argument("--bin", required=True, help="the host build's bin/ directory")
    p.add_argument("--root", required=True, help="the source tree")
    return p


class Tally:
    """Checks that do not stop the test: check() prints ok/FAIL and counts."""

    def __init__(self):
        self.failures = []

    def check(self, ok, what):
        print(("ok: " if ok else "FAIL: ") + what, flush=True)
        if not ok:
            self.failures.append(what)
        return ok

    def exit_status(self):
        return 1 if self.failures else 0
