//! DH frontend: `*.dh.toml` Denavit–Hartenberg tables to a [`RigidBodyTree`].
//!
//! File format:
//!
//! ```toml
//! name = "arm"                 # optional; defaults to the file stem
//! convention = "standard"      # or "modified" (Craig)
//! gravity = [0.0, 0.0, -9.81]  # optional, in the base frame
//!
//! [[joint]]
//! name = "shoulder"
//! type = "revolute"            # or "prismatic"
//! a = 0.0
//! alpha = 1.5707963267948966
//! d = 0.0
//! theta = 0.0                  # optional constant part, default 0
//! offset = 0.0                 # optional, added to the joint variable, default 0
//! limits = [-3.0, 3.0]         # optional
//! mass = 1.0
//! com = [0.0, 0.0, 0.0]        # in the link's DH frame
//! inertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]  # ixx iyy izz ixy ixz iyz about the COM
//! ```
//!
//! Standard convention: `ᶦ⁻¹Tᵢ = Rz(θᵢ) Tz(dᵢ) Tx(aᵢ) Rx(αᵢ)`; modified
//! (Craig), where row `i` holds `a_{i-1}`, `α_{i-1}`:
//! `ᶦ⁻¹Tᵢ = Rx(αᵢ₋₁) Tx(aᵢ₋₁) Rz(θᵢ) Tz(dᵢ)`. For a revolute joint
//! `θᵢ = theta + offset + qᵢ`; for a prismatic one `dᵢ = d + offset + qᵢ`.
//! Every joint moves about (along) the z axis of its joint frame.

mod convert;
mod file;

use std::path::Path;

use crate::frontend_error::FrontendError;
use crate::tree::RigidBodyTree;

pub use convert::Convention;

/// Parses DH TOML text. `file` is used in error messages and, without a
/// `name` key, its stem (before `.dh.toml`) names the robot.
pub fn parse_dh(text: &str, file: &str) -> Result<RigidBodyTree, FrontendError> {
    let parsed = file::parse(text, file)?;
    if parsed.joint.len() > crate::limits::MAX_BODIES {
        let at = parsed.joint[crate::limits::MAX_BODIES].span().start;
        return Err(FrontendError::new(
            file,
            crate::frontend_error::line_col(text, at),
            "",
            "joint",
            format!(
                "{} joints, more than the limit of {}",
                parsed.joint.len(),
                crate::limits::MAX_BODIES
            ),
        ));
    }
    convert::to_tree(text, file, &parsed)
}

/// Reads and parses a `*.dh.toml` file; errors name the path as given.
pub fn load_dh(path: impl AsRef<Path>) -> Result<RigidBodyTree, FrontendError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| FrontendError::new(&file, (1, 1), "", "", format!("cannot read file: {e}")))?;
    parse_dh(&text, &file)
}
