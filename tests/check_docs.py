#!/usr/bin/python3
"""The repository is self-contained: every relative Markdown link resolves to a file in the tree,
and no tracked file points at the workspace beside the clone (../shared, shared/reference).
Usage: check_docs.py REPO_ROOT. Prints each problem as FILE:LINE and exits 1 if there is any."""
import os
import re
import subprocess
import sys


def main():
    root = sys.argv[1]
    files = subprocess.run(["git", "-C", root, "ls-files"], check=True, capture_output=True,
                           text=True).stdout.split()
    outside = re.compile(r"\.\./shared|shared/reference|shared/STYLE")
    link = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")
    problems = []
    for f in files:
        if f == "tests/check_docs.py":
            continue
        path = os.path.join(root, f)
        try:
            text = open(path, encoding="utf-8").read()
        except (UnicodeDecodeError, IsADirectoryError, FileNotFoundError):
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if outside.search(line):
                problems.append("%s:%d: points outside the repository: %s" % (f, n, line.strip()))
            if f.endswith(".md"):
                for m in link.finditer(line):
                    target = m.group(1)
                    if re.match(r"^[a-z]+:", target):
                        continue
                    if not os.path.exists(os.path.join(os.path.dirname(path), target)):
                        problems.append("%s:%d: broken link %s" % (f, n, target))
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
