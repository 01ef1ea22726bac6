#!/usr/bin/env python3
"""Runs the blocks of a docs page that a reader would type, so a renamed flag or function
breaks the build and not the reader:

    /usr/bin/python3 tests/docs/run_blocks.py BUILD PAGE.md [--keep DIR]

A block runs when its fence's info string has the word `run` after the language:
```` ```sh run ```` (bash -euo pipefail) or ```` ```python run ````. The page's blocks run in
order in one fresh folder (a temporary one, or DIR with --keep), where `examples` and `docs`
link to the repository's, BUILD/bin (chiaro, chiaro-studio) comes first on PATH and the built
module BUILD/python is importable; Python blocks share one namespace, as if typed into one
interpreter session. Other blocks (```sh, ```python, ```text ...) are shown, not run;
```python blender-run blocks are Blender's (tests/blender/test_tutorial.py runs them).
Exit 0 when every block ran, 1 naming the page, the block's line and what failed."""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FENCE = re.compile(r"^```(\S*)(.*)$")


def blocks(path):
    """(line, language, code) of every block marked `run`."""
    out, inside = [], None
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if inside is None:
                m = FENCE.match(line)
                if m and m.group(1):
                    inside = (n, m.group(1), "run" in m.group(2).split(), [])
            elif line.startswith("```"):
                start, lang, marked, code = inside
                if marked:
                    if lang not in ("sh", "bash", "python"):
                        sys.exit("%s:%d: a `run` block must be sh, bash or python, not %r" % (path, start, lang))
                    out.append((start, lang, "\n".join(code) + "\n"))
                inside = None
            else:
                inside[3].append(line)
    if inside is not None:
        sys.exit("%s:%d: the block is not closed" % (path, inside[0]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build")
    ap.add_argument("page")
    ap.add_argument("--keep", help="run in this folder (made; kept afterwards)")
    a = ap.parse_args()
    build, page = os.path.abspath(a.build), os.path.abspath(a.page)
    todo = blocks(page)
    if not todo:
        sys.exit("%s: no block is marked `run`" % page)
    if a.keep:
        work = os.path.abspath(a.keep)
        os.makedirs(work, exist_ok=True)
    else:
        work = tempfile.mkdtemp(prefix="chiaro-docs-")
    for name in ("examples", "docs"):  # as a reader in the repository's folder sees them
        link = os.path.join(work, name)
        if not os.path.lexists(link):
            os.symlink(os.path.join(ROOT, name), link)
    os.environ["PATH"] = os.path.join(build, "bin") + os.pathsep + os.environ.get("PATH", "")
    pypath = os.path.join(build, "python")
    os.environ["PYTHONPATH"] = pypath + os.pathsep + os.environ.get("PYTHONPATH", "")
    os.environ["LP_NUM_THREADS"] = "1"
    sys.path.insert(0, pypath)
    os.chdir(work)
    namespace = {"__name__": "__main__"}
    try:
        for line, lang, code in todo:
            where = "%s:%d" % (os.path.relpath(page, ROOT), line)
            print("run_blocks: %s (%s)" % (where, lang), flush=True)
            if lang == "python":
                try:
                    exec(compile(code, where, "exec"), namespace)
                except Exception:
                    traceback.print_exc()
                    print("FAIL: the Python block at %s" % where)
                    return 1
            else:
                r = subprocess.run(["bash", "-euo", "pipefail", "-c", code])
                if r.returncode != 0:
                    print("FAIL: the shell block at %s exited with %d" % (where, r.returncode))
                    return 1
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    print("run_blocks: %d blocks of %s ran" % (len(todo), os.path.relpath(page, ROOT)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
