#!/usr/bin/python3
"""hil-test and the claims suite, end to end (registered in tests/claims/CMakeLists.txt).

  claims_test.py suite --bin DIR --root DIR --mode sim|lockstep --out DIR
      the suite passes (exit 0); the JUnit XML, read back by xml.etree, has one testcase per
      console line and the same totals; every case run has results.json; the HTML holds one
      figure per PNG, as a data: URI
  claims_test.py worse-law --bin DIR --root DIR --out DIR --set KEY=VALUE --file F
                 --expect-fail NAME,NAME...
      exit 1, and the failed checks are exactly NAME...; each failed case left a bundle
  claims_test.py bad --bin DIR --root DIR --out DIR
      every tests/hil_test/bad/*.toml: exit 2, the message names the file and a key, and
      nothing was run (the --out directory was not created)
  claims_test.py html --bin DIR --root DIR --out DIR
      a sim run's HTML report, rendered by headless Chromium (no network), gives a
      screenshot that is not blank (pixel spread)
Exit status 0 when every assertion holds; 77 (skipped) when Chromium is missing for html.
"""
import argparse
import base64
import json
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

LINE = re.compile(r"^(PASS|FAIL|ERROR) +(\S+) / (\S+): (.*) \(bound (.*)\)")
TOTALS = re.compile(r"hil-test: (\d+) case\(s\) run, (\d+) skipped; (\d+) check\(s\): (\d+) passed, "
                    r"(\d+) failed, (\d+) not evaluated")


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def run_hil_test(args, extra):
    cmd = [os.path.join(args.bin, "hil-test")] + extra
    print("+ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(p.stdout)
    sys.stderr.write(p.stderr)
    return p


def console(stdout):
    lines = [LINE.match(l).groups() for l in stdout.splitlines() if LINE.match(l)]
    totals = [TOTALS.search(l) for l in stdout.splitlines() if TOTALS.search(l)]
    if len(totals) != 1:
        fail("no totals line on the console")
    return lines, [int(x) for x in totals[0].groups()]


def check_junit(path, lines, totals):
    """The XML against the console: one testcase per line, failures/errors the same."""
    root = ET.parse(path).getroot()
    if root.tag != "testsuites":
        fail(f"{path}: root is <{root.tag}>, not <testsuites>")
    cases = root.findall("testsuite/testcase")
    fails = [c for c in cases if c.find("failure") is not None]
    errors = [c for c in cases if c.find("error") is not None]
    _, _, checks, passed, failed, not_eval = totals
    want = {"tests": checks, "failures": failed, "errors": not_eval}
    for k, v in want.items():
        if int(root.get(k)) != v:
            fail(f"{path}: testsuites {k}={root.get(k)}, the console says {v}")
    if (len(cases), len(fails), len(errors)) != (checks, failed, not_eval):
        fail(f"{path}: {len(cases)} testcases / {len(fails)} failures / {len(errors)} errors, "
             f"the console says {checks} / {failed} / {not_eval}")
    if len(lines) != checks:
        fail(f"{len(lines)} check lines on the console, the totals say {checks}")
    for suite in root.findall("testsuite"):
        tc = suite.findall("testcase")
        nf = sum(c.find("failure") is not None for c in tc)
        ne = sum(c.find("error") is not None for c in tc)
        if (int(suite.get("tests")), int(suite.get("failures")), int(suite.get("errors"))) != \
                (len(tc), nf, ne):
            fail(f"{path}: testsuite {suite.get('name')} counts disagree with its testcases")
    by_name = {(c.get("classname").rsplit(".", 1)[0], c.get("name")): c for c in cases}
    for verdict, case, check, value, bound in lines:
        c = by_name.get((case, check))
        if c is None:
            fail(f"{path}: no testcase for {case} / {check}")
        node = c.find("failure") if verdict == "FAIL" else c.find("error")
        text = node.get("message") if node is not None else c.find("system-out").text
        if f"measured {value}" not in text or f"bound {bound}" not in text:
            fail(f"{path}: {case} / {check}: '{text}' lacks the console's value and bound")
    print(f"junit: {checks} testcases, {failed} failures, {not_eval} errors, as the console")


def check_html(path, out_dir, cases):
    """One section per case; every PNG of the run directories embedded as a data: URI."""
    html = open(path, encoding="utf-8").read()
    for case in cases:
        if f'<h2 id="{case}">' not in html:
            fail(f"{path}: no section for case {case}")
    pngs = sorted(os.path.join(d, f) for d, _, fs in os.walk(out_dir) for f in fs
                  if f.endswith(".png") and os.sep + "run" in d)
    imgs = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    if len(imgs) != len(pngs):
        fail(f"{path}: {len(imgs)} embedded figures, {len(pngs)} PNGs in the run directories")
    if imgs and base64.b64decode(imgs[0])[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{path}: the first embedded figure is not a PNG")
    if "<img" in html and re.search(r'<img[^>]+src="(?!data:)', html):
        fail(f"{path}: a figure is not embedded (the report must be one file)")
    print(f"html: {len(cases)} case sections, {len(imgs)} figures embedded")
    return len(imgs)


def cmd_suite(args):
    out = args.out
    shutil.rmtree(out, ignore_errors=True)
    junit, html = out + "/claims.xml", out + "/claims.html"
    # No figures here (tools/plot costs seconds a case); the html command draws them.
    p = run_hil_test(args, [os.path.join(args.root, "tests/claims"), "--mode", args.mode,
                            "--out", out, "--junit", junit, "--html", html, "--no-plot"])
    if p.returncode != 0:
        fail(f"the claims suite in {args.mode} exited {p.returncode}")
    lines, totals = console(p.stdout)
    if totals[2] == 0 or totals[3] != totals[2]:
        fail(f"not every check passed: {totals}")
    check_junit(junit, lines, totals)
    ran = {c for _, c, _, _, _ in lines}
    for case in ran:
        res = json.load(open(os.path.join(out, case, "results.json")))
        if res["failed"] or res["mode"] != args.mode:
            fail(f"{case}/results.json: {res['failed']=} {res['mode']=}")
    check_html(html, out, ran)


def cmd_worse_law(args):
    out = args.out
    shutil.rmtree(out, ignore_errors=True)
    junit = out + "/worse.xml"
    files = [os.path.join(args.root, f) for f in args.file]
    p = run_hil_test(args, files + ["--mode", "sim", "--out", out, "--junit", junit,
                                    "--no-plot", "--set", args.set])
    if p.returncode != 1:
        fail(f"the worse law exited {p.returncode}, not 1 (a check failed)")
    lines, totals = console(p.stdout)
    check_junit(junit, lines, totals)
    failed = sorted(check for verdict, _, check, _, _ in lines if verdict != "PASS")
    expected = sorted(args.expect_fail.split(","))
    if failed != expected:
        fail(f"the worse law failed {failed}, expected exactly {expected}")
    for case in {c for v, c, _, _, _ in lines if v != "PASS"}:
        b = os.path.join(out, case, "bundle")
        for f in ("scenario.json", "command.txt", "build.txt"):
            if not os.path.isfile(os.path.join(b, f)):
                fail(f"{b}: no {f}")
        seeds = json.load(open(os.path.join(b, "scenario.json")))
        if "seed" not in json.dumps(seeds):
            fail(f"{b}/scenario.json holds no seed")
        tests = os.listdir(os.path.join(b, "test"))
        if tests != [os.path.basename(f) for f in files if case in f]:
            fail(f"{b}/test holds {tests}, not the case's test file")
        # The bundle's resolved scenario reruns the case bit for bit.
        scen = [f for f in os.listdir(b) if f.endswith(".toml")]
        rerun = os.path.join(out, case, "rerun")
        subprocess.run([os.path.join(args.bin, "hil-sim"), os.path.join(b, scen[0]), "--out", rerun,
                        "--quiet"], check=True, capture_output=True)
        if open(os.path.join(rerun, "log.csv"), "rb").read() != \
                open(os.path.join(out, case, "run", "log.csv"), "rb").read():
            fail(f"{b}/{scen[0]}: hil-sim's rerun differs from the case's run")
        if args.set.split("=", 1)[0] not in open(os.path.join(b, "command.txt")).read():
            fail(f"{b}/command.txt lacks the --set of the run")
    print(f"worse law: failed exactly {failed}")


def cmd_bad(args):
    bad_dir = os.path.join(args.root, "tests/hil_test/bad")
    files = sorted(f for f in os.listdir(bad_dir) if f.endswith(".toml"))
    if len(files) < 5:
        fail(f"{bad_dir}: only {len(files)} bad files")
    for f in files:
        out = os.path.join(args.out, f[:-5])
        shutil.rmtree(out, ignore_errors=True)
        path = os.path.join(bad_dir, f)
        p = run_hil_test(args, [path, "--mode", "sim", "--out", out])
        if p.returncode != 2:
            fail(f"{f}: exit {p.returncode}, not 2")
        if not p.stderr.startswith("hil-test: ") or f not in p.stderr or p.stdout.strip():
            fail(f"{f}: the message does not name the file, or something was printed: "
                 f"{p.stderr!r} {p.stdout!r}")
        if not re.search(r"\.toml: [A-Za-z_.\[\]0-9]+: ", p.stderr):
            fail(f"{f}: the message names no key: {p.stderr!r}")
        if os.path.exists(out):
            fail(f"{f}: {out} was created: something ran")
    print(f"bad: {len(files)} files refused with exit 2, nothing run")


def chromium():
    for c in ("chromium", "chromium-browser"):
        if shutil.which(c):
            return shutil.which(c)
    return None


def cmd_html(args):
    exe = chromium()
    if exe is None:
        print("SKIP: no chromium (tools/setup installs it)")
        sys.exit(77)
    out = args.out
    shutil.rmtree(out, ignore_errors=True)
    html = out + "/report.html"
    p = run_hil_test(args, [os.path.join(args.root, "tests/claims/example2_spsd.toml"),
                            "--mode", "sim", "--out", out, "--html", html])
    if p.returncode != 0:
        fail(f"hil-test exited {p.returncode}")
    if check_html(html, out, ["example2_spsd"]) < 3:
        fail(f"{html}: fewer than 3 figures (tools/plot draws 4 per run)")
    shot = out + "/report.png"
    # --no-proxy-server and a dead proxy pac: nothing is fetched from the network.
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-proxy-server",
           "--disable-background-networking", "--disable-component-update", "--no-first-run",
           f"--user-data-dir={out}/chromium-profile", "--window-size=1280,2000",
           f"--screenshot={shot}", "file://" + os.path.abspath(html)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if not os.path.isfile(shot):
        fail(f"chromium wrote no screenshot (exit {r.returncode}): {r.stderr[-2000:]}")
    from PIL import Image, ImageStat
    img = Image.open(shot).convert("L")
    stat = ImageStat.Stat(img)
    lo, hi = img.getextrema()
    dark = sum(img.histogram()[:128]) / (img.width * img.height)
    print(f"screenshot {img.width}x{img.height}: stddev {stat.stddev[0]:.1f}, range {lo}..{hi}, "
          f"dark share {dark:.3f}")
    if stat.stddev[0] < 10 or hi - lo < 128 or dark < 0.002:
        fail("the screenshot is blank (no spread of pixels)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=["suite", "worse-law", "bad", "html"])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--mode", default="sim")
    ap.add_argument("--set", default="")
    ap.add_argument("--file", action="append", default=[])
    ap.add_argument("--expect-fail", default="")
    args = ap.parse_args()
    {"suite": cmd_suite, "worse-law": cmd_worse_law, "bad": cmd_bad, "html": cmd_html}[args.what](
        args)


if __name__ == "__main__":
    main()
