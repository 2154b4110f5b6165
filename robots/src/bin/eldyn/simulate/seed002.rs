//! `eldyn simulate … --controller adaptive-output-feedback | zdqk`: the position-only
//! adaptive laws of Moreno-Valenzuela et al., (28)–(31), and of Zergeroglu et al. as they
//! write it, (58)–(61), with their CITEDI gains as the defaults on `citedi`.
//!
//! Defaults (cited in `eldyn_runtime::control::output_feedback`):
//! - adaptive-output-feedback: K_p = diag{7, 10} (= K_α4 (66)), K_v = diag{0.4, 0.4},
//!   σ = 1, A = B = (1/ε₁)I = 100 I (44) with ε₁ = 0.01, ε = 0.5 (Section 4.2; `--eps`);
//! - zdqk: K_f = diag{2, 2} (62), α₁ = α₂ = α₃ = 1 (63)–(65), K_α4 = diag{7, 10} (66)
//!   (`--kp`);
//! - both: Γ_a of (67) (`--gamma`), θ̂(0) = 0 (`--theta0`).
//!
//! On other models K_p and K_v default to the generic gains of `eldyn simulate`, Γ_a to I,
//! and the other constants to the values above. The filter states start consistent with
//! q̃(0) (ϑ̃(0) = 0, y(0) = 0) and θ̂(0) = θ̂₀; the runs measure position only.

use super::{
    expand, per_coordinate, positive, prepare, run_logging, Common, Desired, Law, Summary,
};
use crate::args::{parse_vector, Args};
use crate::CliError;
use eldyn_runtime::control::output_feedback::{citedi_gamma, CITEDI_EPS, CITEDI_EPS1};
use eldyn_runtime::control::{
    AdaptiveOutputFeedback, ControlError, FilterState, Measured, OutputFeedbackGains, Zdqk,
    ZdqkGains,
};
use eldyn_runtime::nalgebra::{SMatrix, SVector};
use eldyn_runtime::simulate::Sample;
use eldyn_runtime::trajectory::Jerk;
use eldyn_runtime::LinearModel;
use std::cell::Cell;

impl<const N: usize> Jerk<N> for Desired<N> {
    fn jerk(&self, t: f64) -> SVector<f64, N> {
        match self {
            Desired::Constant(c) => c.jerk(t),
            Desired::Textbook(s) => Jerk::jerk(s, t),
        }
    }
}

/// Whether the model is the CITEDI arm of Moreno-Valenzuela et al. with θ1…θ8 unknown.
fn is_citedi<M: LinearModel<N, P>, const N: usize, const P: usize>() -> bool {
    M::NAME == "citedi" && N == 2 && P == 8
}

/// A diagonal option (one value, or one per coordinate), or `default`'s diagonal.
fn diagonal<const N: usize>(
    args: &Args,
    name: &str,
    default: SVector<f64, N>,
) -> Result<SVector<f64, N>, CliError> {
    per_coordinate::<N>(args, name, default.as_slice())
}

/// Γ_a: `--gamma` (one weight or one per parameter), else (67) on `citedi` and I elsewhere.
fn gamma<M: LinearModel<N, P>, const N: usize, const P: usize>(
    args: &Args,
) -> Result<SMatrix<f64, P, P>, CliError> {
    let d: SVector<f64, P> = match args.option("gamma") {
        Some(text) => {
            let v = parse_vector(text).map_err(|e| CliError(format!("--gamma: {e}")))?;
            expand::<P>("gamma", &v)?
        }
        None if is_citedi::<M, N, P>() => {
            let g = citedi_gamma();
            SVector::from_fn(|i, _| g[(i, i)])
        }
        None => SVector::repeat(1.0),
    };
    if !d.iter().all(|x| x.is_finite() && *x > 0.0) {
        return Err(CliError("--gamma: every weight must be positive".into()));
    }
    Ok(SMatrix::from_diagonal(&d))
}

/// Runs `adaptive-output-feedback` or `zdqk` on `model`.
pub(super) fn simulate_output_feedback<
    M: LinearModel<N, P> + Copy,
    const N: usize,
    const P: usize,
