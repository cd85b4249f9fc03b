"""Every `physics.md §N.M` (or "physics.md section N.M") cited in the repository names a heading
of docs/physics.md, so that a reader following a comment finds the derivation.

usage: physics_sections_test.py SOURCE_DIR"""

import os
import re
import sys

SCANNED = ("core", "api", "server", "tests", "clients", "scripts", "docs", "README.md")
SUFFIXES = (".cc", ".h", ".py", ".sh", ".md", ".json", ".cmake", ".txt")
# "physics.md §4.3", "physics.md §§1.2-1.4", "physics.md section 5.2 d", "physics.md 1.6",
# "physics.md sections 1.4 and 1.6", "physics.md sections 1.1-1.3"
CITATION = re.compile(r"physics\.md[\s,(]*(?:§+|sections?\s+)?((?:\d+(?:\.\d+)*)(?:\s*(?:-|–|and|,)\s*\d+(?:\.\d+)*)*)")
NUMBER = re.compile(r"\d+(?:\.\d+)*")
HEADING = re.compile(r"^#{2,4}\s+(\d+(?:\.\d+)*)\.?\s")


def headings(path):
    with open(path, encoding="utf-8") as f:
        return {m.group(1) for line in f if (m := HEADING.match(line))}


def citations(root):
    for top in SCANNED:
        base = os.path.join(root, top)
        paths = [base] if os.path.isfile(base) else (
            os.path.join(d, f) for d, _, files in os.walk(base) for f in files)
        for path in paths:
            if not path.endswith(SUFFIXES) or "/build" in path:
                continue
            with open(path, encoding="utf-8", errors="replace") as f:
                for lineno, line in enumerate(f, 1):
                    for m in CITATION.finditer(line):
                        for number in NUMBER.findall(m.group(1)):
                            yield os.path.relpath(path, root), lineno, number


def main():
    root = sys.argv[1]
    known = headings(os.path.join(root, "docs", "physics.md"))
    missing, count = [], 0
    for path, lineno, number in citations(root):
        if path == os.path.join("docs", "physics.md"):
            continue
        count += 1
        if number not in known:
            missing.append("%s:%d cites physics.md §%s" % (path, lineno, number))
    if count == 0:
        print("no physics.md citation found: the scan is broken")
        return 1
    for m in missing:
        print("missing heading:", m)
    print("%d citations, %d sections in docs/physics.md, %d missing" % (count, len(known), len(missing)))
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
