#!/usr/bin/env python3
"""Y theta of the base parameters against tau, on description files.

    python3 benches/regressor_agreement.py [--eldyn PATH] [--tol T] FILE ...

For each file with coordinates, at one random state (seeded by the file's path; q, qd and
qdd uniform in [-2, 2], so away from most joint limits), compares the tau of
`eldyn regressor FILE --json` (Y(q, qd, qdd) theta plus the nominal part) with the tau of
`eldyn eval FILE --json`, relative to its largest entry. The two are computed apart: the
regressor from the base-parameter reduction and its columns, eval from the dynamics
itself. A file eldyn does not read, or without unknown parameters, is counted as
skipped; a difference above --tol (default 1e-9) or a failure of one command and not the
other makes the exit status 1. Needs a built `eldyn` (`cargo build --release`).
"""

import json
import random
import re
import subprocess
import sys

sys.dont_write_bytecode = True  # the shared module is imported from benches/

from agreement_cli import main  # noqa: E402


def run(exe, *args):
    return subprocess.run([exe, *args], capture_output=True, text=True)


def check(exe, path, tol):
    probe = run(exe, "eval", path)
    m = re.search(r"missing --q \((\d+) ", probe.stderr)
    if not m:
        return "skipped (" + (probe.stderr.strip().splitlines() or ["no coordinates"])[0] + ")", None
    n = int(m.group(1))
    rng = random.Random(path)
    state = []
    for flag in ("--q", "--qd", "--qdd"):
        state += [flag, ",".join(repr(rng.uniform(-2, 2)) for _ in range(n))]
    a = run(exe, "regressor", path, *state, "--json")
    b = run(exe, "eval", path, *state, "--json")
    if a.returncode != 0 and "no unknown parameter" in a.stderr:
        return "skipped (no unknown parameter)", None
    if a.returncode != 0 or b.returncode != 0:
        return f"failed: {(a.stderr or b.stderr).strip()[:200]}", False
    y_theta, tau = json.loads(a.stdout)["tau"], json.loads(b.stdout)["tau"]
    scale = max([abs(t) for t in tau], default=0.0)
    diff = max((abs(x - t) for x, t in zip(y_theta, tau)), default=0.0)
    err = 0.0 if scale < 1e-12 and diff < 1e-15 else diff / max(scale, 1e-300)
    params = len(json.loads(a.stdout)["parameters"])
    return f"n={n} p={params} Y theta - tau {err:.0e}", err <= tol


if __name__ == "__main__":
    main(__doc__, check)
