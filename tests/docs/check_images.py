#!/usr/bin/env python3
"""Every picture a page of README.md and docs/*.md shows exists, each at most 250 KB and all of
docs/img at most 6 MB; and every picture in docs/img is shown by some page.

    /usr/bin/python3 tests/docs/check_images.py [ROOT]

Pictures are Markdown images ![alt](path) and HTML <img src="path">, relative to the page.
`make docs-images` makes them (tools/docs_images.py). Exit 1 naming each problem."""
import glob
import os
import re
import sys

MAX_ONE = 250 * 1024
MAX_ALL = 6 * 1024 * 1024
IMAGE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|<img\s[^>]*src=\"([^\"]+)\"")


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    pages = [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs", "*.md")))
    problems, shown = [], set()
    for page in pages:
        with open(page, encoding="utf-8") as f:
            text = f.read()
        for m in IMAGE.finditer(text):
            ref = m.group(1) or m.group(2)
            line = text.count("\n", 0, m.start()) + 1
            where = "%s:%d" % (os.path.relpath(page, root), line)
            if re.match(r"[a-z]+://", ref):
                problems.append("%s: %s is not in the repository (pictures come from make docs-images)" % (where, ref))
                continue
            path = os.path.normpath(os.path.join(os.path.dirname(page), ref))
            shown.add(path)
            if not os.path.isfile(path):
                problems.append("%s: %s does not exist (make docs-images)" % (where, ref))
            elif os.path.getsize(path) > MAX_ONE:
                problems.append("%s: %s is %d bytes (at most %d)" % (where, ref, os.path.getsize(path), MAX_ONE))
    img = sorted(glob.glob(os.path.join(root, "docs", "img", "*")))
    total = sum(os.path.getsize(p) for p in img)
    if total > MAX_ALL:
        problems.append("docs/img holds %d bytes (at most %d)" % (total, MAX_ALL))
    for p in img:
        if os.path.normpath(p) not in shown:
            problems.append("%s is shown by no page" % os.path.relpath(p, root))
    for p in problems:
        print("FAIL:", p)
    print("check_images: %d pictures shown by %d pages, docs/img %d bytes in %d files"
          % (len(shown), len(pages), total, len(img)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
