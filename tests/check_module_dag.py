#!/usr/bin/python3
"""Checks that the code's #includes follow the module DAG that the build states.

build/module_dag.json (written by CMake from vrg_add_library) gives, for every library, its folder
and the folders it may include from: its own and those of every library it links, transitively.
Every non-test source in a library's folder may include project headers only from those folders,
and every folder holding library code must belong to a library: its own, or the nearest folder
above it that has one (a library's driver subfolders, like devices/vive/). Exits 1 and names each
offending file, line and include.
"""
import json
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
# Folders of executables and cross-stage tests, which sit on top and may include anything.
TOP = {"apps", "bench", "fuzz", "tests"}


def is_test(name):
    return name.endswith("_test.cc") or name.endswith("test_util.h") or name.endswith("_fuzz.cc")


def owner(folder, folders):
    """The library folder that `folder` belongs to: itself or its nearest ancestor with a library."""
    while folder and folder not in folders:
        folder = os.path.dirname(folder)
    return folder or None


def main(root, dag_path):
    dag = json.load(open(dag_path))
    folders = {entry["folder"]: (lib, set(entry["may_include"])) for lib, entry in dag.items()}
    problems = []
    for dirpath, dirs, files in os.walk(root):
        rel = os.path.relpath(dirpath, root)
        dirs[:] = [d for d in dirs if not d.startswith(".") and d not in ("build", "out")]
        if rel == "." or rel.split(os.sep)[0] in TOP:
            continue
        sources = [f for f in files if f.endswith((".cc", ".h")) and not is_test(f)]
        if not sources:
            continue
        home = owner(rel, folders)
        if home is None:
            problems.append(f"{rel}/: holds library code ({sources[0]}) but no library")
            continue
        lib, allowed = folders[home]
        for f in sorted(sources):
            path = os.path.join(dirpath, f)
            for n, line in enumerate(open(path, encoding="utf-8"), 1):
                m = INCLUDE.match(line)
                if not m or "/" not in m.group(1):
                    continue
                if not os.path.isfile(os.path.join(root, m.group(1))):
                    continue  # a generated or system header
                target = owner(os.path.dirname(m.group(1)), folders)
                if target not in allowed:
                    problems.append(f"{rel}/{f}:{n}: {lib} includes \"{m.group(1)}\", but "
                                    f"{os.path.dirname(m.group(1))}/ is not below it (it may include: "
                                    f"{', '.join(sorted(allowed))})")
    for p in problems:
        print(p)
    print(f"module DAG: {len(folders)} libraries, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: check_module_dag.py REPO_ROOT BUILD/module_dag.json")
    sys.exit(main(sys.argv[1], sys.argv[2]))
