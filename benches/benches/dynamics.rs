//! Generated dynamics against our own numeric reference (RNEA/CRBA over the parsed tree)
//! for every bundled tree robot, and against the graph interpreter for the Lagrangian ones.
//!
//! Run: `cargo bench -p eldyn-benches --bench dynamics`; results in benches/README.md.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use eldyn_benches::{description, state};
use eldyn_codegen::expr::Evaluator;
use eldyn_codegen::reference;
use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::{forward_dynamics, LinearModel, Model};
use eldyn_tests::articulated::{gripper_arm, panda, puma560, ur5, ForwardDynamics};

fn generated<M: Model<N>, const N: usize>(c: &mut Criterion, group: &str, model: M) {
    let (q, qd, qdd) = state(N);
    let q = SVector::<f64, N>::from_column_slice(&q);
    let qd = SVector::<f64, N>::from_column_slice(&qd);
    let qdd = SVector::<f64, N>::from_column_slice(&qdd);
    let mut g = c.benchmark_group(group);
    g.bench_function("generated/M", |b| {
        b.iter(|| model.mass_matrix(black_box(&q)))
    });
    g.bench_function("generated/C", |b| {
        b.iter(|| model.coriolis(black_box(&q), black_box(&qd)))
    });
    g.bench_function("generated/g", |b| b.iter(|| model.gravity(black_box(&q))));
    g.bench_function("generated/tau", |b| {
        b.iter(|| {
            model.tau(
                black_box(&q),
                black_box(&qd),
                black_box(&qd),
                black_box(&qdd),
            )
        })
    });
    g.bench_function("generated/id", |b| {
        b.iter(|| model.inverse_dynamics(black_box(&q), black_box(&qd), black_box(&qdd)))
    });
    let tau = model.inverse_dynamics(&q, &qd, &qdd);
    g.bench_function("generated/fd", |b| {
        b.iter(|| forward_dynamics(&model, black_box(&q), black_box(&qd), black_box(&tau)))
    });
    g.finish();
}

/// Forward dynamics by the generated articulated-body pass, beside `generated/fd` (M(q),
/// the bias and the straight-line LᵀDL solve) of the same group.
fn generated_articulated<M: Model<N>, const N: usize>(
    c: &mut Criterion,
    group: &str,
    model: M,
    articulated: ForwardDynamics<M, N>,
) {
    let (q, qd, qdd) = state(N);
    let q = SVector::<f64, N>::from_column_slice(&q);
    let qd = SVector::<f64, N>::from_column_slice(&qd);
    let qdd = SVector::<f64, N>::from_column_slice(&qdd);
    let tau = model.inverse_dynamics(&q, &qd, &qdd);
    let mut g = c.benchmark_group(group);
    g.bench_function("generated/fd_articulated", |b| {
        b.iter(|| articulated(&model, black_box(&q), black_box(&qd), black_box(&tau)))
    });
    g.finish();
}

/// The generated regressor Y(q, q̇, q̈) beside the fused τ of the same run, so that their
/// ratio is measured in one process.
fn generated_regressor<M: LinearModel<N, P>, const N: usize, const P: usize>(
    c: &mut Criterion,
    group: &str,
    model: M,
) {
    let (q, qd, qdd) = state(N);
    let q = SVector::<f64, N>::from_column_slice(&q);
    let qd = SVector::<f64, N>::from_column_slice(&qd);
    let qdd = SVector::<f64, N>::from_column_slice(&qdd);
    let theta = model.theta();
    let mut g = c.benchmark_group(group);
    g.bench_function("generated/Y", |b| {
        b.iter(|| model.regressor(black_box(&q), black_box(&qd), black_box(&qdd)))
    });
    g.bench_function("generated/Phi", |b| {
        b.iter(|| {
            model.phi(
                black_box(&q),
                black_box(&qdd),
                black_box(&qd),
                black_box(&qd),
            )
        })
    });
    g.bench_function("generated/tau_theta", |b| {
        b.iter(|| {
            model.tau_theta(
                black_box(&q),
                black_box(&qd),
                black_box(&qd),
                black_box(&qdd),
                black_box(&theta),
            )
        })
    });
    g.finish();
}

/// The numeric regressor: the reference RNEA once per standard parameter.
fn reference_regressor(c: &mut Criterion, group: &str, file: &str) {
    let tree = eldyn_codegen::tree::load_description(description(file)).expect("bundled");
    let (q, qd, qdd) = state(tree.dof());
    let mut g = c.benchmark_group(group);
    g.bench_function("reference/Y", |b| {
        b.iter(|| reference::regressor(&tree, black_box(&q), black_box(&qd), black_box(&qdd)))
    });
    g.finish();
}

