//! The symbolic model: coordinates, parameters, M(q) and U(q) over one expression graph,
//! and the quantities derived from them.

mod dynamics;
pub mod linear;

pub use dynamics::{Articulated, Dynamics};
pub use linear::{
    BaseParameter, Identifiability, Linear, LinearForm, StandardForms, StandardParameter,
    TreeRequest,
};

use crate::expr::{Graph, NodeId, VarId, VarKind};
use std::sync::Arc;

/// One body of a tree as the configuration-independent lower bound of λmin{M} sees it
/// ([`crate::bounds::floor`]), at the description's values and in its frames.
#[derive(Clone, Debug, PartialEq)]
pub struct FloorBody {
    /// The parent body; `None` on the fixed base.
    pub parent: Option<usize>,
    /// The coordinate the body's joint is the free joint of; `None` for a joint that
    /// mimics another coordinate.
    pub coordinate: Option<usize>,
    /// Whether the joint is prismatic (otherwise it is revolute).
    pub prismatic: bool,
    /// Mass.
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, in the body frame.
    pub inertia: [[f64; 3]; 3],
    /// Rotation (row-major) of the joint frame in the parent body's frame.
    pub rotation: [[f64; 3]; 3],
    /// Position of the joint frame's origin in the parent body's frame.
    pub translation: [f64; 3],
    /// The joint axis in the joint frame (a unit vector to rounding).
    pub axis: [f64; 3],
}

/// The dynamics of a kinematic tree, for models whose C, τ and regressor come from
/// Newton–Euler passes instead of differentiating M. Implemented by the multibody layer,
/// which builds on this one (frontends → tree → multibody → model → emission).
pub trait TreeMechanics: std::fmt::Debug + Send + Sync {
    /// The columns of C(q, q̇) with `qd` the velocity nodes.
    fn coriolis_columns(&self, g: &mut Graph, qd: &[NodeId]) -> Vec<Vec<NodeId>>;
    /// τ = M(q) a + C(q, q̇) v (+ g(q) when `with_gravity`).
    fn rnea(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        v: &[NodeId],
        a: &[NodeId],
        with_gravity: bool,
    ) -> Vec<NodeId>;
    /// The ordinary Newton–Euler inverse dynamics τ = M(q) a + C(q, q̇) q̇ + g(q), whose
    /// velocity product V ×* I V needs two inertia products per body instead of four.
    /// `beside` are outputs scheduled in the same function (M beside the bias of forward
    /// dynamics): where the pass can be built more than one way, the way chosen is the
    /// cheaper together with them.
    fn rnea_ordinary(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        a: &[NodeId],
        beside: &[NodeId],
    ) -> Vec<NodeId>;
    /// g(q): `from_potential` (the gradient ∂U/∂q) or the Newton–Euler pass at q̇ = 0 and
    /// q̈ = 0, whichever needs fewer run-time operations (the two are the same function).
    fn gravity(&self, g: &mut Graph, from_potential: Vec<NodeId>) -> Vec<NodeId>;
    /// q̈ of M(q) q̈ + C(q, q̇) q̇ + g(q) = u by the articulated-body algorithm, and the
    /// articulated pivot of each coordinate; `None` for a tree with mimic joints, whose
    /// coupled coordinates the algorithm cannot take.
    fn articulated(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        u: &[NodeId],
    ) -> Option<(Vec<NodeId>, Vec<NodeId>)>;
    /// Each body's parent, joint, mass and inertia at the description's values, from which
    /// the bounds derive a lower bound of λmin{M} that holds at every configuration.
    fn floor_bodies(&self) -> Vec<FloorBody>;
    /// The standard inertial and friction parameters of the unknown bodies and the
    /// dynamics as linear forms in them; returns the unknown body names too.
    fn standard_forms(
        &self,
        model: &mut Model,
        request: &TreeRequest,
    ) -> Result<(Vec<String>, StandardForms), String>;
}

/// What a generalized coordinate measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoordinateKind {
    /// An angle (revolute or continuous joint).
    Revolute,
    /// A displacement (prismatic joint).
    Prismatic,
    /// Anything else.
    Generic,
}

