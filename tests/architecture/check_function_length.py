#!/usr/bin/python3
"""Every non-test function of the tree is at most 80 lines long.

  tests/architecture/check_function_length.py [--root DIR] [--limit N]
                                              [--allowlist FILE] [--top N]

What is measured:
  C++     every function defined in common/, firmware/ and hil_plant/
          (*.cpp, *.hpp, *.h, *.cc): free functions, member functions defined
          in or out of their class, operators, and lambdas bound at namespace
          or class scope. A lambda or local class inside a function belongs
          to that function. Found by brace matching on the text with comments,
          string and character literals (raw strings included) and
          preprocessor lines blanked out.
  Python  every def in the Python files of tools/ and tests/ (*.py, and
          files without an extension that start with a python shebang),
          found with the ast module; a nested def counts on its own and
          inside its parent.
A function's length is the number of lines from the line holding its name
(for Python, the def line) to its closing brace or last line, both included.

Test code is exempt: every C++ file under tests/ (not scanned), Python test
files (test_*.py, *_test.py) and Python functions named test_*. Support code
under tests/ (check_architecture.py, tests/qemu's drivers, fixture builders)
is not test code and is measured.

An optional allowlist (--allowlist FILE; the tree's own test uses none)
names, one "path:function" per line, functions that may stay over the limit
while a branch splits them; each is still printed. An entry that is no longer over the
limit, or no longer found, is an error: the list only shrinks.

Prints the longest functions (five unless --top), then one line per function
over the limit. Exit status 0 when none is over the limit (or all of those
are allowlisted), 1 otherwise, 2 when a C++ file's braces do not balance
(the scanner could not read it, so the result would be wrong).
"""
import argparse
import ast
import os
import re
import sys

CPP_TOPS = ("common", "firmware", "hil_plant")
CPP_SUFFIXES = (".cpp", ".hpp", ".h", ".cc")
PY_TOPS = ("tools", "tests")
LIMIT = 80


class Function:
    def __init__(self, path, name, first, last):
        self.path, self.name, self.first, self.last = path, name, first, last

    @property
    def lines(self):
        return self.last - self.first + 1

    @property
    def key(self):
        return f"{self.path}:{self.name}"

    def __repr__(self):
        return f"{self.lines:5d}  {self.path}:{self.first}  {self.name}"


class ScanError(Exception):
    pass


# --- C++ -------------------------------------------------------------------

def blank_cpp(text):
    """The text with comments, literals and preprocessor lines replaced by
    spaces (newlines kept, so offsets and line numbers stay). String and
    character literals keep their quotes."""
    out = list(text)
    n = len(text)
    i = 0
    line_start = True  # only whitespace since the last newline

    def blank(a, b):
        for k in range(a, b):
            if out[k] != "\n":
                out[k] = " "

    while i < n:
        c = text[i]
        if c == "\n":
            line_start = True
            i += 1
            continue
        if c in " \t\r\f\v":
            i += 1
            continue
        if line_start and c == "#":
            j = i
            while j < n and text[j] != "\n":
                if text.startswith("/*", j):  # a block comment may continue the line
                    end = text.find("*/", j + 2)
                    j = n if end < 0 else end + 2
                    continue
                if text[j] == "\\" and j + 1 < n and text[j + 1] == "\n":
                    j += 2
                    continue
                j += 1
            blank(i, j)
            i = j
            continue
        line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            while j < n and text[j - 1] == "\\":  # a continued line comment
                k = text.find("\n", j + 1)
                j = n if k < 0 else k
            blank(i, j)
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            blank(i, j)
            i = j
        elif c == '"' and re.search(r"(?:\b|(?<=[\s(,=]))(?:u8|u|U|L)?R$", text[max(0, i - 3):i]):
            m = re.compile(r'"([^ ()\\\t\n]{0,16})\(').match(text, i)
            if not m:
                raise ScanError(f"raw string at offset {i} not understood")
            close = ")" + m.group(1) + '"'
            j = text.find(close, m.end())
            if j < 0:
                raise ScanError(f"raw string at offset {i} never ends")
            blank(i + 1, j + len(close) - 1)
            i = j + len(close)
        elif c == '"' or (c == "'" and not in_number(text, i)):
            j = i + 1
            while j < n and text[j] != c:
                if text[j] == "\\":
                    j += 1
                elif text[j] == "\n":
                    raise ScanError(f"literal at offset {i} runs past the end of its line")
                j += 1
            blank(i + 1, j)
            i = j + 1
        else:
            i += 1
    return "".join(out)


