//! The adaptive-robust controller (ARC) of Roy & Baldi, "Towards structure-independent
//! stabilization for uncertain underactuated Euler–Lagrange systems" (Automatica 113,
//! 2020, §3), for models with unactuated coordinates.
//!
//! Notation of the paper (its sign convention, opposite to the rest of this module):
//! e = q − q_d, ė = q̇ − q̇_d, split by [`Partition`] into the `A` actuated entries
//! (e_a, ė_a) and the `U` unactuated ones (e_u, ė_u), and
//!
//! - the sliding variable (6): r = Υ_a ė_a + Γ_a e_a + Υ_u ė_u + Γ_u e_u (A entries);
//! - S_r = Γ_a ė_a + Γ_u ė_u (7);
//! - ξ = [e_a; e_u; ė_a; ė_u] (after (11)) and x = [e_u; ė_u] (after (15)), of which only
//!   the Euclidean norms ‖ξ‖ = ‖[e; ė]‖ and ‖x‖ enter the law;
//! - the control (8): τ_a = b̂⁻¹(−Λr − S_r − Δτ), Δτ = ρ r/‖r‖ if ‖r‖ ≥ ε, ρ r/ε otherwise,
//!   with b̂ = (Υ_a − Υ_u M̂_uu⁻¹ M̂_auᵀ) M̂_s⁻¹ of (7) evaluated on the *nominal* mass
//!   matrix M̂(q) (the model the controller is built with; the plant may differ);
//! - the gain (20): ρ = (θ̂₀ + θ̂₁‖ξ‖ + θ̂₂‖ξ‖² + γ)/(1 − E);
//! - the adaptive laws (21a)–(21b), i = 0, 1, 2:
//!   θ̂̇ᵢ = ηᵢ(‖r‖ + ‖x‖)‖ξ‖ⁱ − ζᵢ θ̂ᵢ β ‖x‖ ‖ξ‖ⁱ,
//!   γ̇ = −γ{γ₀ + γ₁(‖ξ‖⁵ − ‖ξ‖⁴) + γ₂(‖x‖ + ‖ξ‖)} + γ₀(‖r‖ + ‖x‖) + γ₀ν.
//!
//! The unactuated coordinates receive exactly zero torque (the right-hand side [τᵀ 0ᵀ]ᵀ
//! of (1)).
//!
//! Choices where the paper leaves room:
//! - (21b) is implemented as printed, with γ₂(‖x‖ + ‖ξ‖); the proof's first line of (27)
//!   writes γ₂‖x‖ but its second line and (28) use (‖x‖ + ‖ξ‖) again.
//! - The reference's q̇_d enters ė (the paper regulates to a fixed point, q̇_d = 0); q̈_d is
//!   not used, as in (8).
//! - The lower-left block of M is taken as M_auᵀ (Property 2: M symmetric); see
//!   [`crate::underactuated`].
//! - H of (16) does not enter the law (only the analysis); [`boom_crane`] documents the
//!   1 × 2 row chosen for it.
//!
//! Errors: a singular M̂_uu, M̂_s or Υ_a − Υ_u M̂_uu⁻¹ M̂_auᵀ (that is, a singular b̂; for the
//! boom crane of §5 with its gains, at sin(q₁ − q₃) = −q₂/P_L) is reported as
//! [`ControlError::Dynamics`]`(`[`DynamicsError::Singular`]`)`; [`Arc::terms`] returns the
//! [`UnderactuatedError`] that names the block.
//!
//! **State**: [θ̂₀, θ̂₁, θ̂₂, γ]. In continuous mode the simulator integrates (21) with RK4
//! together with the plant. **Sampled form** ([`Controller::step`]): with the signals
//! ‖r‖, ‖x‖, ‖ξ‖ of the current sample held over the elapsed time Δt, each of (21a)–(21b)
//! is a scalar linear ODE ẏ = −a y + c with constant a, c, and it is advanced exactly:
//! y_k = y_{k−1} + (c − a y_{k−1}) φ(a, Δt), φ(a, Δt) = (1 − e^{−aΔt})/a (= Δt for a = 0).
//! This keeps θ̂ᵢ ≥ 0 and γ > 0 for any Δt when a ≥ 0, c ≥ 0, as in continuous time. The
//! torque is then computed from the new state.

