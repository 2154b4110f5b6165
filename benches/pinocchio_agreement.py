#!/usr/bin/env python3
"""Agreement of `eldyn eval FILE --json` with Pinocchio on URDF files.

    python3 benches/pinocchio_agreement.py [--eldyn PATH] [--tol T] FILE.urdf ...

For each file, at one random state (seeded by the file's name) of eldyn's coordinates,
compares M, C, g and tau = M qdd + C qd + g + friction with Pinocchio's crba,
computeCoriolisMatrix, computeGeneralizedGravity and rnea (to which the file's
<dynamics damping friction> is added, a mimic joint's on the coordinate it follows as
a^2 damping and |a| friction), relative to the largest entry of each.

Pinocchio is built from the file without mimic joints (fixed base), so that each mimic
joint is a coordinate of its own, and its results are reduced to eldyn's coordinates
through the constant map x = G q + o of the mimic constraints: G^T M G, G^T g,
G^T C(x, G qd) G (the Christoffel symbols of G^T M G are those of M contracted with G)
and G^T rnea(x, G qd, G qdd). Pinocchio's own mimic joints (mimic=True) are not used:
they refuse a joint that mimics a later one or one of another kind (a continuous joint
following a revolute one), and its computeCoriolisMatrix there meets neither
Mdot = C + C^T nor C qd = rnea(q, qd, 0) - g. Coordinates are matched by joint name.

A file either side refuses is reported with the other side's verdict; only a numeric
disagreement above --tol (default 1e-9: descriptions that write right angles with 11 or
12 digits are evaluated with them snapped) makes the exit status 1. Needs the Python
bindings of Pinocchio (`pip install pin`) and a built `eldyn`
(`cargo build --release`).
"""

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.dont_write_bytecode = True  # the shared module is imported from benches/

from agreement_cli import main  # noqa: E402


def eldyn_eval(exe, path, q=None, qd=None, qdd=None):
    args = [exe, "eval", path, "--json"]
    for flag, v in (("--q", q), ("--qd", qd), ("--qdd", qdd)):
        if v is not None:
            args += [flag, ",".join(repr(float(x)) for x in v)]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        # The error, not a warning printed before it (a coordinate that moves no mass).
        lines = r.stderr.strip().splitlines()
        errors = [line for line in lines if line.startswith("error")]
        return None, (errors or lines or ["failed"])[0]
    return json.loads(r.stdout), None


def joints_of(path):
    """The <joint> elements of a URDF file. Namespace prefixes the file never declares
    (Gazebo's <sensor:camera>, which ROS's TinyXML reader accepts) are renamed first."""
    text = Path(path).read_text()
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        text = re.sub(r"<(/?)([A-Za-z_][\w.-]*):", r"<\1\2.", text)
        root = ET.fromstring(re.sub(r"(\s)(?!xmlns:)([A-Za-z_][\w.-]*):([\w.-]+=)", r"\1\2.\3", text))
    return root.findall("joint")


def friction_of(path, names, qd):
    """Viscous plus Coulomb friction on the coordinates `names` at rates `qd`."""
    # The robot's own <joint>s: a <transmission> names joints with elements of that tag too.
    joints = {j.get("name"): j for j in joints_of(path)}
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


def relative(got, want, floor=0.0):
    """Largest difference over the largest entry (or `floor`, if larger). A quantity that
    is zero up to round-off on both sides (a C of 1e-20 against an exact 0) counts as
    agreeing."""
    got, want = np.asarray(got, float), np.asarray(want, float)
    diff = np.max(np.abs(got - want), initial=0.0)
    scale = max(np.max(np.abs(want), initial=0.0), floor)
    if scale < 1e-12 and diff < 1e-15:
        return 0.0
    return float(diff / max(scale, 1e-300))


def coupling(path, model, names):
    """G and o with Pinocchio's coordinates (every movable joint one, mimic joints too)
    x = G q + o for eldyn's q (`names`): a mimic joint is a q + b of the joint it names,
    a mimic of a mimic resolved to the free joint at the end."""
    joints = {j.get("name"): j for j in joints_of(path)}
    index = {n: k for k, n in enumerate(names)}
    g, o = np.zeros((model.nv, len(names))), np.zeros(model.nv)
    for jid in range(1, model.njoints):
        name, row = model.names[jid], model.joints[jid].idx_v
        a, b, source = 1.0, 0.0, name
        while source not in index:
            m = joints[source].find("mimic") if source in joints else None
            if m is None:
                return None, None
            # q_source = multiplier q_next + offset.
            mult, off = float(m.get("multiplier", "1")), float(m.get("offset", "0"))
            a, b, source = a * mult, a * off + b, m.get("joint")
        g[row, index[source]] = a
        o[row] = b
    return g, o


def check(exe, path, tol):
    rng = np.random.default_rng(zlib.crc32(Path(path).name.encode()))
    try:
        model = pin.buildModelFromUrdf(path)
    except Exception as e:  # Pinocchio refuses the file
        # Generating reads the file without knowing its number of coordinates.
        r = subprocess.run([exe, "generate", path], capture_output=True, text=True)
        verdict = "eldyn reads it" if r.returncode == 0 else "eldyn refuses it too: " + (
            r.stderr.strip().splitlines() or ["failed"])[0]
        return f"Pinocchio refuses it ({str(e).splitlines()[0][:60]}); {verdict}", True
    data = model.createData()
    # Without --q eldyn reads the file and names how many coordinates it has.
    first, err = eldyn_eval(exe, path)
    if first is None and err.startswith("error: missing --q"):
        n = int(re.search(r"\((\d+) ", err).group(1))
        first, err = eldyn_eval(exe, path, np.zeros(n), np.zeros(n))
    if first is None:
        return f"eldyn refuses it: {err}", True
    names = first["names"]
    n = len(names)
    g, o = coupling(path, model, names)
    if g is None:
        return f"coordinates: eldyn {names}, Pinocchio {list(model.names[1:])}", False
    q, qd, qdd = (rng.uniform(-1.5, 1.5, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
    out, err = eldyn_eval(exe, path, q, qd, qdd)
    if out is None:
        return f"eldyn eval failed: {err}", False
    qp = pin.integrate(model, pin.neutral(model), g @ q + o)
    v, a = g @ qd, g @ qdd
    m = pin.crba(model, data, qp)
    m = np.triu(m) + np.triu(m, 1).T
    e = {
        "M": relative(out["M"], g.T @ m @ g),
        "g": relative(out["g"], g.T @ pin.computeGeneralizedGravity(model, data, qp)),
        "C": relative(np.asarray(out["C"], float).reshape(n, n),
                      g.T @ pin.computeCoriolisMatrix(model, data, qp, v) @ g),
        "tau": relative(out["tau"],
                        g.T @ pin.rnea(model, data, qp, v, a) + friction_of(path, names, qd)),
    }
    mimic = model.nv - n
    text = f"n={n}" + (f" ({mimic} mimic)" if mimic else "") + " " + " ".join(
        f"{k} {v:.0e}" for k, v in e.items())
    return text, all(v <= tol for v in e.values())


if __name__ == "__main__":
    main(__doc__, check)
