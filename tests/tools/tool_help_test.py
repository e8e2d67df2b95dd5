#!/usr/bin/python3
"""Every user command (each file directly under tools/) speaks the same way:

  COMMAND --help          exit 0; the text says "usage", names its exit codes ("exit
                          codes" / "exit status") and, for a bash command, every option
                          its argument loop accepts; nothing is written to the tree
  COMMAND --no-such-flag  exit 2; a line starting with "usage:" on stderr; nothing written

The commands are found by listing tools/, so a new command without help fails here.
"Nothing written": `git status --porcelain --ignored --untracked-files=all` outside build/
and the size and modification time of every file outside .git/ and build*/ are the same
before and after the runs. Each run has a 60 s limit (a command that starts real work on
--help is killed and fails). A synthetic tools/ directory checks that a command ignoring
its arguments is reported.

  tool_help_test.py --root SOURCE_DIR
"""
import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile

LIMIT_S = 60
# A case label of a bash argument loop: "--out)", "-h|--help)", "--mem=*)".
CASE_LABEL = re.compile(r"^\s*((?:-{1,2}[A-Za-z][\w-]*(?:=\*)?\s*\|?\s*)+)\)")
LONG_OPTION = re.compile(r"--[A-Za-z][\w-]*")
ARGPARSE_HELP_LINE = "show this help message and exit"


def run(path, arg, cwd):
    """(exit code, stdout, stderr) of PATH ARG in its own session, killed after LIMIT_S."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    p = subprocess.Popen([path, arg], cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    try:
        out, err = p.communicate(timeout=LIMIT_S)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        return None, out, err
    return p.returncode, out, err


def bash_options(path):
    """The long options of the case labels of a bash command (empty for other languages)."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    if not text.startswith("#!") or "bash" not in text.split("\n", 1)[0]:
        return set()
    found = set()
    for line in text.splitlines():
        m = CASE_LABEL.match(line)
        if m:
            found.update(LONG_OPTION.findall(m.group(1)))
    return found


def check_help(path, rc, out, err):
    """The problems of one --help run."""
    name = os.path.basename(path)
    text = out + err
    problems = []
    if rc != 0:
        problems.append(f"{name} --help: exit {rc} (want 0){' (killed: it kept running)' if rc is None else ''}")
    if "usage" not in text.lower():
        problems.append(f"{name} --help: no 'usage' in its text")
    own = "\n".join(line for line in text.lower().splitlines() if ARGPARSE_HELP_LINE not in line)
    if not re.search(r"\bexit (codes?|status)", own):
        problems.append(f"{name} --help: its exit codes are not documented ('exit codes: ...')")
    for option in sorted(bash_options(path)):
        if option not in text:
            problems.append(f"{name} --help: option {option} is accepted but not in the help")
    return problems


def check_bogus(path, rc, err):
    name = os.path.basename(path)
    problems = []
    if rc != 2:
        problems.append(f"{name} --no-such-flag: exit {rc} (want 2)")
    if not any(line.lower().startswith("usage:") for line in err.splitlines()):
        problems.append(f"{name} --no-such-flag: no line starting with 'usage:' on stderr")
    return problems


def commands(tools_dir):
    return sorted(os.path.join(tools_dir, n) for n in os.listdir(tools_dir)
                  if os.path.isfile(os.path.join(tools_dir, n)))


def check_tools(tools_dir, cwd):
    """Every problem of the commands directly under TOOLS_DIR, and their count."""
    problems = []
    found = commands(tools_dir)
    for path in found:
        if not os.access(path, os.X_OK):
            problems.append(f"{os.path.basename(path)}: not executable")
            continue
        rc, out, err = run(path, "--help", cwd)
        problems += check_help(path, rc, out, err)
        rc, _, err = run(path, "--no-such-flag", cwd)
        problems += check_bogus(path, rc, err)
    return problems, len(found)


def snapshot(root):
    """git status outside build/, and (size, mtime) of every file outside .git and build*."""
    status = subprocess.run(["git", "-C", root, "status", "--porcelain", "--ignored",
                             "--untracked-files=all", "--", ".", ":(exclude)build"],
                            capture_output=True, text=True)
    files = {}
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if x != ".git" and x != "__pycache__" and
                   not (d == root and x.startswith("build"))]
        for n in names:
            p = os.path.join(d, n)
            try:
                st = os.lstat(p)
            except OSError:
                continue
            files[os.path.relpath(p, root)] = (st.st_size, st.st_mtime_ns)
    lines = set(line for line in status.stdout.splitlines() if "__pycache__" not in line)
    return lines, files


def tree_changes(before, after):
    (git0, files0), (git1, files1) = before, after
    changes = [f"git status: {x}" for x in sorted(git1 ^ git0)]
    for path in sorted(set(files0) | set(files1)):
        if files0.get(path) != files1.get(path):
            what = "new" if path not in files0 else "gone" if path not in files1 else "changed"
            changes.append(f"{what}: {path}")
    return changes


def self_check():
    """A command that ignores its arguments (and one without the exec bit) is reported."""
    with tempfile.TemporaryDirectory() as d:
        careless = os.path.join(d, "careless")
        with open(careless, "w") as f:
            f.write("#!/usr/bin/env bash\n# does its job whatever it is given\n"
                    "while [[ $# -gt 0 ]]; do\n  case $1 in\n    --fast) ;;\n  esac\n  shift\n"
                    "done\nexit 0\n")
        os.chmod(careless, 0o755)
        with open(os.path.join(d, "plain"), "w") as f:
            f.write("#!/usr/bin/env bash\n")
        problems, n = check_tools(d, d)
    text = "\n".join(problems)
    want = ["careless --help: no 'usage'", "careless --help: its exit codes",
            "option --fast is accepted", "careless --no-such-flag: exit 0 (want 2)",
            "careless --no-such-flag: no line", "plain: not executable"]
    missing = [w for w in want if w not in text]
    return n == 2 and not missing, missing


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", required=True, help="the source tree")
    a = ap.parse_args()
    root = os.path.realpath(a.root)
    ok, missing = self_check()
    if not ok:
        print(f"FAIL: the checker misses a careless command's faults: {missing}")
        return 1
    print("ok: a command ignoring its arguments is reported (self check)")
    before = snapshot(root)
    problems, n = check_tools(os.path.join(root, "tools"), root)
    changes = tree_changes(before, snapshot(root))
    for p in problems:
        print(f"FAIL: {p}")
    for c in changes:
        print(f"FAIL: the runs wrote to the tree: {c}")
    if n < 10:
        print(f"FAIL: only {n} commands found under {root}/tools")
        return 1
    if problems or changes:
        return 1
    print(f"ok: {n} commands under tools/ answer --help (exit 0, usage, exit codes, every "
          f"option) and refuse --no-such-flag (exit 2, usage on stderr); the tree is unchanged")
    return 0


if __name__ == "__main__":
    sys.exit(main())