impl CoordinateKind {
    /// The name used in descriptions and in generated code.
    pub fn as_str(self) -> &'static str {
        match self {
            CoordinateKind::Revolute => "revolute",
            CoordinateKind::Prismatic => "prismatic",
            CoordinateKind::Generic => "generic",
        }
    }
}

/// One generalized coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// Name as written in the description.
    pub name: String,
    /// What it measures.
    pub kind: CoordinateKind,
    /// Admissible interval, if the description gives one.
    pub limits: Option<(f64, f64)>,
    /// Whether an actuator acts on it.
    pub actuated: bool,
    /// Viscous friction coefficient (torque per unit velocity).
    pub viscous: f64,
    /// Coulomb friction level (torque opposing the direction of motion).
    pub coulomb: f64,
}

impl Coordinate {
    /// A coordinate without limits or friction, actuated.
    pub fn new(name: &str, kind: CoordinateKind) -> Coordinate {
        Coordinate {
            name: name.to_string(),
            kind,
            limits: None,
            actuated: true,
            viscous: 0.0,
            coulomb: 0.0,
        }
    }
}

/// A model of an Euler–Lagrange system: L = ½ q̇ᵀ M(q) q̇ − U(q).
///
/// Parameters are graph variables with values, so they stay symbolic until emission.
#[derive(Clone, Debug)]
pub struct Model {
    /// The model's name (used for the module name).
    pub name: String,
    /// Path of the description it came from, relative to the workspace, for provenance.
    pub source: String,
    /// One-line description, if any.
    pub description: Option<String>,
    /// The expression graph everything lives in.
    pub graph: Graph,
    /// Generalized coordinates in index order.
    pub coordinates: Vec<Coordinate>,
    /// Parameter variables in declaration order.
    pub params: Vec<VarId>,
    /// Coordinate variables qᵢ.
    pub q: Vec<VarId>,
    /// Velocity variables q̇ᵢ.
    pub qd: Vec<VarId>,
    /// M(q), n×n row-major, symmetric.
    pub mass: Vec<NodeId>,
    /// U(q).
    pub potential: NodeId,
    /// Viscous friction coefficient of each coordinate as an expression (a constant, or in
    /// the parameters of a hand-written model).
    pub viscous: Vec<NodeId>,
    /// Coulomb friction level of each coordinate as an expression.
    pub coulomb: Vec<NodeId>,
    /// Whether M(q) is symmetric. Models written in explicit form (actuator-scaled
    /// models such as K⁻¹M) may not be; their C(q, q̇) and g(q) are given, not derived.
    pub symmetric_mass: bool,
    /// The C(q, q̇) of an explicit-form model, row-major, in q and the velocities.
    pub explicit_coriolis: Option<Vec<NodeId>>,
    /// The g(q) of an explicit-form model.
    pub explicit_gravity: Option<Vec<NodeId>>,
    /// What the regressor treats as unknown: parameter names of a hand-written model
    /// (`unknown = […]` of the description), link names of a tree; `None` means every
    /// parameter the dynamics is polynomial in, or every body.
    pub unknown: Option<Vec<String>>,
    /// For kinematic trees: the symbolic bodies, so that C and τ come from Newton–Euler
    /// passes instead of differentiating M.
    pub tree: Option<Arc<dyn TreeMechanics>>,
}