def in_number(text, i):
    """True when the ' at i is a digit separator (1'000'000)."""
    j = i
    while j > 0 and (text[j - 1].isalnum() or text[j - 1] in "_.'"):
        j -= 1
    return j < i and text[j].isdigit()


_QUALIFIERS = re.compile(
    r"(?:\s*(?:const|volatile|noexcept(?:\s*\([^()]*\))?|override|final|mutable|&&|&"
    r"|->[^;{}]*?))*\s*$")
_SCOPE = re.compile(r"(?:^|[\s>])(namespace|class|struct|union|enum)\b")
_NOT_A_NAME = {"decltype", "alignas", "__attribute__", "noexcept", "sizeof", "alignof",
               "static_assert", "return", "if", "for", "while", "switch", "catch"}


def paren_spans(header):
    """[(open, close)] of the top-level parenthesis pairs of header."""
    spans, depth, start = [], 0, 0
    for k, ch in enumerate(header):
        if ch == "(":
            if depth == 0:
                start = k
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                spans.append((start, k))
    return spans


def classify(header):
    """What a "{" at namespace or class scope opens, from the text before it
    (back to the last ; { or } of that scope, inner brace-inits shown as {}):
    ("scope", name), ("function", name, name_offset) or ("init",)."""
    h = header.rstrip()
    if re.search(r"\bextern\s*\"\s*\"$", h):
        return ("scope", "")
    spans = paren_spans(h)
    # A constructor's initializer list: ") : a_(x), b_{y}" after the parameters.
    body_end = None
    for open_, close in spans:
        m = re.match(r"\s*(?:noexcept\s*)?:(?!:)", h[close + 1:])
        if m:
            body_end = close
            tail = h[close + 1 + m.end():]
            if not re.search(r"[)}]\s*$", tail):
                return ("init",)
            break
    if body_end is None:
        stripped = _QUALIFIERS.sub("", h) if re.search(r"\)", h) else h
        if not stripped.endswith(")"):
            m = _SCOPE.search(" " + h)
            if m and "(" not in h[:max(0, m.start() - 1)].replace("template", ""):
                name = re.findall(r"[A-Za-z_]\w*", h[m.end() - 1:])
                words = [w for w in name if w not in ("class", "struct", "union", "enum",
                                                      "final", "alignas", "public",
                                                      "private", "protected", "virtual")]
                return ("scope", words[0] if words and m.group(1) != "namespace" else "")
            return ("init",)
        body_end = len(stripped) - 1
    # The parameter list: the first top-level (...) right after a name.
    for open_, close in spans:
        if close > body_end:
            break
        m = re.search(r"((?:[A-Za-z_]\w*(?:<[^;{}()]*>)?::)*"
                      r"(?:operator\s*(?:\(\)|[^\s(]+)|~?[A-Za-z_]\w*))\s*$", h[:open_])
        if m and m.group(1) not in _NOT_A_NAME:
            if m.group(1).startswith("operator") and h[open_:].startswith("()"):
                continue  # operator() : the next (...) holds the parameters
            return ("function", re.sub(r"\s+", " ", m.group(1)), m.start(1))
        if re.search(r"\]\s*$", h[:open_]):  # a lambda bound to a name
            bound = re.search(r"([A-Za-z_]\w*)\s*(?:\{\s*\}\s*)?=\s*\[[^\]]*\]\s*$", h[:open_])
            name = bound.group(1) if bound else "lambda"
            return ("function", name, bound.start(1) if bound else open_)
    return ("init",)


def blank_braces(header):
    """header with the text inside its balanced {...} blanked out (offsets
    kept): a brace-initialiser inside a declaration reads as "{ }"."""
    out, depth = list(header), 0
    for k, ch in enumerate(header):
        if ch == "}":
            depth -= 1
        if depth > 0 and ch != "\n":
            out[k] = " "
        if ch == "{":
            depth += 1
    return "".join(out)


