//! The twelve searches behind the constants, in the order of Table 4.1 and of the tight
//! constants: what each maximises and over which outputs of the graph.

use super::fourier::TrigForms;
use super::options::BoundsOptions;
use super::search::SearchLimits;
use crate::expr::{Graph, NodeId};
use crate::model::{Dynamics, Model};

/// What one constant maximises.
#[derive(Clone, Copy, Debug)]
pub(super) enum Kind {
    /// max |fᵢ(q)| over the outputs.
    EntryMax,
    /// sup λmax(M(q)) (`min = false`) or sup −λmin(M(q)).
    SymEig { min: bool },
    /// sup ‖f(q)‖₂.
    VecNorm,
    /// The norm of a multilinear map with `m` vector arguments besides `y`.
    Multilinear { m: usize },
}

/// One constant's search.
pub(super) struct Job {
    pub(super) name: &'static str,
    pub(super) kind: Kind,
    pub(super) outputs: Vec<NodeId>,
    pub(super) what: &'static str,
    pub(super) limits: SearchLimits,
    /// Trigonometric forms of the outputs, when available.
    pub(super) trig: Option<TrigForms>,
    /// Not computed ([`BoundsOptions::method`](super::BoundsOptions::method)).
    pub(super) skip: bool,
}

/// The model's graph extended with ∂cᵢⱼₖ/∂qₗ (at ((i·n + j)·n + k)·n + l) and ∂gᵢ/∂qⱼ
/// (at i·n + j).
pub(super) fn derivative_graph(
    model: &Model,
    dynamics: &Dynamics,
) -> (Graph, Vec<NodeId>, Vec<NodeId>) {
    let n = model.dof();
    let mut graph = model.graph.clone();
    let mut dchris = Vec::with_capacity(n * n * n * n);
    for &c in &dynamics.christoffel {
        for l in 0..n {
            dchris.push(graph.diff(c, model.q[l]));
        }
    }
    let mut dgrav = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            dgrav.push(graph.diff(dynamics.gravity[i], model.q[j]));
        }
    }
    (graph, dchris, dgrav)
}

/// The twelve searches, in the order of the tables (`stats` keeps it).
pub(super) fn jobs(
    model: &Model,
    dynamics: &Dynamics,
    dchris: &[NodeId],
    dgrav: &[NodeId],
    options: &BoundsOptions,
) -> Vec<Job> {
    let n = model.dof();
    let textbook = SearchLimits {
        max_boxes: options.max_boxes,
        rel_tol: options.textbook_tol,
        abs_tol: 1e-12,
    };
    let tight = SearchLimits {
        max_boxes: options.max_boxes,
        rel_tol: options.tight_tol,
        abs_tol: 1e-12,
    };
    // Slices k of ∂M/∂qₖ: (i, j) ↦ ∂Mᵢⱼ/∂qₖ.
    let mut dm_slices = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                dm_slices.push(dynamics.dm(i, j, k));
            }
        }
    }
    // Slices i of Γᵢ: (k, j) ↦ cᵢⱼₖ.
    let mut c_slices = Vec::with_capacity(n * n * n);
    for i in 0..n {
        for k in 0..n {
            for j in 0..n {
                c_slices.push(dynamics.c(i, j, k));
            }
        }
    }
    // Slices (l, i) of ∂Γᵢ/∂qₗ: (k, j) ↦ ∂cᵢⱼₖ/∂qₗ.
    let mut dc_slices = Vec::with_capacity(n * n * n * n);
    for l in 0..n {
        for i in 0..n {
            for k in 0..n {
                for j in 0..n {
                    dc_slices.push(dchris[((i * n + j) * n + k) * n + l]);
                }
            }
        }
    }
    const CHRISTOFFEL: &str = "c_ijk (Christoffel symbols)";
    let job = |name, kind, outputs: &[NodeId], what, limits| Job {
        name,
        kind,
        outputs: outputs.to_vec(),
        what,
        limits,
        trig: None,
        skip: !options.method.wants(name),
    };
    // In the order of the tables; `stats` keeps it.
    vec![
        job("textbook.beta", Kind::EntryMax, &model.mass, "M", textbook),
        job(
            "textbook.kM",
            Kind::EntryMax,
            &dynamics.dmass,
            "∂M/∂q",
            textbook,
        ),
        job(
            "textbook.kC1",
            Kind::EntryMax,
            &dynamics.christoffel,
            CHRISTOFFEL,
            textbook,
        ),
        job("textbook.kC2", Kind::EntryMax, dchris, "∂c/∂q", textbook),
        job("textbook.kg", Kind::EntryMax, dgrav, "∂g/∂q", textbook),
        job(
            "tight.lambda_max",
            Kind::SymEig { min: false },
            &model.mass,
            "M",
            tight,
        ),
        job(
            "tight.lambda_min",
            Kind::SymEig { min: true },
            &model.mass,
            "M",
            tight,
        ),
        job(
            "tight.kg",
            Kind::Multilinear { m: 0 },
            dgrav,
            "∂g/∂q",
            tight,
        ),
        job(
            "tight.k_prime",
            Kind::VecNorm,
            &dynamics.gravity,
            "g",
            tight,
        ),
        job(
            "tight.kM",
            Kind::Multilinear { m: 1 },
            &dm_slices,
            "∂M/∂q",
            tight,
        ),
        job(
            "tight.kC1",
            Kind::Multilinear { m: 1 },
            &c_slices,
            CHRISTOFFEL,
            tight,
        ),
        job(
            "tight.kC2",
            Kind::Multilinear { m: 2 },
            &dc_slices,
            "∂c/∂q",
            tight,
        ),
    ]
}
