//! `eldyn simulate boom_crane --controller arc`: the adaptive-robust controller of Roy &
//! Baldi (`eldyn_runtime::control::arc`) with the set-up of their §5, under the
//! disturbance d_s = (0.1 sin(0.01t) + d_n)[1 1 1]ᵀ of (42), through the simulator's
//! disturbance input (`eldyn_runtime::simulate_disturbed`).
//!
//! Defaults, each from §5: q_d = (arccos(a_L/P_L), √(P_L² − a_L²) − b_L, 0) with
//! a_L = 0.4, b_L = 0.2, P_L = 0.8 (exact, not the rounded 1.05 rad and 0.5 m);
//! q(0) = (0.2, 0.1, 0.1), q̇(0) = 0; the gains of `boom_crane::gains`; b̂ from the nominal
//! m̂_p = 0.45 kg, Ĵ = 6 kg m² while the plant runs on the description's m_p = 0.5 kg,
//! J = 6.5 kg m²; d_n of variance 0.002 drawn from `--noise-seed` (0) and held over
//! `--noise-hold` (1 ms, an interval the paper does not state). The integration step is
//! the generic default, 1e-3 s: the maxima of |q̃| on [20, 40] s at 1e-3, 2e-4, 1e-4 and
//! 5e-5 s agree to five significant digits, because ‖r‖ stays above ε = 1 along the run
//! (min 3.13 without disturbance), so the law never reaches the corner of the saturation
//! in (8) and is smooth along the trajectory.

use super::record::Recorder;
use super::{exact, plot, positive, Common, Desired};
use crate::args::Args;
use crate::CliError;
use eldyn_robots::boom_crane::BoomCrane;
use eldyn_runtime::control::arc::conditions::{check, lyapunov_companion, AlongRun, Verdict};
use eldyn_runtime::control::arc::{boom_crane as setup, Arc, ArcState};
use eldyn_runtime::control::Measured;
use eldyn_runtime::nalgebra::{SVector, Vector3};
use eldyn_runtime::noise::DEFAULT_HOLD;
use eldyn_runtime::simulate::{Disturbance, NoDisturbance, SineAndNoise};
use eldyn_runtime::trajectory::Constant;
use eldyn_runtime::{
    simulate_disturbed, Controller, CoordinateKind, LinearModel, Model, Parametric, Sampling,
    SimConfig, State,
};
use serde_json::{json, Value};

/// Options only `arc` reads.
pub(super) const OPTIONS: [&str; 2] = ["noise-seed", "noise-hold"];

/// Flags only `arc` reads.
pub(super) const FLAGS: [&str; 2] = ["no-noise", "no-disturbance"];

/// What the §5 disturbance is made of in this run.
#[derive(Clone, Copy, Debug)]
enum Noise {
    /// `--no-disturbance`: d_s = 0.
    None,
    /// `--no-noise`: d_s = 0.1 sin(0.01t)[1 1 1]ᵀ.
    SineOnly,
    /// The full d_s with d_n from this seed, held over this interval.
    Full { seed: u64, hold: f64 },
}

/// Refuses the noise options for any law but `arc`.
pub(super) fn refuse_options(args: &Args, law_name: &str) -> Result<(), CliError> {
    for o in OPTIONS {
        if args.option(o).is_some() {
            return Err(CliError(format!(
                "--{o} is read only by --controller arc (the disturbance of Roy & Baldi §5), not by `{law_name}`"
            )));
        }
    }
    for f in FLAGS {
        if args.flag(f) {
            return Err(CliError(format!(
                "--{f} is read only by --controller arc (the disturbance of Roy & Baldi §5), not by `{law_name}`"
            )));
        }
    }
    Ok(())
}

fn parse_noise(args: &Args) -> Result<Noise, CliError> {
    let off = if args.flag("no-disturbance") {
        Some("no-disturbance")
    } else if args.flag("no-noise") {
        Some("no-noise")
    } else {
        None
    };
    if let Some(flag) = off {
        if args.flag("no-noise") && args.flag("no-disturbance") {
            return Err(CliError(
                "give --no-noise or --no-disturbance, not both".into(),
            ));
        }
        for o in OPTIONS {
            if args.option(o).is_some() {
                return Err(CliError(format!("--{o} has no effect with --{flag}")));
            }
        }
        return Ok(if flag == "no-noise" {
            Noise::SineOnly
        } else {
            Noise::None
        });
    }
    let seed = match args.option("noise-seed") {
        None => 0,
        Some(text) => text.trim().parse::<u64>().map_err(|_| {
            CliError(format!(
                "--noise-seed: expected a whole number in [0, 2^64), got `{text}`"
            ))
        })?,
    };
    let hold = positive(args, "noise-hold", DEFAULT_HOLD)?;
    Ok(Noise::Full { seed, hold })
}

