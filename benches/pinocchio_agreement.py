#!/usr/bin/env python3
"""Agreement of `eldyn eval FILE --json` with Pinocchio on URDF files.

    python3 benches/pinocchio_agreement.py [--eldyn PATH] [--tol T] FILE.urdf ...

For each file, at one random state (seeded by the file's name) in the coordinates both
read, compares
M, C, g and tau = M qdd + C qd + g + friction with Pinocchio's crba,
computeCoriolisMatrix, computeGeneralizedGravity and rnea (to which the file's
<dynamics damping friction> is added, a mimic joint's on the coordinate it follows as
a^2 damping and |a| friction), relative to the largest entry of each. Pinocchio is built
from the file with mimic=True (fixed base); coordinates are matched by joint name.

On a tree with mimic joints Pinocchio's computeCoriolisMatrix is not the Christoffel
matrix (it meets neither Mdot = C + C^T nor C qd = rnea(q, qd, 0) - g), so there C is
checked through those two identities instead: Mdot by central differences of
Pinocchio's crba along qd, to 1e-7.

A file either side refuses is reported with the other side's verdict; only a numeric
disagreement above --tol (default 1e-9: descriptions that write right angles with 11 or
12 digits are evaluated with them snapped) makes the exit status 1. Needs the Python
bindings of Pinocchio (`pip install pin`) and a built `eldyn`
(`cargo build --release`).
"""

import argparse
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin


def eldyn_eval(exe, path, q=None, qd=None, qdd=None):
    args = [exe, "eval", path, "--json"]
    for flag, v in (("--q", q), ("--qd", qd), ("--qdd", qdd)):
        if v is not None:
            args += [flag, ",".join(repr(float(x)) for x in v)]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        return None, r.stderr.strip().splitlines()[0] if r.stderr.strip() else "failed"
    return json.loads(r.stdout), None


def friction_of(path, names, qd):
    """Viscous plus Coulomb friction on the coordinates `names` at rates `qd`."""
    # The robot's own <joint>s: a <transmission> names joints with elements of that tag too.
    joints = {j.get("name"): j for j in ET.parse(path).getroot().findall("joint")}
    index = {n: k for k, n in enumerate(names)}
    out = np.zeros(len(names))
    for name, j in joints.items():
        d = j.find("dynamics")
        if d is None:
            continue
        damping, coulomb = float(d.get("damping", "0")), float(d.get("friction", "0"))
        a, source = 1.0, name
        while source not in index:
            m = joints[source].find("mimic") if source in joints else None
            if m is None:
                break
            a *= float(m.get("multiplier", "1"))
            source = m.get("joint")
        if source not in index:
            continue
        k = index[source]
        out[k] += a * a * damping * qd[k] + abs(a) * coulomb * np.sign(qd[k])
    return out


def relative(got, want):
    """Largest difference over the largest entry. A quantity that is zero up to round-off
    on both sides (a C of 1e-20 against an exact 0) counts as agreeing."""
    got, want = np.asarray(got, float), np.asarray(want, float)
    diff = np.max(np.abs(got - want), initial=0.0)
    scale = np.max(np.abs(want), initial=0.0)
    if scale < 1e-12 and diff < 1e-15:
        return 0.0
    return float(diff / max(scale, 1e-300))


def check(exe, path, tol, diff_tol=1e-7):
    rng = np.random.default_rng(zlib.crc32(Path(path).name.encode()))
    try:
        model = pin.buildModelFromUrdf(path, mimic=True)
    except Exception as e:  # Pinocchio refuses the file
        first, _ = eldyn_eval(exe, path)
        verdict = "eldyn refuses it too" if first is None else "eldyn reads it"
        return f"Pinocchio refuses it ({str(e).splitlines()[0][:60]}); {verdict}", True
    data = model.createData()
    nv = model.nv
    first, err = eldyn_eval(exe, path, np.zeros(nv), np.zeros(nv))
    if first is None:
        return f"eldyn refuses it: {err}", True
    names = first["names"]
    if len(names) != nv:
        return f"coordinates: eldyn {len(names)}, Pinocchio {nv}", False
    idx = np.array([model.joints[model.getJointId(n)].idx_v for n in names], dtype=int)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, nv), rng.uniform(-1, 1, nv), rng.uniform(-1, 1, nv))
    out, err = eldyn_eval(exe, path, q[idx], qd[idx], qdd[idx])
    if out is None:
        return f"eldyn eval failed: {err}", False
    ix = np.ix_(idx, idx)

    def mass(x):
        m = pin.crba(model, data, pin.integrate(model, pin.neutral(model), x))
        return np.triu(m) + np.triu(m, 1).T

    qp = pin.integrate(model, pin.neutral(model), q)
    e = {
        "M": relative(out["M"], mass(q)[ix]),
        "g": relative(out["g"], pin.computeGeneralizedGravity(model, data, qp)[idx]),
    }
    tau = pin.rnea(model, data, qp, qd, qdd)[idx] + friction_of(path, names, qd[idx])
    e["tau"] = relative(out["tau"], tau)
    c = np.asarray(out["C"], float).reshape(nv, nv)
    mimic = any(j.find("mimic") is not None and j.get("type") != "fixed"
                for j in ET.parse(path).getroot().findall("joint"))
    if mimic:
        h = 1e-6
        mdot = ((mass(q + h * qd) - mass(q - h * qd)) / (2 * h))[ix]
        bias = (pin.rnea(model, data, qp, qd, np.zeros(nv))
                - pin.computeGeneralizedGravity(model, data, qp))[idx]
        e["C qd"] = relative(c @ qd[idx], bias)
        e["Mdot=C+CT"] = relative(c + c.T, mdot)
    else:
        e["C"] = relative(c, pin.computeCoriolisMatrix(model, data, qp, qd)[ix])
    # A central difference of step 1e-6 is good to about 1e-9 of M's scale.
    ok = all(v <= (diff_tol if k == "Mdot=C+CT" else tol) for k, v in e.items())
    text = f"n={nv} " + " ".join(f"{k} {v:.0e}" for k, v in e.items())
    return text, ok


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--eldyn", default="target/release/eldyn")
    p.add_argument("--tol", type=float, default=1e-9)
    p.add_argument("files", nargs="+")
    a = p.parse_args()
    bad = 0
    for f in a.files:
        text, ok = check(a.eldyn, f, a.tol)
        bad += not ok
        print(f"{f}: {text}{'' if ok else '  <-- DISAGREES'}", flush=True)
    sys.exit(1 if bad else 0)