use nalgebra::{SMatrix, SVector};

use super::{check_inputs, Clock, ControlError, ControlOutput, Controller, Measured, Reference};
use crate::error::{all_finite, DynamicsError};
use crate::math;
use crate::model::Model;
use crate::underactuated::{InputGain, Partition, UnderactuatedError};

pub mod conditions;

/// The adaptive state [θ̂₀, θ̂₁, θ̂₂, γ] of (20)–(21).
pub type ArcState = SVector<f64, 4>;

/// The design parameters of (6), (8), (9), (20) and (21), for `A` actuated and `U`
/// unactuated coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcGains<const A: usize, const U: usize> {
    /// Υ_a of (6), A × A, positive definite.
    pub upsilon_a: SMatrix<f64, A, A>,
    /// Υ_u of (6), A × U, full rank.
    pub upsilon_u: SMatrix<f64, A, U>,
    /// Γ_a of (6), A × A, positive definite.
    pub gamma_a: SMatrix<f64, A, A>,
    /// Γ_u of (6), A × U, full rank.
    pub gamma_u: SMatrix<f64, A, U>,
    /// Λ of (8), A × A, positive definite.
    pub lambda: SMatrix<f64, A, A>,
    /// ε > 0 of the saturation in (8).
    pub epsilon: f64,
    /// E of Assumption 3 (9), 0 ≤ E < 1.
    pub e: f64,
    /// η₀, η₁, η₂ > 0 of (21a).
    pub eta: [f64; 3],
    /// ζ₀, ζ₁, ζ₂ > 0 of (21a).
    pub zeta: [f64; 3],
    /// β > 0 of (21a) (the analysis asks β > 1 + E₁/(1 − E), (21e)).
    pub beta: f64,
    /// γ₀ > 0 of (21b).
    pub gamma0: f64,
    /// γ₁ > 0 of (21b).
    pub gamma1: f64,
    /// γ₂ > 0 of (21b) (the analysis asks γ₂ ≥ γ₁, (21e)).
    pub gamma2: f64,
    /// ν > 0 of (21b).
    pub nu: f64,
}

/// The norms that drive the adaptive laws (21).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcNorms {
    /// ‖r‖, r of (6).
    pub r: f64,
    /// ‖x‖, x = [e_u; ė_u].
    pub x: f64,
    /// ‖ξ‖, ξ = [e_a; e_u; ė_a; ė_u].
    pub xi: f64,
}

/// Every intermediate quantity of the law at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcTerms<const N: usize, const A: usize> {
    /// The sliding variable r (6).
    pub r: SVector<f64, A>,
    /// S_r (7).
    pub s_r: SVector<f64, A>,
    /// ‖r‖, ‖x‖, ‖ξ‖.
    pub norms: ArcNorms,
    /// The gain ρ (20).
    pub rho: f64,
    /// Δτ (8).
    pub delta_tau: SVector<f64, A>,
    /// b̂ and b̂⁻¹ from the nominal mass matrix.
    pub b_hat: InputGain<A>,
    /// τ_a = b̂⁻¹(−Λr − S_r − Δτ) (8).
    pub tau_a: SVector<f64, A>,
    /// The model-ordered torque: τ_a on the actuated coordinates, exactly 0 elsewhere.
    pub torque: SVector<f64, N>,
}

/// Why [`Arc::terms`] failed: the inputs, or the underactuated structure of M̂.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArcError {
    /// An input or the state is not finite, or a velocity is missing.
    Control(ControlError),
    /// A block of M̂ that must be inverted is singular.
    Structure(UnderactuatedError),
}