/// The final adaptive state, the ranges over the run and the condition verdicts, for the
/// summary.
pub(super) struct ArcReport {
    final_state: ArcState,
    state_min: [f64; 4],
    state_max: [f64; 4],
    rho: (f64, f64),
    verdicts: [Verdict; 9],
    noise: Noise,
    max_disturbance: f64,
}

impl ArcReport {
    /// Adds the ARC's fields to the JSON summary.
    pub(super) fn add_json(&self, out: &mut Value) {
        let s = &self.final_state;
        out["adaptive"] = json!({
            "theta_hat": [s[0], s[1], s[2]],
            "gamma": s[3],
        });
        let range = |i: usize| json!([self.state_min[i], self.state_max[i]]);
        out["ranges"] = json!({
            "theta_hat": [range(0), range(1), range(2)],
            "gamma": range(3),
            "rho": [self.rho.0, self.rho.1],
        });
        out["disturbance"] = match self.noise {
            Noise::None => json!(null),
            Noise::SineOnly => json!({
                "amplitude": setup::DISTURBANCE_AMPLITUDE,
                "omega": setup::DISTURBANCE_OMEGA,
                "noise": null,
                "max_abs": self.max_disturbance,
            }),
            Noise::Full { seed, hold } => json!({
                "amplitude": setup::DISTURBANCE_AMPLITUDE,
                "omega": setup::DISTURBANCE_OMEGA,
                "noise": {"seed": seed, "variance": setup::NOISE_VARIANCE, "hold": hold},
                "max_abs": self.max_disturbance,
            }),
        };
        out["conditions"] = Value::Array(
            self.verdicts
                .iter()
                .map(|v| {
                    json!({"name": v.name, "inequality": v.inequality, "lhs": v.lhs, "rhs": v.rhs, "holds": v.holds})
                })
                .collect(),
        );
    }

    /// The text appended to the summary line.
    pub(super) fn text(&self) -> String {
        let s = &self.final_state;
        let short = super::short;
        let range = |i: usize| {
            format!(
                "[{}, {}]",
                short(self.state_min[i]),
                short(self.state_max[i])
            )
        };
        format!(
            "; θ̂ = [{}, {}, {}], γ = {}; θ̂ ranges {} {} {}, γ range {}, ρ range [{}, {}]",
            short(s[0]),
            short(s[1]),
            short(s[2]),
            short(s[3]),
            range(0),
            range(1),
            range(2),
            range(3),
            short(self.rho.0),
            short(self.rho.1)
        )
    }
}

/// One verdict as a line of standard error.
fn verdict_line(v: &Verdict) -> String {
    format!(
        "[{}] {}: {} — {} vs {}",
        if v.holds { "holds" } else { "FAILS" },
        v.name,
        v.inequality,
        super::short(v.lhs),
        super::short(v.rhs)
    )
}

/// θ at (m_p, J), in the order of the crane's base parameters.
fn theta(m_p: f64, j: f64) -> Result<SVector<f64, 2>, CliError> {
    let params = <BoomCrane as LinearModel<3, 2>>::PARAMETERS;
    let mut theta = SVector::<f64, 2>::zeros();
    for (i, p) in params.iter().enumerate() {
        theta[i] = match p.formula {
            "m_p" => m_p,
            "J" => j,
            other => {
                return Err(CliError(format!(
                    "the boom crane's base parameter `{other}` is not m_p or J: the nominal model of §5 cannot be built"
                )))
            }
        };
    }
    Ok(theta)
}

