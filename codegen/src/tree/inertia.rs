//! Rigid-body inertia: mass, centre of mass, rotational inertia about the
//! centre of mass.

use super::transform::{mat3_mul, mat3_transpose, Mat3, Transform, Vec3};

/// Inertial parameters of one rigid body, expressed in some body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass in kg (≥ 0).
    pub mass: f64,
    /// Centre of mass in the body frame, in m.
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, axes of the body frame,
    /// in kg m² (symmetric, row-major).
    pub inertia: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// A massless body with no rotational inertia.
    pub fn zero() -> Self {
        Inertia {
            mass: 0.0,
            com: [0.0; 3],
            inertia: [[0.0; 3]; 3],
        }
    }

    /// Builds an inertia from `[ixx, iyy, izz, ixy, ixz, iyz]` (about the COM).
    pub fn from_components(mass: f64, com: Vec3, [ixx, iyy, izz, ixy, ixz, iyz]: [f64; 6]) -> Self {
        Inertia {
            mass,
            com,
            inertia: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
        }
    }

    /// The same body expressed in another frame: `t` maps coordinates of the
    /// current frame to coordinates of the new frame (the current frame's
    /// pose in the new one).
    pub fn transformed(&self, t: &Transform) -> Inertia {
        let r = &t.rotation;
        Inertia {
            mass: self.mass,
            com: t.transform_point(&self.com),
            inertia: mat3_mul(&mat3_mul(r, &self.inertia), &mat3_transpose(r)),
        }
    }

    /// The composite of two bodies expressed in the same frame
    /// (parallel-axis theorem about the common centre of mass).
    pub fn combined(&self, other: &Inertia) -> Inertia {
        let mass = self.mass + other.mass;
        let com = if mass > 0.0 {
            let mut c = [0.0; 3];
            for (k, ck) in c.iter_mut().enumerate() {
                *ck = (self.mass * self.com[k] + other.mass * other.com[k]) / mass;
            }
            c
        } else {
            [0.0; 3]
        };
        let mut inertia = [[0.0; 3]; 3];
        for part in [self, other] {
            let d = [
                part.com[0] - com[0],
                part.com[1] - com[1],
                part.com[2] - com[2],
            ];
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            for (r, row) in inertia.iter_mut().enumerate() {
                for (c, cell) in row.iter_mut().enumerate() {
                    let delta = if r == c { 1.0 } else { 0.0 };
                    *cell += part.inertia[r][c] + part.mass * (dd * delta - d[r] * d[c]);
                }
            }
        }
        Inertia { mass, com, inertia }
    }

    /// Principal moments (eigenvalues of the rotational inertia), ascending.
    pub fn principal_moments(&self) -> [f64; 3] {
        let m = nalgebra::Matrix3::from_fn(|r, c| 0.5 * (self.inertia[r][c] + self.inertia[c][r]));
        let mut ev: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        ev.sort_by(f64::total_cmp);
        [ev[0], ev[1], ev[2]]
    }

    /// Checks what the dynamics needs: finite numbers, mass ≥ 0, and a symmetric
    /// positive-semidefinite rotational inertia (small relative tolerance), so that every
    /// body adds a positive-semidefinite term to M(q).
    ///
    /// The triangle inequality of the principal moments, which a body of non-negative
    /// density satisfies, is not required: the URDF specification does not ask for it,
    /// and published descriptions break it (placeholder tensors such as every entry 1e-6
    /// on links fixed to the base, camera and finger links of CAD exports). Such tensors
    /// are used as given, as other readers of the files use them.
    pub fn validate(&self) -> Result<(), String> {
        if !self.mass.is_finite() {
            return Err(format!("mass must be finite, got {}", self.mass));
        }
        if self.mass < 0.0 {
            return Err(format!("mass must be non-negative, got {}", self.mass));
        }
        if !self.com.iter().all(|x| x.is_finite()) {
            return Err("centre of mass must be finite".to_owned());
        }
        if !self.inertia.iter().flatten().all(|x| x.is_finite()) {
            return Err("inertia tensor entries must be finite".to_owned());
        }
        let scale = self
            .inertia
            .iter()
            .flatten()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        let tol = 1e-9 * scale + 1e-12;
        for r in 0..3 {
            for c in 0..r {
                if (self.inertia[r][c] - self.inertia[c][r]).abs() > tol {
                    return Err("inertia tensor must be symmetric".to_owned());
                }
            }
        }
        let [a, b, c] = self.principal_moments();
        let tol = 1e-6 * (a.abs() + b.abs() + c.abs()) + 1e-12;
        if a < -tol {
            return Err(format!(
                "inertia tensor is not positive semidefinite (principal moments {a:.6e}, {b:.6e}, {c:.6e})"
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::transform::rot_z;

    #[test]
    fn combine_point_masses() {
        let a = Inertia::from_components(1.0, [1.0, 0.0, 0.0], [0.0; 6]);
        let b = Inertia::from_components(1.0, [-1.0, 0.0, 0.0], [0.0; 6]);
        let c = a.combined(&b);
        assert_eq!(c.mass, 2.0);
        assert_eq!(c.com, [0.0; 3]);
        assert!((c.inertia[1][1] - 2.0).abs() < 1e-15);
        assert!((c.inertia[2][2] - 2.0).abs() < 1e-15);
        assert!(c.inertia[0][0].abs() < 1e-15);
    }

    #[test]
    fn rotate_diagonal() {
        let a = Inertia::from_components(1.0, [1.0, 0.0, 0.0], [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]);
        let t = Transform::from_rotation(rot_z(std::f64::consts::FRAC_PI_2));
        let b = a.transformed(&t);
        assert!((b.com[1] - 1.0).abs() < 1e-15);
        assert!((b.inertia[0][0] - 2.0).abs() < 1e-15);
        assert!((b.inertia[1][1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn validation() {
        assert!(
            Inertia::from_components(1.0, [0.0; 3], [1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
                .validate()
                .is_ok()
        );
        assert!(Inertia::from_components(-1.0, [0.0; 3], [0.0; 6])
            .validate()
            .is_err());
        // Principal moments 1 + 1 < 3 break the triangle inequality: accepted as given.
        assert!(
            Inertia::from_components(1.0, [0.0; 3], [1.0, 1.0, 3.0, 0.0, 0.0, 0.0])
                .validate()
                .is_ok()
        );
        // Every entry 1e-6 (rank one, an eigenvalue of −2e-22 by round-off): accepted.
        assert!(Inertia::from_components(1.0, [0.0; 3], [1e-6; 6])
            .validate()
            .is_ok());
        assert!(
            Inertia::from_components(1.0, [0.0; 3], [-1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
                .validate()
                .is_err()
        );
        assert!(Inertia::from_components(f64::NAN, [0.0; 3], [0.0; 6])
            .validate()
            .is_err());
    }
}