def cpp_functions(path, text):
    """The functions defined in one C++ file, as Function(path, name, first, last)."""
    code = blank_cpp(text)
    line_of = []
    line = 1
    for ch in code:
        line_of.append(line)
        if ch == "\n":
            line += 1
    found = []
    # Stack entries: (kind, name, first line). Kinds: "scope" (namespace,
    # class, extern "C"), "function", "init" (a brace-initialiser at scope
    # level), "inner" (any brace inside a function or an initialiser).
    stack = []
    header_start = 0  # where the declaration being read began

    for k, ch in enumerate(code):
        top = stack[-1][0] if stack else "scope"
        if ch == "{":
            if top != "scope":
                stack.append(("inner", "", 0))
                continue
            header = blank_braces(code[header_start:k])
            kind = classify(header)
            if kind[0] == "scope":
                stack.append(("scope", kind[1], 0))
                header_start = k + 1
            elif kind[0] == "function":
                classes = "::".join(e[1] for e in stack if e[0] == "scope" and e[1])
                name = kind[1]
                if classes and "::" not in name:
                    name = f"{classes}::{name}"
                stack.append(("function", name, line_of[header_start + kind[2]]))
            else:
                stack.append(("init", "", 0))  # the declaration goes on after it
        elif ch == "}":
            if not stack:
                raise ScanError(f"line {line_of[k]}: '}}' without '{{'")
            kind, name, first = stack.pop()
            if kind == "function":
                found.append(Function(path, name, first, line_of[k]))
            if kind in ("function", "scope"):
                header_start = k + 1
        elif top == "scope" and (ch == ";" or (ch == ":" and re.search(
                r"\b(?:public|private|protected)\s*$", code[header_start:k]))):
            header_start = k + 1
    if stack:
        raise ScanError(f"{len(stack)} '{{' never closed")
    return found


# --- Python ----------------------------------------------------------------

def is_python(path):
    if path.endswith(".py"):
        return True
    if "." in os.path.basename(path):
        return False
    try:
        with open(path, "rb") as f:
            first = f.readline(200)
    except OSError:
        return False
    return first.startswith(b"#!") and b"python" in first


def is_test_file(path):
    base = os.path.basename(path)
    return base.endswith(".py") and (base.startswith("test_") or base.endswith("_test.py"))


def python_functions(path, text):
    tree = ast.parse(text, filename=path)
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = prefix + child.name
                if not child.name.startswith("test_"):
                    found.append(Function(path, name, child.lineno, child.end_lineno))
                visit(child, name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            else:
                visit(child, prefix)

    visit(tree, "")
    return found


# --- the tree --------------------------------------------------------------

def walk(root, tops):
    for top in tops:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames[:] = sorted(d for d in dirnames if d not in ("__pycache__", "data"))
            for name in sorted(filenames):
                full = os.path.join(dirpath, name)
                yield full, os.path.relpath(full, root)


def functions(root):
    """Every measured function under root. Raises ScanError naming the file
    the C++ scanner could not balance."""
    found = []
    for full, rel in walk(root, CPP_TOPS):
        if rel.endswith(CPP_SUFFIXES):
            with open(full, encoding="utf-8") as f:
                text = f.read()
            try:
                found += cpp_functions(rel, text)
            except ScanError as e:
                raise ScanError(f"{rel}: {e}") from None
    for full, rel in walk(root, PY_TOPS):
        if is_python(full) and not is_test_file(rel):
            with open(full, encoding="utf-8") as f:
                found += python_functions(rel, f.read())
    return found


def read_allowlist(path):
    if not path:
        return []
    keys = []
    with open(path, encoding="utf-8") as f:
        for raw in f:
            entry = raw.split("#", 1)[0].strip()
            if entry:
                keys.append(entry)
    return keys


def check(root, limit=LIMIT, allowlist=(), top=5):
    """(report lines, number of problems)."""
    found = sorted(functions(root), key=lambda fn: (-fn.lines, fn.path, fn.first))
    report = [f"longest functions (limit {limit} lines):"]
    report += [f"  {fn!r}" for fn in found[:top]]
    problems = 0
    over = [fn for fn in found if fn.lines > limit]
    allowed = set(allowlist)
    for fn in over:
        if fn.key in allowed:
            report.append(f"allowlisted, over {limit} lines: {fn.key} "
                          f"({fn.lines} lines, line {fn.first})")
        else:
            report.append(f"{fn.path}:{fn.first}: {fn.name} is {fn.lines} lines "
                          f"(limit {limit})")
            problems += 1
    over_keys = {fn.key for fn in over}
    for key in allowlist:
        if key not in over_keys:
            report.append(f"allowlist entry {key} is not over {limit} lines (or not found): "
                          "remove it")
            problems += 1
    return report, problems


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--root", default=os.path.abspath(os.path.join(here, "..", "..")))
    parser.add_argument("--limit", type=int, default=LIMIT)
    parser.add_argument("--allowlist", help="file of path:function entries allowed over the limit")
    parser.add_argument("--top", type=int, default=5)
    args = parser.parse_args()
    try:
        report, problems = check(args.root, args.limit, read_allowlist(args.allowlist), args.top)
    except ScanError as e:
        print(f"check_function_length: cannot read {e}", file=sys.stderr)
        return 2
    print("\n".join(report))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
