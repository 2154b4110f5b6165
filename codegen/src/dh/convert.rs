//! DH rows to a chain [`RigidBodyTree`].

use std::collections::BTreeMap;
use std::ops::Range;

use toml::Spanned;

use super::file::{DhFile, DhRow};
use crate::frontend_error::{line_col, FrontendError};
use crate::tree::{
    rot_x, rot_z, Body, Inertia, Joint, JointKind, RigidBodyTree, Transform, DEFAULT_GRAVITY,
};

/// Which DH convention a table uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// Standard (distal) DH: `Rz(θ) Tz(d) Tx(a) Rx(α)`.
    Standard,
    /// Modified (proximal, Craig) DH: `Rx(α) Tx(a) Rz(θ) Tz(d)`.
    Modified,
}

type Res<T> = Result<T, FrontendError>;

struct Ctx<'a> {
    text: &'a str,
    file: &'a str,
}

impl Ctx<'_> {
    fn err(
        &self,
        span: Range<usize>,
        element: &str,
        key: &str,
        msg: impl Into<String>,
    ) -> FrontendError {
        FrontendError::new(
            self.file,
            line_col(self.text, span.start),
            element,
            key,
            msg,
        )
    }

    fn finite<const N: usize>(
        &self,
        v: &Spanned<[f64; N]>,
        element: &str,
        key: &str,
    ) -> Res<[f64; N]> {
        if v.get_ref().iter().all(|x| x.is_finite()) {
            Ok(*v.get_ref())
        } else {
            Err(self.err(v.span(), element, key, "numbers must be finite"))
        }
    }

    fn scalar(&self, v: &Spanned<f64>, element: &str, key: &str) -> Res<f64> {
        if v.get_ref().is_finite() {
            Ok(*v.get_ref())
        } else {
            Err(self.err(v.span(), element, key, "numbers must be finite"))
        }
    }

    fn opt_scalar(&self, v: &Option<Spanned<f64>>, element: &str, key: &str) -> Res<f64> {
        v.as_ref().map_or(Ok(0.0), |s| self.scalar(s, element, key))
    }
}

fn tx(a: f64) -> Transform {
    Transform::from_translation([a, 0.0, 0.0])
}

fn tz(d: f64) -> Transform {
    Transform::from_translation([0.0, 0.0, d])
}

/// Converts one row: (joint kind, Rz(θ)Tz(d) constant part, a, α, limits, inertia in the DH link frame).
struct Row {
    name: String,
    kind: JointKind,
    screw: Transform,
    a: f64,
    alpha: f64,
    limits: Option<(f64, f64)>,
    inertia: Inertia,
}

fn row(ctx: &Ctx, r: &Spanned<DhRow>) -> Res<Row> {
    let r = r.get_ref();
    let name = r.name.get_ref().clone();
    if name.trim().is_empty() {
        return Err(ctx.err(
            r.name.span(),
            "[[joint]]",
            "name",
            "joint name must not be empty",
        ));
    }
    let element = format!("joint \"{name}\"");
    let kind = match r.kind.get_ref().as_str() {
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        other => {
            return Err(ctx.err(
                r.kind.span(),
                &element,
                "type",
                format!("unknown joint type \"{other}\" (expected \"revolute\" or \"prismatic\")"),
            ))
        }
    };
    let a = ctx.scalar(&r.a, &element, "a")?;
    let alpha = ctx.scalar(&r.alpha, &element, "alpha")?;
    let d = ctx.scalar(&r.d, &element, "d")?;
    let theta = ctx.opt_scalar(&r.theta, &element, "theta")?;
    let offset = ctx.opt_scalar(&r.offset, &element, "offset")?;
    let (theta, d) = match kind {
        JointKind::Prismatic => (theta, d + offset),
        _ => (theta + offset, d),
    };
    let limits = match &r.limits {
        None => None,
        Some(l) => {
            let [lo, hi] = ctx.finite(l, &element, "limits")?;
            if lo > hi {
                return Err(ctx.err(
                    l.span(),
                    &element,
                    "limits",
                    "lower limit exceeds upper limit",
                ));
            }
            Some((lo, hi))
        }
    };
    let mass = ctx.scalar(&r.mass, &element, "mass")?;
    if mass < 0.0 {
        return Err(ctx.err(r.mass.span(), &element, "mass", "mass must be non-negative"));
    }
    let com = ctx.finite(&r.com, &element, "com")?;
    let components = ctx.finite(&r.inertia, &element, "inertia")?;
    let inertia = Inertia::from_components(mass, com, components);
    inertia
        .validate()
        .map_err(|m| ctx.err(r.inertia.span(), &element, "inertia", m))?;
    Ok(Row {
        name,
        kind,
        screw: Transform::from_rotation(rot_z(theta)).compose(&tz(d)),
        a,
        alpha,
        limits,
        inertia,
    })
}

