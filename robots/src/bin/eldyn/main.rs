//! `eldyn`: list the bundled robots, print generated code, evaluate dynamics.
//!
//! Errors go to standard error with exit code 2. Output goes through `out!` and
//! `outln!`: when the reader of standard output has gone (`eldyn generate … | head`), the
//! program ends quietly with exit code 141, as a program killed by SIGPIPE would, instead of
//! panicking.

/// `print!` to standard output through [`write_out`].
macro_rules! out {
    ($($t:tt)*) => {
        $crate::write_out(format_args!($($t)*))
    };
}

/// `println!` to standard output through [`write_out`].
macro_rules! outln {
    () => {
        $crate::write_out(format_args!("\n"))
    };
    ($($t:tt)*) => {
        $crate::write_out(format_args!("{}\n", format_args!($($t)*)))
    };
}

mod args;
mod bench;
mod bounds;
mod check;
mod eval;
mod excitation;
mod output_feedback_conditions;
mod regressor;
mod simulate;

use std::process::ExitCode;

/// Writes to standard output; a closed pipe ends the program with exit code 141, any other
/// write error with a message and exit code 2.
fn write_out(args: std::fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(141);
        }
        eprintln!("error: writing to standard output: {e}");
        std::process::exit(2);
    }
}

/// Numbers for text output, one format for a whole matrix or vector: eight decimals when
/// its largest entry lies in [1e-3, 1e9) (or all are 0), six significant digits in
/// scientific notation otherwise, so that a micro-robot's matrices do not print as zeros
/// nor a huge entry as a row of digits. `--json` prints every number exactly.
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

const USAGE: &str = "\
eldyn — joint-space dynamics of Euler–Lagrange systems

USAGE:
    eldyn list
    eldyn generate <description file> [--gravity x,y,z]
    eldyn eval <robot | description file> --q a,b,… --qd a,b,… [--qdd a,b,…] [--gravity x,y,z] [--json]
    eldyn simulate <robot> --controller <law> [--kp K] [--kv K] [--ki K] [--lambda λ]
                   [--a A] [--b B] [--qd a,b,… | --trajectory textbook|seed002] [--q0 a,b,…]
                   [--t-end 10] [--dt 1e-3] [--sample-period T] [--torque-limit L]
                   [--unknown a,b,…] [--gamma Γ] [--theta0 θ] [--eps0 ε] [--eps ε] [--sigma σ]
                   [--kf K] [--alpha a1,a2,a3] [--window FROM,TO]
                   [--noise-seed S] [--noise-hold H] [--no-noise] [--no-disturbance]
                   [--every K] [--csv out.csv] [--plot out.svg] [--json]
    eldyn check <robot> --controller <law> [--kp K] [--kv K] [--ki K] [--a A] [--b B]
                [--q0 a,b,…] [--gamma γ --qd-max X --qdd-max Y]
                [--param name=lo:hi,… --eps0 ε₀ --eps1 ε₁] [--json]
    eldyn bench <robot> [--json]
    eldyn excitation <robot> [--trajectory textbook|seed002 | --qd a,b,…] [--t-end 10]
                     [--dt 1e-3] [--json]
    eldyn regressor <robot | description file> [--unknown a,b,…] [--q …] [--qd …] [--qdd …]
                    [--gravity x,y,z] [--json]
    eldyn bounds <robot | description file> [--method textbook|tight|both]
                 [--domain full|limits] [--qd-max X] [--qdd-max Y] [--max-boxes N]
                 [--param name=lo:hi,…] [--json] [--write]

