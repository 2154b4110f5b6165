//! Forward dynamics through M(q), the bias and the straight-line LᵀDL solve
//! (`eldyn_runtime::forward_dynamics`) against the generated articulated-body pass
//! (`forward_dynamics_articulated`) on the bundled arms, in interleaved batches so that
//! their ratio holds on a machine whose speed drifts.
//!
//! Run: `cargo run --release -p eldyn-benches --example forward_dynamics_ab [ROUNDS]`.
//! Each round times 1000 calls of each over 64 fixed states; printed are the fastest and
//! median batch in ns per call and the median of the per-round ratios.

use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::{forward_dynamics, Model};
use eldyn_tests::articulated::{gripper_arm, panda, puma560, ur5, ForwardDynamics};
use eldyn_tests::Rng;
use std::hint::black_box;
use std::time::Instant;

const CALLS: usize = 1000;

fn batch(mut f: impl FnMut(usize)) -> f64 {
    let t0 = Instant::now();
    for k in 0..CALLS {
        f(k);
    }
    t0.elapsed().as_nanos() as f64 / CALLS as f64
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn run<M: Model<N>, const N: usize>(
    name: &str,
    model: M,
    articulated: ForwardDynamics<M, N>,
    rounds: usize,
) {
    let mut rng = Rng::new(7);
    let states: Vec<[SVector<f64, N>; 3]> = (0..64)
        .map(|_| {
            [
                SVector::from_fn(|_, _| rng.uniform(-3.0, 3.0)),
                SVector::from_fn(|_, _| rng.uniform(-2.0, 2.0)),
                SVector::from_fn(|_, _| rng.uniform(-10.0, 10.0)),
            ]
        })
        .collect();
    let (mut solve, mut aba, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        let a = batch(|k| {
            let [q, qd, tau] = &states[k % 64];
            black_box(forward_dynamics(&model, black_box(q), black_box(qd), black_box(tau)).ok());
        });
        let b = batch(|k| {
            let [q, qd, tau] = &states[k % 64];
            black_box(articulated(&model, black_box(q), black_box(qd), black_box(tau)).ok());
        });
        solve.push(a);
        aba.push(b);
        ratio.push(b / a);
    }
    let fastest = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let (sf, af) = (fastest(&solve), fastest(&aba));
    println!(
        "{name:12} LTDL {sf:6.0} ns (median {:6.0})   ABA {af:6.0} ns (median {:6.0})   ABA/LTDL {:.2} (median of rounds {:.2})",
        median(&mut solve),
        median(&mut aba),
        af / sf,
        median(&mut ratio)
    );
}

fn main() {
    let rounds = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(301);
    run(
        "panda",
        panda::Panda,
        panda::Panda::forward_dynamics_articulated,
        rounds,
    );
    run(
        "ur5",
        ur5::Ur5,
        ur5::Ur5::forward_dynamics_articulated,
        rounds,
    );
    run(
        "puma560",
        puma560::Puma560,
        puma560::Puma560::forward_dynamics_articulated,
        rounds,
    );
    run(
        "gripper_arm",
        gripper_arm::GripperArm,
        gripper_arm::GripperArm::forward_dynamics_articulated,
        rounds,
    );
}
