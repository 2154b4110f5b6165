//! Runs the arm in closed loop under PD control with gravity compensation on its generated
//! model, then prints M(q) at a fixed state in the format of `eldyn eval`.

use arm_controller::{arm, Arm, ArmController, N};
use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::trajectory::Constant;
use eldyn_runtime::{simulate_closed_loop, Model, SimConfig, State};

/// The state at which M(q) is printed (compare with
/// `eldyn eval examples/arm-controller/arm.urdf --q 0.3,-0.5,0.8 --qd 0,0,0`).
const Q: [f64; N] = [0.3, -0.5, 0.8];

fn main() -> std::process::ExitCode {
    let goal = SVector::from([0.5, 0.4, -0.6]);
    let mut controller = match ArmController::new([40.0, 60.0, 30.0], [8.0, 10.0, 5.0]) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    let config = SimConfig::new(1e-3, 5000);
    let start = State::at_rest(SVector::zeros());
    let end = simulate_closed_loop(
        &Arm,
        controller.law(),
        &Constant(goal),
        &start,
        &config,
        &mut |_| {},
    );
    let end = match end {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: simulation failed: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    let error = goal - end.q;
    println!(
        "PD + gravity compensation, 5 s: final q̃ = [{:.3e}, {:.3e}, {:.3e}]",
        error[0], error[1], error[2]
    );
    // One step of the firmware-style interface at the final state.
    match controller.step(5.0, end.q.into(), end.qd.into(), goal.into()) {
        Ok(tau) => println!(
            "τ at t = 5 s = [{:.6}, {:.6}, {:.6}]",
            tau[0], tau[1], tau[2]
        ),
        Err(e) => {
            eprintln!("error: {e}");
            return std::process::ExitCode::from(2);
        }
    }
    println!(
        "robot: {}  coordinates: [{}]",
        <Arm as Model<N>>::NAME,
        arm::NAMES.join(", ")
    );
    let m = Arm.mass_matrix(&SVector::from(Q));
    println!("M =");
    // Row by row: nalgebra stores M by columns.
    let entries: Vec<f64> = (0..N)
        .flat_map(|i| (0..N).map(move |j| m[(i, j)]))
        .collect();
    for row in numbers(&entries).chunks(N) {
        let cells: Vec<String> = row.iter().map(|c| format!("{c:>14}")).collect();
        println!("  [{}]", cells.join(" "));
    }
    std::process::ExitCode::SUCCESS
}

/// M as `eldyn eval` prints it: one format for the matrix, eight decimals when its
/// largest entry lies in [1e-3, 1e9) (or all are 0), six significant digits in scientific
/// notation otherwise.
fn numbers(v: &[f64]) -> Vec<String> {
    let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let fixed = scale == 0.0 || !scale.is_finite() || (1e-3..1e9).contains(&scale);
    v.iter()
        .map(|x| {
            if fixed {
                format!("{x:.8}")
            } else {
                format!("{x:.6e}")
            }
        })
        .collect()
}