impl From<ArcError> for ControlError {
    fn from(e: ArcError) -> Self {
        match e {
            ArcError::Control(c) => c,
            ArcError::Structure(s) => ControlError::Dynamics(DynamicsError::from(s)),
        }
    }
}

/// The adaptive laws (21a)–(21b): d/dt [θ̂₀, θ̂₁, θ̂₂, γ] for the given state and norms.
pub fn adaptive_rates<const A: usize, const U: usize>(
    gains: &ArcGains<A, U>,
    state: &ArcState,
    n: &ArcNorms,
) -> ArcState {
    let (a, c) = linear_coefficients(gains, n);
    SVector::from_fn(|i, _| c[i] - a[i] * state[i])
}

/// (a, c) with (21) written as ẏᵢ = −aᵢ yᵢ + cᵢ.
fn linear_coefficients<const A: usize, const U: usize>(
    g: &ArcGains<A, U>,
    n: &ArcNorms,
) -> ([f64; 4], [f64; 4]) {
    let xi_pow = [1.0, n.xi, n.xi * n.xi];
    let mut a = [0.0; 4];
    let mut c = [0.0; 4];
    for i in 0..3 {
        a[i] = g.zeta[i] * g.beta * n.x * xi_pow[i];
        c[i] = g.eta[i] * (n.r + n.x) * xi_pow[i];
    }
    let xi4 = xi_pow[2] * xi_pow[2];
    let xi5 = xi4 * n.xi;
    a[3] = g.gamma0 + g.gamma1 * (xi5 - xi4) + g.gamma2 * (n.x + n.xi);
    c[3] = g.gamma0 * (n.r + n.x) + g.gamma0 * g.nu;
    (a, c)
}

/// The ARC law (8), (20), (21) with the nominal model `Nom` (from which b̂ is computed),
/// `N` coordinates, `A` actuated and `U` unactuated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc<Nom, const N: usize, const A: usize, const U: usize> {
    nominal: Nom,
    partition: Partition<N, A, U>,
    gains: ArcGains<A, U>,
    state: ArcState,
    state0: ArcState,
    clock: Clock,
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

impl<Nom: Model<N>, const N: usize, const A: usize, const U: usize> Arc<Nom, N, A, U> {
    /// The law on the nominal model `nominal` with `gains` and initial adaptive state
    /// `initial` = [θ̂₀(0), θ̂₁(0), θ̂₂(0), γ(0)].
    ///
    /// Fails with [`ControlError::Dynamics`]`(`[`DynamicsError::DimensionMismatch`]`)` when
    /// `A`, `U` do not match the actuated flags of `Nom::COORDINATES`, and with
    /// [`ControlError::InvalidGain`] when a gain is not finite, ε, β, ηᵢ, ζᵢ, γ₀, γ₁, γ₂, ν
    /// are not positive, E ∉ [0, 1), or the initial state violates (21c)
    /// (θ̂ᵢ(0) > 0, γ(0) > ν).
    pub fn new(
        nominal: Nom,
        gains: ArcGains<A, U>,
        initial: ArcState,
    ) -> Result<Self, ControlError> {
        let partition = Partition::<N, A, U>::of::<Nom>()
            .map_err(|e| ControlError::Dynamics(DynamicsError::from(e)))?;
        let g = &gains;
        let bad = |what| Err(ControlError::InvalidGain { what });
        if !(all_finite(&g.upsilon_a)
            && all_finite(&g.upsilon_u)
            && all_finite(&g.gamma_a)
            && all_finite(&g.gamma_u)
            && all_finite(&g.lambda))
        {
            return bad("matrix gain");
        }
        if !positive(g.epsilon) {
            return bad("epsilon");
        }
        if !(g.e.is_finite() && (0.0..1.0).contains(&g.e)) {
            return bad("E");
        }
        if !(g.eta.iter().all(|x| positive(*x)) && g.zeta.iter().all(|x| positive(*x))) {
            return bad("eta, zeta");
        }
        if !(positive(g.beta)
            && positive(g.gamma0)
            && positive(g.gamma1)
            && positive(g.gamma2)
            && positive(g.nu))
        {
            return bad("beta, gamma0, gamma1, gamma2, nu");
        }
        if !(initial.iter().take(3).all(|x| positive(*x))
            && initial[3].is_finite()
            && initial[3] > g.nu)
        {
            return bad("initial state (21c)");
        }
        Ok(Arc {
            nominal,
            partition,
            gains,
            state: initial,
            state0: initial,
            clock: Clock::default(),
        })
    }