COMMANDS:
    list        the bundled robots (robots/descriptions) with their coordinates
    generate    print the Rust module generated for a description file
    eval        M(q), C(q,q̇), g(q) and τ = M q̈ + C q̇ + g + f(q̇) at one state
                (generated code for a bundled robot, the interpreter for a file;
                q̈ = 0 when --qdd is not given)
    simulate    closed-loop RK4 simulation of a bundled robot under a controller; prints
                final q̃ = q_d − q, max |q̃| and max |τ| (--json: one object with
                final_error, max_error, max_torque); --csv logs t, q.*, qdot.*, e.*, tau.*;
                --plot draws q̃ and τ as SVG. Laws: p-velocity, pd, pd-gravity,
                pd-desired-gravity, pid, pid-modified, computed-torque,
                computed-torque-plus (--lambda), slotine-li, pd-plus, feedforward,
                pd-feedforward, pd-filtered-gravity, pd-filtered-desired-gravity (P\"D\",
                no velocity measured; filter --a, --b), adaptive-gravity (--eps0) and
                adaptive-slotine-li (Part IV: --gamma, --theta0; the summary adds θ̂),
                adaptive-output-feedback ((28)-(31) of Moreno-Valenzuela et al.: --kp,
                --kv, --a, --b (A, B of the filter), --sigma, --eps, --gamma, --theta0)
                and zdqk ((58)-(61): --kp (K_α4), --kf, --alpha, --gamma, --theta0),
                both from positions only, with the paper's gains on citedi;
                arc (Roy & Baldi's adaptive-robust law, boom_crane only, their §5
                set-up and disturbance d_s = (0.1 sin(0.01t) + d_n)[1 1 1]ᵀ: d_n seeded
                by --noise-seed (0) and held over --noise-hold (1e-3 s); --no-noise
                keeps the sine, --no-disturbance removes d_s; adds θ̂, γ, ρ and the
                paper's condition verdicts).
                --window FROM,TO adds the max, min and RMS of q̃ over that window.
                Gains: one number (times I) or
                one per coordinate; defaults are the textbook's on the Pelican, else
                kp = 100·M_ii(q0), kv = 20·M_ii, ki = 10·M_ii (computed torque: kp 100,
                kv 20), λ 60, a = b = 50. Reference: the §5.4 trajectory
                on the Pelican, else the middle of the limits (0 without limits);
                q(0) = 0 (or the middle of limits excluding 0), q̇(0) = 0. Unactuated
                coordinates get zero torque. The law's tuning verdict (as eldyn check
                gives it) is printed as one line on standard error before the run.
    check       every tuning condition the runtime knows for the law (PD §6.2, PD +
                g(q_d) §8, PID §9.4, PD + feedforward (12.9)–(12.13), P\"D\" Ch. 13) on the
                gains (parsed as by simulate) and the robot's certified bound constants:
                the inequality, both sides with the certified tight constants and with
                the textbook's Table 4.1 ones, and the verdict; exit 0 either way.
                pd-feedforward: γ (--gamma, default 2) and the trajectory norms
                (--qd-max, --qdd-max; Ex. 12.5's 2.33, 9.52 on the Pelican, else 0)
    excitation  eigenvalues and rank of ∫Y_dᵀY_d dt along a reference (Simpson, step
                --dt, over [0, --t-end]) and the parameter combinations it cannot
                identify (null space in reduced row-echelon form); reference as simulate
                chooses it unless --trajectory or --qd is given
    bench       median time per call of the generated M, C, g, τ of a bundled robot and
                of the numeric reference (RNEA/CRBA for trees, the interpreter otherwise)
    regressor   the base parameters θ (name, formula, value) of the linear
                parameterization and Y(q, q̇, q̈) at one state (0 where not given), with
                τ = Yθ + κ_Y; --unknown chooses the unknown parameters (hand-written
                models) or links (URDF/DH trees) and uses the interpreter
    bounds      certified bound constants of Properties 4.1–4.4 (textbook Table 4.1 and
                tight), each beside its best sampled value; interval branch-and-bound
                limited by --max-boxes per constant (default 20000; 1500 above 3
                coordinates), not by time; --write stores them beside the description
                as <stem>.bounds.toml, which the build emits as Model::BOUNDS while the
                description's hash matches
";

/// An error for the user: printed to stderr, exit code 2.
pub struct CliError(pub String);

impl<T: std::fmt::Display> From<T> for CliError {
    fn from(e: T) -> CliError {
        CliError(e.to_string())
    }
}

fn run(argv: Vec<String>) -> Result<(), CliError> {
    let mut it = argv.into_iter();
    let Some(cmd) = it.next() else {
        out!("{USAGE}");
        return Ok(());
    };
    let rest: Vec<String> = it.collect();
    // `eldyn <command> --help` shows the usage of every command.
    if rest.iter().any(|a| a == "--help" || a == "-h") {
        out!("{USAGE}");
        return Ok(());
    }
    match cmd.as_str() {
        "-h" | "--help" | "help" => {
            out!("{USAGE}");
            Ok(())
        }
        "-V" | "--version" => {
            outln!("eldyn {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        "list" => eval::list(&args::Args::parse(&rest, &[], &["json"])?),
        "generate" => eval::generate(&args::Args::parse(&rest, &["gravity"], &[])?),
        "bounds" => bounds::bounds(&args::Args::parse(
            &rest,
            bounds::OPTIONS,
            &["json", "write"],
        )?),
        "check" => check::check(&args::Args::parse(&rest, check::OPTIONS, check::FLAGS)?),
        "regressor" => {
            regressor::regressor(&args::Args::parse(&rest, regressor::OPTIONS, &["json"])?)
        }
        "excitation" => {
            excitation::excitation(&args::Args::parse(&rest, excitation::OPTIONS, &["json"])?)
        }
        "bench" => bench::bench(&args::Args::parse(&rest, &[], &["json"])?),
        "simulate" => simulate::simulate(&args::Args::parse(
            &rest,
            simulate::OPTIONS,
            simulate::FLAGS,
        )?),
        "eval" => eval::eval(&args::Args::parse(
            &rest,
            &["q", "qd", "qdd", "gravity"],
            &["json"],
        )?),
        other => Err(CliError(format!("unknown command `{other}`\n\n{USAGE}"))),
    }
}

fn main() -> ExitCode {
    match run(std::env::args().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}