>(
    model: M,
    args: &Args,
    c: &Common,
) -> Result<Summary, CliError> {
    let (setup, all, q0) = prepare(&model, args, c)?;
    let citedi = is_citedi::<M, N, P>();
    // u is a servo-amplifier voltage on the CITEDI arm (3).
    let setup = if citedi {
        super::Setup {
            units: ("rad", "V"),
            ..setup
        }
    } else {
        setup
    };
    let theta0 = match args.option("theta0") {
        Some(text) => {
            let v = parse_vector(text).map_err(|e| CliError(format!("--theta0: {e}")))?;
            expand::<P>("theta0", &v)?
        }
        None => SVector::zeros(),
    };
    let gamma = gamma::<M, N, P>(args)?;
    let pair = |a: f64, b: f64| SVector::<f64, N>::from_fn(|i, _| if i == 0 { a } else { b });
    // K_p = K_α4 = diag{7, 10} (66) on the CITEDI arm.
    let kp_default = if citedi {
        pair(7.0, 10.0)
    } else {
        all.kp.diagonal()
    };
    let kp = diagonal::<N>(args, "kp", kp_default)?;
    let trajectory = match &setup.trajectory {
        Desired::Constant(k) => Desired::Constant(*k),
        Desired::Textbook(s) => Desired::Textbook(*s),
    };
    let name = c.law_name;
    let bad = |e: ControlError| CliError(format!("controller `{name}`: {e}"));
    let names: Vec<String> = M::PARAMETERS
        .iter()
        .map(|p| format!("theta_hat.{}", p.name))
        .collect();
    let last = Cell::new(SVector::<f64, P>::repeat(f64::NAN));
    let summary = if c.law == Law::AdaptiveOutputFeedback {
        let kv_default = if citedi {
            SVector::repeat(0.4)
        } else {
            all.kv.diagonal()
        };
        let kv = diagonal::<N>(args, "kv", kv_default)?;
        // A = B = (1/ε₁)I (44).
        let a = diagonal::<N>(args, "a", SVector::repeat(1.0 / CITEDI_EPS1))?;
        let b = diagonal::<N>(args, "b", SVector::repeat(1.0 / CITEDI_EPS1))?;
        let gains = OutputFeedbackGains {
            kp: SMatrix::from_diagonal(&kp),
            kv: SMatrix::from_diagonal(&kv),
            sigma: positive(args, "sigma", 1.0)?,
            a: SMatrix::from_diagonal(&a),
            b: SMatrix::from_diagonal(&b),
            gamma,
            eps: positive(args, "eps", CITEDI_EPS)?,
        };
        let mut law = AdaptiveOutputFeedback::new(model, trajectory, gains, theta0)
            .and_then(|l| l.start_at(0.0, &q0))
            .map_err(bad)?;
        let reader = law;
        let theta = |x: &Sample<'_, N, FilterState<N, P>>, out: &mut Vec<f64>| {
            let m = Measured::position_only(x.state.q);
            if let Ok(th) = reader.theta_hat(x.controller_state, x.t, &m, x.reference) {
                out.extend(th.iter());
                last.set(th);
            }
        };
        run_logging(model, &mut law, &setup, &names, &theta)?
    } else {
        let alpha = match args.option("alpha") {
            Some(text) => {
                let v = parse_vector(text).map_err(|e| CliError(format!("--alpha: {e}")))?;
                match v[..] {
                    [a] => [a; 3],
                    [a1, a2, a3] => [a1, a2, a3],
                    _ => {
                        return Err(CliError(format!(
                            "--alpha: expected α1,α2,α3 (or one value for all), got {} values",
                            v.len()
                        )))
                    }
                }
            }
            // (63)–(65)
            None => [1.0; 3],
        };
        let gains = ZdqkGains {
            // (62)
            kf: diagonal::<N>(args, "kf", SVector::repeat(2.0))?,
            alpha,
            ka4: kp,
            gamma,
        };
        let mut law = Zdqk::new(model, trajectory, gains, theta0)
            .and_then(|l| l.start_at(0.0, &q0))
            .map_err(bad)?;
        let reader = law;
        let theta = |x: &Sample<'_, N, FilterState<N, P>>, out: &mut Vec<f64>| {
            let m = Measured::position_only(x.state.q);
            if let Ok(th) = reader.theta_hat(x.controller_state, x.t, &m, x.reference) {
                out.extend(th.iter());
                last.set(th);
            }
        };
        run_logging(model, &mut law, &setup, &names, &theta)?
    };
    Ok(Summary {
        theta_hat: Some(last.get().iter().copied().collect()),
        ..summary
    })
}