/// Builds the chain.
pub(crate) fn to_tree(text: &str, file: &str, f: &DhFile) -> Res<RigidBodyTree> {
    let ctx = Ctx { text, file };
    let convention = match f.convention.get_ref().as_str() {
        "standard" => Convention::Standard,
        "modified" => Convention::Modified,
        other => {
            return Err(ctx.err(
                f.convention.span(),
                "",
                "convention",
                format!("unknown convention \"{other}\" (expected \"standard\" or \"modified\")"),
            ))
        }
    };
    let gravity = match &f.gravity {
        Some(g) => ctx.finite(g, "", "gravity")?,
        None => DEFAULT_GRAVITY,
    };
    if f.joint.is_empty() {
        return Err(FrontendError::new(
            file,
            (1, 1),
            "",
            "joint",
            "the table has no [[joint]] rows",
        ));
    }
    let mut seen: BTreeMap<String, u32> = BTreeMap::new();
    let mut rows = Vec::with_capacity(f.joint.len());
    for r in &f.joint {
        let name_span = r.get_ref().name.span();
        let name = r.get_ref().name.get_ref();
        if let Some(line) = seen.get(name) {
            return Err(ctx.err(
                name_span,
                &format!("joint \"{name}\""),
                "name",
                format!("duplicate joint name (first defined at line {line})"),
            ));
        }
        seen.insert(name.clone(), line_col(text, name_span.start).0);
        rows.push(row(&ctx, r)?);
    }

    let mut bodies = Vec::with_capacity(rows.len());
    // Pose, in the previous body frame, of the previous DH link frame
    // (standard convention only).
    let mut post = Transform::IDENTITY;
    for (i, r) in rows.into_iter().enumerate() {
        let (origin, inertia) = match convention {
            Convention::Standard => {
                let link_post = tx(r.a).compose(&Transform::from_rotation(rot_x(r.alpha)));
                let origin = post.compose(&r.screw);
                let inertia = r.inertia.transformed(&link_post);
                post = link_post;
                (origin, inertia)
            }
            Convention::Modified => {
                let origin = Transform::from_rotation(rot_x(r.alpha))
                    .compose(&tx(r.a))
                    .compose(&r.screw);
                (origin, r.inertia)
            }
        };
        bodies.push(Body {
            name: r.name.clone(),
            parent: i.checked_sub(1),
            joint: Joint {
                name: r.name,
                kind: r.kind,
                axis: [0.0, 0.0, 1.0],
                origin,
                limits: r.limits,
                damping: 0.0,
                friction: 0.0,
                mimic: None,
            },
            inertia,
            frames: Vec::new(),
        });
    }
    let name = match &f.name {
        Some(n) => n.get_ref().clone(),
        None => {
            let base = file.rsplit(['/', '\\']).next().unwrap_or(file);
            base.strip_suffix(".dh.toml")
                .or_else(|| base.strip_suffix(".toml"))
                .unwrap_or(base)
                .to_owned()
        }
    };
    RigidBodyTree::new(name, bodies, gravity)
        .map_err(|e| FrontendError::new(file, (1, 1), "", "", e.message))
}
