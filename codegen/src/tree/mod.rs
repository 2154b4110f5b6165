//! Validated fixed-base kinematic trees.
//!
//! A [`RigidBodyTree`] is what every frontend (URDF, DH) produces and what
//! the symbolic and numeric dynamics consume. Fixed joints are already
//! merged away: every [`Body`] is driven by exactly one movable [`Joint`],
//! body `i` drives coordinate `i`, and a body's parent always has a smaller
//! index (depth-first order from the root, children in file order).

mod builder;
mod inertia;
mod load;
mod model;
mod transform;

pub use builder::{JointSpec, JointSpecKind, LinkSpec, TreeBuilder};
pub use inertia::Inertia;
pub use load::load_description;
pub use model::{
    narrow_by_mimic, Body, FixedFrame, Joint, JointKind, Mimic, RigidBodyTree, TreeError,
    DEFAULT_GRAVITY,
};
pub use transform::{
    mat3_mul, mat3_transpose, mat3_vec, rot_x, rot_y, rot_z, rpy_to_matrix, Mat3, Transform, Vec3,
};
