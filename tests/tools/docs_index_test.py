#!/usr/bin/python3
"""docs/README.md, the index of the documentation, links every page under docs/ (each
*.md and results.json) once, and links nothing that does not exist.

  docs_index_test.py --root SOURCE_DIR
"""
import argparse
import os
import re
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    docs = os.path.join(ap.parse_args().root, "docs")
    with open(os.path.join(docs, "README.md")) as f:
        links = re.findall(r"\]\(([^)#]+)\)", f.read())
    pages = {n for n in os.listdir(docs)
             if (n.endswith(".md") and n != "README.md") or n == "results.json"}
    failed = []
    for page in sorted(pages - set(links)):
        failed.append(f"docs/README.md does not list docs/{page} (add one line for it)")
    for link in sorted(set(links) - pages):
        failed.append(f"docs/README.md links {link}, which is not a page under docs/")
    for link in sorted({x for x in links if links.count(x) > 1}):
        failed.append(f"docs/README.md lists {link} more than once")
    for msg in failed:
        print(f"FAIL {msg}")
    print(f"{len(pages)} pages, {len(failed)} problem(s)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