fn tree_reference(c: &mut Criterion, group: &str, file: &str) {
    let tree = eldyn_codegen::tree::load_description(description(file)).expect("bundled");
    let (q, qd, qdd) = state(tree.dof());
    let mut g = c.benchmark_group(group);
    g.bench_function("reference/M", |b| {
        b.iter(|| reference::crba(&tree, black_box(&q)))
    });
    g.bench_function("reference/Cqd", |b| {
        b.iter(|| reference::coriolis_vector(&tree, black_box(&q), black_box(&qd)))
    });
    g.bench_function("reference/g", |b| {
        b.iter(|| reference::gravity_vector(&tree, black_box(&q)))
    });
    g.bench_function("reference/tau", |b| {
        b.iter(|| reference::rnea(&tree, black_box(&q), black_box(&qd), black_box(&qdd)))
    });
    // Forward dynamics: CRBA, the RNEA bias and nalgebra's dynamic Cholesky.
    let tau = reference::rnea(&tree, &q, &qd, &qdd).expect("bundled");
    let zero = vec![0.0; q.len()];
    g.bench_function("reference/fd", |b| {
        b.iter(|| {
            let m = reference::crba(&tree, black_box(&q)).expect("bundled");
            let bias =
                reference::rnea(&tree, black_box(&q), black_box(&qd), &zero).expect("bundled");
            let rhs = eldyn_runtime::nalgebra::DVector::from_iterator(
                q.len(),
                tau.iter().zip(&bias).map(|(t, b)| t - b),
            );
            m.cholesky().map(|c| c.solve(&rhs))
        })
    });
    g.finish();
}

fn interpreter(c: &mut Criterion, group: &str, file: &str) {
    let mut model = eldyn_codegen::load(&description(file), file).expect("bundled");
    let d = model.dynamics();
    let n = model.dof();
    let (q, qd, _) = state(n);
    let vars = model.assignment(&q, &qd);
    let mut g = c.benchmark_group(group);
    for (name, outs) in [
        ("interpreter/M", &model.mass),
        ("interpreter/C", &d.coriolis),
        ("interpreter/g", &d.gravity),
    ] {
        let mut ev = Evaluator::new(&model.graph, outs);
        g.bench_function(name, |b| b.iter(|| ev.eval(&model.graph, black_box(&vars))));
    }
    g.finish();
}

fn trees(c: &mut Criterion) {
    generated(c, "panda", eldyn_robots::panda::Panda);
    generated_articulated(
        c,
        "panda",
        panda::Panda,
        panda::Panda::forward_dynamics_articulated,
    );
    generated_regressor(c, "panda", eldyn_robots::panda::Panda);
    tree_reference(c, "panda", "panda.urdf");
    reference_regressor(c, "panda", "panda.urdf");
    generated(c, "ur5", eldyn_robots::ur5::Ur5);
    generated_articulated(c, "ur5", ur5::Ur5, ur5::Ur5::forward_dynamics_articulated);
    generated_regressor(c, "ur5", eldyn_robots::ur5::Ur5);
    tree_reference(c, "ur5", "ur5.urdf");
    reference_regressor(c, "ur5", "ur5.urdf");
    generated(c, "puma560", eldyn_robots::puma560::Puma560);
    generated_articulated(
        c,
        "puma560",
        puma560::Puma560,
        puma560::Puma560::forward_dynamics_articulated,
    );
    tree_reference(c, "puma560", "puma560.dh.toml");
    generated(c, "gripper_arm", eldyn_robots::gripper_arm::GripperArm);
    generated_articulated(
        c,
        "gripper_arm",
        gripper_arm::GripperArm,
        gripper_arm::GripperArm::forward_dynamics_articulated,
    );
    tree_reference(c, "gripper_arm", "gripper_arm.urdf");
}

fn lagrangian(c: &mut Criterion) {
    generated(c, "pelican", eldyn_robots::pelican::Pelican);
    generated_regressor(c, "pelican", eldyn_robots::pelican::Pelican);
    interpreter(c, "pelican", "pelican.toml");
    generated(c, "boom_crane", eldyn_robots::boom_crane::BoomCrane);
    interpreter(c, "boom_crane", "boom_crane.toml");
}

criterion_group!(benches, trees, lagrangian);
criterion_main!(benches);