impl Model {
    /// An empty model with the given coordinates: declares q and q̇ variables after the
    /// parameters already in `graph`, sets M = 0 and U = 0.
    pub fn new(name: &str, source: &str, mut graph: Graph, coordinates: Vec<Coordinate>) -> Model {
        let params = graph
            .vars()
            .iter()
            .enumerate()
            .filter(|(_, v)| v.kind == VarKind::Parameter)
            .map(|(i, _)| VarId(i as u32))
            .collect();
        let n = coordinates.len();
        let mut q = Vec::with_capacity(n);
        let mut qd = Vec::with_capacity(n);
        for (i, c) in coordinates.iter().enumerate() {
            q.push(
                graph
                    .add_var(&c.name, VarKind::Coordinate(i as u32), None)
                    .0,
            );
        }
        for (i, c) in coordinates.iter().enumerate() {
            let name = format!("{}_dot", c.name);
            qd.push(graph.add_var(&name, VarKind::Velocity(i as u32), None).0);
        }
        let zero = graph.zero();
        let viscous = coordinates
            .iter()
            .map(|c| graph.constant(c.viscous))
            .collect();
        let coulomb = coordinates
            .iter()
            .map(|c| graph.constant(c.coulomb))
            .collect();
        Model {
            name: name.to_string(),
            source: source.to_string(),
            description: None,
            graph,
            coordinates,
            params,
            q,
            qd,
            mass: vec![zero; n * n],
            potential: zero,
            viscous,
            coulomb,
            symmetric_mass: true,
            explicit_coriolis: None,
            explicit_gravity: None,
            unknown: None,
            tree: None,
        }
    }

    /// Number of generalized coordinates.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Sets Mᵢⱼ only (explicit-form models, whose M need not be symmetric).
    pub fn set_mass_entry(&mut self, i: usize, j: usize, e: NodeId) {
        let n = self.dof();
        self.mass[i * n + j] = e;
    }

    /// Sets Mᵢⱼ and Mⱼᵢ.
    pub fn set_mass(&mut self, i: usize, j: usize, e: NodeId) {
        let n = self.dof();
        self.mass[i * n + j] = e;
        self.mass[j * n + i] = e;
    }

    /// The coordinates of a kinematic tree that move no mass: those whose diagonal entry
    /// of M(q) is zero in the expression graph, because every body their joint moves is
    /// massless (a link without `<inertial>`, a kinematics-only description) or its mass
    /// lies on the axis with no inertia about it. M(q) of a tree is positive semidefinite,
    /// so a zero diagonal entry zeroes its whole row and column: M(q) is singular at every
    /// q, λmin{M} = 0 and forward dynamics has no solution. Empty for hand-written models,
    /// whose M must be positive definite.
    pub fn massless_coordinates(&self) -> Vec<usize> {
        let n = self.dof();
        if self.tree.is_none() {
            return Vec::new();
        }
        (0..n)
            .filter(|&k| self.graph.as_const(self.mass[k * n + k]) == Some(0.0))
            .collect()
    }

    /// One line naming the coordinates of [`Model::massless_coordinates`], prefixed with
    /// `display` (the description's path), or `None` when every coordinate moves mass.
    pub fn massless_warning(&self, display: &str) -> Option<String> {
        let massless = self.massless_coordinates();
        if massless.is_empty() {
            return None;
        }
        if massless.len() == self.dof() {
            return Some(format!(
                "{display}: no coordinate moves mass: M(q) = 0 at every q, so λmin{{M}} = 0 \
                 and forward dynamics has no solution; the links need mass and inertia (a \
                 URDF <inertial>) for a model that can be simulated"
            ));
        }
        let names: Vec<&str> = massless
            .iter()
            .map(|&k| self.coordinates[k].name.as_str())
            .collect();
        let (which, each, whose) = if massless.len() == 1 {
            (
                format!("coordinate {} moves", names[0]),
                "it",
                "its joint moves",
            )
        } else {
            (
                format!("coordinates {} move", names.join(", ")),
                "each",
                "their joints move",
            )
        };
        Some(format!(
            "{display}: {which} no mass: M(q) has a zero row and column for {each} at every \
             q, so M(q) is singular, λmin{{M}} = 0 and forward dynamics has no solution; the \
             links {whose} need mass and inertia (a URDF <inertial>) for a model that can \
             be simulated"
        ))
    }

    /// A variable assignment for the interpreter: parameter values, then the given q and q̇;
    /// other inputs (added by [`Model::dynamics`]) start at zero.
    pub fn assignment(&self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        let mut vars = self.graph.default_assignment();
        for (i, v) in self.q.iter().enumerate() {
            vars[v.index()] = q[i];
        }
        for (i, v) in self.qd.iter().enumerate() {
            vars[v.index()] = qd[i];
        }
        vars
    }
}
