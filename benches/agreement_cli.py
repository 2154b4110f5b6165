"""The command line the agreement scripts share: `check` on every file, one line each.

    SCRIPT [--eldyn PATH] [--tol T] FILE ...

`check(eldyn, file, tol)` returns a line of text and True (agrees), False (disagrees) or
None (skipped); any False makes the exit status 1.
"""

import argparse
import sys


def main(doc, check):
    p = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    p.add_argument("--eldyn", default="target/release/eldyn")
    p.add_argument("--tol", type=float, default=1e-9)
    p.add_argument("files", nargs="+")
    a = p.parse_args()
    bad = 0
    for f in a.files:
        text, ok = check(a.eldyn, f, a.tol)
        bad += ok is False
        print(f"{f}: {text}{'  <-- DISAGREES' if ok is False else ''}", flush=True)
    sys.exit(1 if bad else 0)
