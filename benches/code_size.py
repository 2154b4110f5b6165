#!/usr/bin/env python3
"""The time of a generated Coriolis matrix against the size of its machine code.

    python3 benches/code_size.py [--eldyn PATH] [--zero K,K,...] [--rounds R]
                                 [--work DIR] FILE

Generates FILE's module with `eldyn generate` and builds, in a scratch Cargo project outside
the workspace (DIR, a new temporary directory by default), one binary for each K: the
module with the first K computed entries of C (in the order of the matrix it returns,
column by column) replaced by zero, so that the compiler drops the work only they need.
Each binary times `coriolis` alone, compiled `#[inline(never)]`: the fastest of 31
batches of 800 calls over 1024 random states (angles in [-3.14, 3.14], rates in [-1, 1]).
The binaries run in turn, R rounds (3 by default), so that a change of the machine's clock
or load reaches them alike.

Prints, for each K, the bytes and instructions of the compiled `coriolis` (`nm -S`,
`objdump -d`), its fastest round in ns, the slowest round, and ns per instruction. The
time follows the work only while the code fits the instruction cache: where C in its loop
outgrows it, the time per instruction steps up (benches/README.md, "Two build settings for
C, and the size of C"). Needs binutils (nm, objdump) and a built `eldyn`
(`cargo build --release`); the build uses the workspace's `.cargo/config.toml`.
"""

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

MAIN = """\
mod model;
use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::Model;
use std::hint::black_box;

const N: usize = model::N;

fn main() {
    let m = model::ROBOT;
    let mut s: u64 = 12345;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let states: Vec<(SVector<f64, N>, SVector<f64, N>)> = (0..1024)
        .map(|_| {
            let q = SVector::from_fn(|_, _| 3.14 * rnd());
            (q, SVector::from_fn(|_, _| rnd()))
        })
        .collect();
    let mut best = f64::INFINITY;
    let mut acc = 0.0;
    for _ in 0..31 {
        let t = std::time::Instant::now();
        for k in 0..800 {
            let (q, qd) = &states[k & 1023];
            let c = m.coriolis(black_box(q), black_box(qd));
            acc += c[(k % N, (k / N) % N)];
        }
        best = best.min(t.elapsed().as_nanos() as f64 / 800.0);
    }
    println!("{best:.1} {acc}");
}
"""


def variant(module, k):
    """The module with C's first `k` computed entries zeroed and `coriolis` not inlined
    (the module's function that holds the body; the trait method calls it)."""
    start = module.index("\nfn coriolis(") + 1
    head = module[:start]
    mark = head.rindex("#[inline]")
    head = head[:mark] + "#[inline(never)]" + head[mark + len("#[inline]"):]
    body = module[start:]
    begin = body.index("ArrayStorage([")
    end = body.index("])", begin)
    names = re.findall(r"\bt\d+\b", body[begin:end])
    if k > len(names):
        sys.exit(f"--zero {k}: C has only {len(names)} computed entries")
    zero = set(names[:k])
    matrix = re.sub(r"\bt\d+\b", lambda m: "0.0" if m.group(0) in zero else m.group(0),
                    body[begin:end])
    body = body[:begin] + matrix + body[end:]
    robot = re.search(r"^impl Model<N> for (\w+) \{", module, re.M)
    if robot is None:
        sys.exit("the generated module implements no Model<N>")
    return head + body + f"\n/// The model timed.\npub const ROBOT: {robot.group(1)} = {robot.group(1)};\n"


def code_of(binary):
    """Bytes and instructions of the binary's `coriolis`."""
    nm = subprocess.run(["nm", "-S", str(binary)], capture_output=True, text=True, check=True)
    for line in nm.stdout.splitlines():
        parts = line.split()
        if len(parts) == 4 and "coriolis" in parts[3]:
            addr, size = int(parts[0], 16), int(parts[1], 16)
            dump = subprocess.run(
                ["objdump", "-d", "--no-show-raw-insn", f"--start-address={addr}",
                 f"--stop-address={addr + size}", str(binary)],
                capture_output=True, text=True, check=True)
            count = sum(1 for l in dump.stdout.splitlines() if re.match(r"^\s+[0-9a-f]+:\s", l))
            return size, count
    sys.exit(f"{binary}: no coriolis symbol")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file")
    ap.add_argument("--eldyn", default=str(ROOT / "target/release/eldyn"))
    ap.add_argument("--zero", default="0,4,8,9,10,14,21")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--work")
    args = ap.parse_args()
    zeros = [int(x) for x in args.zero.split(",")]
    gen = subprocess.run([args.eldyn, "generate", args.file], capture_output=True, text=True)
    if gen.returncode != 0:
        sys.exit(gen.stderr.strip())
    module = gen.stdout
    work = Path(args.work or tempfile.mkdtemp(prefix="eldyn-code-size-"))
    (work / "src").mkdir(parents=True, exist_ok=True)
    (work / ".cargo").mkdir(exist_ok=True)
    shutil.copy(ROOT / ".cargo/config.toml", work / ".cargo/config.toml")
    shutil.copy(ROOT / "Cargo.lock", work / "Cargo.lock")
    (work / "Cargo.toml").write_text(
        '[package]\nname = "code-size"\nversion = "0.0.0"\nedition = "2021"\n'
        "[workspace]\n"
        f'[dependencies]\neldyn-runtime = {{ path = "{ROOT / "runtime"}", features = ["std"] }}\n')
    (work / "src/main.rs").write_text(MAIN)
    binaries = []
    for k in zeros:
        (work / "src/model.rs").write_text("#![allow(clippy::all, unused)]\n" + variant(module, k))
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=work, check=True)
        binary = work / f"c{k}"
        shutil.copy(work / "target/release/code-size", binary)
        binaries.append((k, binary, *code_of(binary)))
    times = {k: [] for k in zeros}
    for _ in range(args.rounds):
        for k, binary, _, _ in binaries:
            out = subprocess.run([str(binary)], capture_output=True, text=True, check=True)
            times[k].append(float(out.stdout.split()[0]))
    print(f"{Path(args.file).name}: C with k entries zeroed, {args.rounds} rounds in turn ({work})")
    print(f"{'k':>4} {'bytes':>8} {'instr':>7} {'fastest ns':>11} {'slowest ns':>11} {'ns/instr':>9}")
    for k, _, size, count in binaries:
        t = times[k]
        print(f"{k:>4} {size:>8} {count:>7} {min(t):>11.1f} {max(t):>11.1f} {min(t) / count:>9.4f}")


if __name__ == "__main__":
    main()