/// Runs the ARC; the summary of the common machinery plus the [`ArcReport`].
pub(super) fn simulate(args: &Args, c: &Common) -> Result<super::Summary, CliError> {
    if c.module != "boom_crane" {
        return Err(CliError(format!(
            "`arc` has the set-up of Roy & Baldi §5 for the boom crane only (got `{}`)",
            c.module
        )));
    }
    let noise = parse_noise(args)?;
    let plant = BoomCrane;
    let nominal = Parametric::new(BoomCrane, theta(setup::NOMINAL_M_P, setup::NOMINAL_J)?);
    let mut arc = Arc::boom_crane_defaults(nominal)
        .map_err(|e| CliError(format!("controller `arc`: {e}")))?;
    let probe = arc;
    let qd = exact::<3>(args, "qd")?
        .unwrap_or_else(|| setup::set_point(setup::P_L, setup::A_L, setup::B_L));
    let q0 = exact::<3>(args, "q0")?.unwrap_or_else(setup::q0);
    if args.option("torque-limit").is_some() {
        return Err(CliError(
            "--torque-limit is not read by `arc` (the law of Roy & Baldi is unsaturated)".into(),
        ));
    }
    // The swing is not actuated: a zero limit there, as for every other law.
    let limit = SVector::<f64, 3>::from_fn(|i, _| {
        if BoomCrane::COORDINATES[i].actuated {
            f64::MAX
        } else {
            0.0
        }
    });
    let config = SimConfig {
        t0: 0.0,
        h: c.dt,
        steps: c.steps,
        sampling: match c.zoh {
            None => Sampling::Continuous,
            Some(steps) => Sampling::ZeroOrderHold { steps },
        },
        torque_limit: Some(limit),
        measure_velocity: true,
    };
    let disturbance: Box<dyn Disturbance<3>> = match noise {
        Noise::None => Box::new(NoDisturbance),
        Noise::SineOnly => Box::new(sine_and_noise(None)?),
        Noise::Full { seed, hold } => Box::new(sine_and_noise(Some((seed, hold)))?),
    };
    let names: Vec<String> = BoomCrane::COORDINATES
        .iter()
        .map(|co| co.name.to_string())
        .collect();
    let mut extra_names: Vec<String> =
        ["theta_hat.0", "theta_hat.1", "theta_hat.2", "gamma", "rho"]
            .iter()
            .map(|s| s.to_string())
            .collect();
    extra_names.extend(names.iter().map(|n| format!("d_s.{n}")));

    let t_final = c.steps as f64 * c.dt;
    let (mut rec, mut window) = super::recorder(c, &names, &extra_names)?;
    let p = lyapunov_companion(
        (setup::h() * setup::gains().lambda * setup::gains().gamma_u)[(0, 0)],
        (setup::h() * setup::gains().lambda * setup::gains().upsilon_u)[(0, 0)],
        &setup::q_lyapunov(),
    );
    let mut along = AlongRun::new(&p);
    let mut along_error = None;
    let mut state_min = [f64::INFINITY; 4];
    let mut state_max = [f64::NEG_INFINITY; 4];
    let mut rho = (f64::INFINITY, f64::NEG_INFINITY);
    let mut max_disturbance = 0.0f64;
    let mut values: Vec<f64> = Vec::with_capacity(extra_names.len());
    let trajectory = Desired::Constant(Constant(qd));
    let result = simulate_disturbed(
        &plant,
        &mut arc,
        &trajectory,
        &State::at_rest(q0),
        &config,
        disturbance.as_ref(),
        &mut |x| {
            let e = x.reference.q - x.state.q;
            if let Some(w) = &mut window {
                w.add(x.t, e.as_slice());
            }
            let s = x.controller_state;
            for i in 0..4 {
                state_min[i] = state_min[i].min(s[i]);
                state_max[i] = state_max[i].max(s[i]);
            }
            let m = Measured::new(x.state.q, x.state.qd);
            // The run stops on the same error at this state, so ρ is always there.
            let r = probe
                .terms(s, x.t, &m, x.reference)
                .map_or(f64::NAN, |t| t.rho);
            rho = (rho.0.min(r), rho.1.max(r));
            max_disturbance = max_disturbance.max(x.disturbance.amax());
            if along_error.is_none() {
                if let Err(e) = along.observe(&probe, &plant, &x.state.q) {
                    along_error = Some((x.t, e));
                }
            }
            values.clear();
            values.extend(s.iter());
            values.push(r);
            values.extend(x.disturbance.iter());
            rec.record(
                x.t,
                x.state.q.as_slice(),
                x.state.qd.as_slice(),
                e.as_slice(),
                x.applied.as_slice(),
                &values,
            );
        },
    );
    super::finish(c, result, rec.finish())?;
    if let Some((t, e)) = along_error {
        return Err(CliError(format!(
            "the conditions of Roy & Baldi could not be evaluated at t = {t}: {e}"
        )));
    }
    let verdicts = check(&probe, &setup::h(), &setup::q_lyapunov(), setup::E1, &along);
    // Standard error, so that the summary on standard output stays one line (or JSON).
    eprintln!(
        "conditions of Roy & Baldi (H = [1 1], Q = I, E1 = 1; Assumptions 2-3 and ||PBg|| over the {} states of the run):",
        along.count
    );
    for v in &verdicts {
        eprintln!("  {}", verdict_line(v));
    }
    if let Some(path) = &c.plot {
        write_plot(path, c, &rec, &names, &qd, t_final)?;
    }
    Ok(super::Summary {
        final_error: rec.final_error.clone(),
        max_error: rec.max_error.clone(),
        max_torque: rec.max_torque.clone(),
        t_final,
        window,
        theta_hat: None,
        arc: Some(ArcReport {
            final_state: arc.state(),
            state_min,
            state_max,
            rho,
            verdicts,
            noise,
            max_disturbance,
        }),
    })
}