    /// The design parameters.
    pub fn gains(&self) -> &ArcGains<A, U> {
        &self.gains
    }

    /// The partition of the coordinates into actuated and unactuated.
    pub fn partition(&self) -> &Partition<N, A, U> {
        &self.partition
    }

    /// The nominal model b̂ is computed from.
    pub fn nominal(&self) -> &Nom {
        &self.nominal
    }

    /// The norms ‖r‖, ‖x‖, ‖ξ‖ and the vectors r, S_r at a measurement.
    fn errors(
        &self,
        m: &Measured<N>,
        reference: &Reference<N>,
    ) -> Result<(SVector<f64, A>, SVector<f64, A>, ArcNorms), ControlError> {
        let g = &self.gains;
        let e = m.q - reference.q;
        let ed = m.velocity()? - reference.qd;
        let (ea, eu) = self.partition.split(&e);
        let (eda, edu) = self.partition.split(&ed);
        let r = g.upsilon_a * eda + g.gamma_a * ea + g.upsilon_u * edu + g.gamma_u * eu;
        let s_r = g.gamma_a * eda + g.gamma_u * edu;
        let norms = ArcNorms {
            r: r.norm(),
            x: math::sqrt(eu.norm_squared() + edu.norm_squared()),
            xi: math::sqrt(e.norm_squared() + ed.norm_squared()),
        };
        Ok((r, s_r, norms))
    }

    /// Every term of the law at adaptive state `state`.
    pub fn terms(
        &self,
        state: &ArcState,
        t: f64,
        m: &Measured<N>,
        reference: &Reference<N>,
    ) -> Result<ArcTerms<N, A>, ArcError> {
        check_inputs(t, m, reference).map_err(ArcError::Control)?;
        if !all_finite(state) {
            return Err(ArcError::Control(ControlError::NonFiniteInput {
                what: "state",
            }));
        }
        let g = &self.gains;
        let (r, s_r, norms) = self.errors(m, reference).map_err(ArcError::Control)?;
        let rho = (state[0] + state[1] * norms.xi + state[2] * norms.xi * norms.xi + state[3])
            / (1.0 - g.e);
        let delta_tau = if norms.r >= g.epsilon {
            r * (rho / norms.r)
        } else {
            r * (rho / g.epsilon)
        };
        let blocks = self.partition.blocks(&self.nominal.mass_matrix(&m.q));
        let b_hat = blocks
            .input_gain(&g.upsilon_a, &g.upsilon_u)
            .map_err(ArcError::Structure)?;
        let v = -(g.lambda * r) - s_r - delta_tau;
        let tau_a = b_hat.b_inv * v;
        if !(all_finite(&tau_a) && rho.is_finite()) {
            return Err(ArcError::Control(ControlError::NonFiniteOutput {
                what: "torque",
            }));
        }
        let torque = self.partition.join(&tau_a, &SVector::zeros());
        Ok(ArcTerms {
            r,
            s_r,
            norms,
            rho,
            delta_tau,
            b_hat,
            tau_a,
            torque,
        })
    }
}

impl<Nom: Model<N>, const N: usize, const A: usize, const U: usize> Controller<N>
    for Arc<Nom, N, A, U>
{
    type State = ArcState;

    fn step(
        &mut self,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError> {
        check_inputs(t, m, r)?;
        let (_, _, norms) = self.errors(m, r)?;
        let dt = self.clock.tick(t)?;
        let (a, c) = linear_coefficients(&self.gains, &norms);
        let mut next = self.state;
        for i in 0..4 {
            let at = a[i] * dt;
            let phi = if math::abs(at) > 1e-12 {
                -libm::expm1(-at) / a[i]
            } else {
                dt
            };
            next[i] += (c[i] - a[i] * next[i]) * phi;
        }
        if !all_finite(&next) {
            return Err(ControlError::NonFiniteOutput { what: "state" });
        }
        self.state = next;
        self.output(&next, t, m, r)
    }

    fn reset(&mut self) {
        self.state = self.state0;
        self.clock.reset();
    }

    fn state(&self) -> Self::State {
        self.state
    }

    fn set_state(&mut self, state: Self::State) {
        self.state = state;
    }

    fn output(
        &self,
        state: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError> {
        let terms = self.terms(state, t, m, r)?;
        ControlOutput::from_terms(terms.torque, SVector::zeros(), SVector::zeros())
    }

    fn state_derivative(
        &self,
        state: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<Self::State, ControlError> {
        check_inputs(t, m, r)?;
        if !all_finite(state) {
            return Err(ControlError::NonFiniteInput { what: "state" });
        }
        let (_, _, norms) = self.errors(m, r)?;
        Ok(adaptive_rates(&self.gains, state, &norms))
    }
}

/// The simulation set-up of §5 for the offshore boom crane (42): coordinates
/// (q₁ luffing, q₂ rope length, q₃ swing), q₁ and q₂ actuated.
pub mod boom_crane {
    use nalgebra::{Matrix2, RowVector2, SVector, Vector2, Vector3};

    use super::{Arc, ArcGains, ArcState};
    use crate::control::ControlError;
    use crate::math;
    use crate::model::Model;
    use crate::noise::HeldGaussian;
    use crate::simulate::SineAndNoise;

    /// Boom length P_L = 0.8 m (§5).
    pub const P_L: f64 = 0.8;
    /// Target a_L = 0.4 m (§5).
    pub const A_L: f64 = 0.4;
    /// Target b_L = 0.2 m (§5).
    pub const B_L: f64 = 0.2;
    /// Nominal payload mass m̂_p = 0.45 kg for b̂ (§5).
    pub const NOMINAL_M_P: f64 = 0.45;
    /// Nominal boom inertia Ĵ = 6 kg m² for b̂ (§5).
    pub const NOMINAL_J: f64 = 6.0;
    /// Initial configuration (q₁(0), q₂(0), q₃(0)) = (0.2, 0.1, 0.1), q̇(0) = 0 (§5).
    pub const Q0: [f64; 3] = [0.2, 0.1, 0.1];
    /// θ̂ᵢ(0) = γ(0) = 10 (§5).
    pub const INITIAL_STATE: [f64; 4] = [10.0; 4];
    /// E₁ = 1, the bound ‖PBg‖ ≤ E₁ of (21e) the paper reports (§5).
    pub const E1: f64 = 1.0;
    /// Amplitude 0.1 of the sine in d_s (§5, after (42)).
    pub const DISTURBANCE_AMPLITUDE: f64 = 0.1;
    /// Angular frequency 0.01 rad/s of the sine in d_s (§5).
    pub const DISTURBANCE_OMEGA: f64 = 0.01;
    /// Variance 0.002 of the zero-mean Gaussian d_n in d_s (§5).
    pub const NOISE_VARIANCE: f64 = 0.002;

    /// The disturbance of §5, d_s = (0.1 sin(0.01t) + d_n)[1 1 1]ᵀ, entering (42) as d_s
    /// does in (1). `noise` = Some((seed, hold)) draws d_n of variance 0.002 from `seed`,
    /// zero-order held over `hold` seconds (the paper does not state an interval;
    /// [`crate::noise::DEFAULT_HOLD`] = 1 ms is the usual choice); `None` leaves the sine
    /// alone. `None` too when `hold` is not finite and positive.
    pub fn disturbance(noise: Option<(u64, f64)>) -> Option<SineAndNoise<3>> {
        let noise = match noise {
            Some((seed, hold)) => Some(HeldGaussian::new(seed, NOISE_VARIANCE, hold)?),
            None => None,
        };
        Some(SineAndNoise {
            amplitude: DISTURBANCE_AMPLITUDE,
            omega: DISTURBANCE_OMEGA,
            noise,
            direction: Vector3::repeat(1.0),
        })
    }

    /// H of (16). The paper prints H = [1 1]ᵀ, but H ∈ ℝ^{(n−m)×m} = ℝ^{1×2} for
    /// K₁ = HΛΓ_u and K₂ = HΛΥ_u to be defined; the row H = [1 1] is taken, giving
    /// K₁ = 12000 and K₂ = 1500 with the §5 gains.
    pub fn h() -> RowVector2<f64> {
        RowVector2::new(1.0, 1.0)
    }

    /// Q = I₂ of the Lyapunov equation after (19) (§5).
    pub fn q_lyapunov() -> Matrix2<f64> {
        Matrix2::identity()
    }

    /// The desired fixed point of §5: q₁ᵈ = arccos(a_L/P_L), q₂ᵈ = √(P_L² − a_L²) − b_L,
    /// q₃ᵈ = 0, exactly (the paper rounds to 1.05 rad and 0.5 m; with the §5 values
    /// q₁ᵈ = π/3 and q₂ᵈ = 0.4928203…).
    pub fn set_point(p_l: f64, a_l: f64, b_l: f64) -> Vector3<f64> {
        Vector3::new(
            libm::acos(a_l / p_l),
            math::sqrt(p_l * p_l - a_l * a_l) - b_l,
            0.0,
        )
    }

    /// The §5 gains: Υ_a = 50 I₂, Υ_u = 50[1 1]ᵀ, Γ_a = 400 I₂, Γ_u = 400[1 1]ᵀ, Λ = 15 I₂,
    /// ε = 1, E = 0.5, η = (3, 4, 1), ζ = (1, 4, 1), β = 3, γ₀ = 2, γ₁ = γ₂ = ν = 1.
    ///
    /// With E = 0.5 and E₁ = 1, (21e) asks β > 1 + E₁/(1 − E) = 3: the paper's β = 3 sits
    /// on the boundary of the strict inequality ([`conditions::check`](super::conditions::check)
    /// reports it as failing). Along the §5 run the quantities E and E₁ bound are far
    /// smaller (max ‖b b̂⁻¹ − I‖ ≈ 0.105, max ‖PBg‖ ≈ 4.2e-6).
    pub fn gains() -> ArcGains<2, 1> {
        ArcGains {
            upsilon_a: Matrix2::identity() * 50.0,
            upsilon_u: Vector2::new(50.0, 50.0),
            gamma_a: Matrix2::identity() * 400.0,
            gamma_u: Vector2::new(400.0, 400.0),
            lambda: Matrix2::identity() * 15.0,
            epsilon: 1.0,
            e: 0.5,
            eta: [3.0, 4.0, 1.0],
            zeta: [1.0, 4.0, 1.0],
            beta: 3.0,
            gamma0: 2.0,
            gamma1: 1.0,
            gamma2: 1.0,
            nu: 1.0,
        }
    }

    impl<Nom: Model<3>> Arc<Nom, 3, 2, 1> {
        /// The §5 controller on `nominal`, the crane's model at m̂_p = 0.45, Ĵ = 6
        /// ([`NOMINAL_M_P`], [`NOMINAL_J`]), with [`gains`] and [`INITIAL_STATE`].
        /// Fails unless `nominal` has q₁, q₂ actuated and q₃ not, in some order with two
        /// actuated coordinates and one unactuated.
        pub fn boom_crane_defaults(nominal: Nom) -> Result<Self, ControlError> {
            Arc::new(nominal, gains(), ArcState::from(INITIAL_STATE))
        }
    }

    /// q(0) of §5 as a vector.
    pub fn q0() -> SVector<f64, 3> {
        SVector::from(Q0)
    }
}