/// The §5 disturbance with `noise` = (seed, hold).
fn sine_and_noise(noise: Option<(u64, f64)>) -> Result<SineAndNoise<3>, CliError> {
    setup::disturbance(noise).ok_or_else(|| CliError("--noise-hold: must be positive".into()))
}

/// The figure of Roy & Baldi's Figs. 2–3: the states and |q̃| in degrees (revolute) and
/// metres (prismatic), θ̂ᵢ and γ, ρ, and τ of the actuated coordinates.
fn write_plot(
    path: &std::path::Path,
    c: &Common,
    rec: &Recorder,
    names: &[String],
    qd: &Vector3<f64>,
    t_final: f64,
) -> Result<(), CliError> {
    let coords = BoomCrane::COORDINATES;
    let deg = 180.0 / std::f64::consts::PI;
    let (errors, torques) = rec.plot_series();
    let extra = rec.extra_series();
    let scale = |i: usize| {
        if coords[i].kind == CoordinateKind::Revolute {
            deg
        } else {
            1.0
        }
    };
    let of_kind = |k: CoordinateKind| -> Vec<usize> {
        (0..coords.len()).filter(|&i| coords[i].kind == k).collect()
    };
    let revolute = of_kind(CoordinateKind::Revolute);
    let prismatic = of_kind(CoordinateKind::Prismatic);
    // q = q_d − q̃ for the constant set point, and q_d as a flat line.
    let states = |idx: &[usize]| -> (Vec<Vec<(f64, f64)>>, Vec<String>) {
        let mut lines = Vec::new();
        let mut labels = Vec::new();
        for &i in idx {
            let s = scale(i);
            lines.push(
                errors[i]
                    .iter()
                    .map(|&(t, e)| (t, (qd[i] - e) * s))
                    .collect(),
            );
            labels.push(names[i].clone());
        }
        for &i in idx {
            lines.push(vec![(0.0, qd[i] * scale(i)), (t_final, qd[i] * scale(i))]);
            labels.push(format!("{} desired", names[i]));
        }
        (lines, labels)
    };
    let abs_errors = |idx: &[usize]| -> (Vec<Vec<(f64, f64)>>, Vec<String>) {
        let lines = idx
            .iter()
            .map(|&i| {
                errors[i]
                    .iter()
                    .map(|&(t, e)| (t, e.abs() * scale(i)))
                    .collect()
            })
            .collect();
        (
            lines,
            idx.iter().map(|&i| format!("|e.{}|", names[i])).collect(),
        )
    };
    let (q_rev, q_rev_names) = states(&revolute);
    let (q_pri, q_pri_names) = states(&prismatic);
    let (e_rev, e_rev_names) = abs_errors(&revolute);
    let (e_pri, e_pri_names) = abs_errors(&prismatic);
    let gain_names: Vec<String> = ["θ̂₀", "θ̂₁", "θ̂₂", "γ"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rho_names = vec!["ρ".to_string()];
    let actuated: Vec<usize> = (0..coords.len()).filter(|&i| coords[i].actuated).collect();
    let tau: Vec<Vec<(f64, f64)>> = actuated.iter().map(|&i| torques[i].clone()).collect();
    let tau_names: Vec<String> = actuated
        .iter()
        .map(|&i| {
            let unit = if coords[i].kind == CoordinateKind::Revolute {
                "N m"
            } else {
                "N"
            };
            format!("tau.{} [{unit}]", names[i])
        })
        .collect();
    let list = |idx: &[usize]| {
        idx.iter()
            .map(|&i| names[i].as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let panels = vec![
        plot::Panel {
            title: format!("{} [deg]", list(&revolute)),
            series: &q_rev,
            names: &q_rev_names,
        },
        plot::Panel {
            title: format!("{} [m]", list(&prismatic)),
            series: &q_pri,
            names: &q_pri_names,
        },
        plot::Panel {
            title: "|q̃| [deg]".to_string(),
            series: &e_rev,
            names: &e_rev_names,
        },
        plot::Panel {
            title: "|q̃| [m]".to_string(),
            series: &e_pri,
            names: &e_pri_names,
        },
        plot::Panel {
            title: "adaptive gains θ̂ᵢ (21a) and γ (21b)".to_string(),
            series: &extra[0..4],
            names: &gain_names,
        },
        plot::Panel {
            title: "overall gain ρ (20)".to_string(),
            series: &extra[4..5],
            names: &rho_names,
        },
        plot::Panel {
            title: "control input τ (8)".to_string(),
            series: &tau,
            names: &tau_names,
        },
    ];
    plot::write_svg(
        path,
        &format!("{} — {} (Roy & Baldi §5)", c.module, c.law_name),
        t_final,
        &panels,
    )
    .map_err(|e| CliError(format!("cannot write {}: {e}", path.display())))
}
