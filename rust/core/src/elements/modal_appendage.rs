//! An appendage given by its cantilevered modes, as a finite-element tool exports
//! them (hybrid coordinates): m modal coordinates η on top of the rigid motion of
//! the attachment point.
//!
//! In the appendage frame (rows of `orientation` = its axes in the body frame, so
//! u_app = C u_body), with u = [v_P; ω] the attachment point's velocity and the
//! angular velocity, the kinetic energy is
//! ½ [u; η̇]ᵀ [[M_bb, Γ], [Γᵀ, I_m]] [u; η̇] and the potential ½ Σ ω_i² η_i², where
//! M_bb is the rigid mass matrix about P (mass m, CoM offset c, inertia I_c about
//! the CoM) and Γ (6 × m, rows Tx, Ty, Tz, Rx, Ry, Rz) the modal participation
//! factors Φᵀ M D of the mass-normalised cantilever modes. The hub drives u by
//! v_P = ẋ − [P]× θ̇, ω = θ̇, so with the 6 × 6 map T = [[C(−[P]×), C], [C, 0]]:
//! m_rr = Tᵀ M_bb T, m_re = Tᵀ Γ, m_ee = I, k_ee = diag(ω_i²).
//!
//! The residual mass M_bb − ΓΓᵀ (what the kept modes leave out) moves rigidly with
//! the hub; it must be positive semidefinite, or the modes claim more mass than
//! the appendage has.

use super::body::skew;
use super::params::{check_inertia, Reader};
use super::ElementBlocks;
use crate::error::{CoreError, Result};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, Matrix3, Matrix6};

/// Tolerance of the orthonormality check of `orientation`.
pub const ORIENTATION_TOL: f64 = 1e-6;
/// Relative tolerance of the residual-mass check (FE exports round their factors).
pub const RESIDUAL_TOL: f64 = 1e-6;

/// An FE-derived modal appendage.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalAppendage {
    /// Attachment point P in the body frame (m).
    pub attach: nalgebra::Vector3<f64>,
    /// C: rows are the appendage axes in the body frame.
    pub orientation: Matrix3<f64>,
    /// Rigid mass matrix about P in the appendage frame, over [T, R].
    pub rigid_mass: Matrix6<f64>,
    /// Cantilever frequencies ω_i (rad/s).
    pub omega: Vec<f64>,
    /// Γ, 6 × m, rows Tx, Ty, Tz, Rx, Ry, Rz (kg^½, kg^½·m).
    pub participation: DMatrix<f64>,
}

impl ModalAppendage {
    /// Decode `[attach (3), orientation (9), mass, center_of_mass (3), inertia (9),
    /// frequencies_hz (m), participation (6 m, row-major)]`.
    pub fn from_params(p: &[f64], path: &str) -> Result<Self> {
        let m = p.len().saturating_sub(25) / 7;
        if m == 0 || p.len() != 25 + 7 * m {
            return Err(CoreError::description(format!(
                "{path} needs 25 + 7 m parameters for m >= 1 modes, got {}",
                p.len()
            )));
        }
        let mut r = Reader::new(p, path);
        let attach = r.vec3();
        let orientation = r.mat3();
        let gram = orientation * orientation.transpose() - Matrix3::identity();
        if gram.amax() > ORIENTATION_TOL || orientation.determinant() <= 0.0 {
            return Err(r.error(
                "orientation",
                "must be a rotation matrix (orthonormal rows, determinant +1): \
                 its rows are the appendage's x, y, z axes in the body frame",
            ));
        }
        let mass = r.positive("mass")?;
        let c = r.vec3();
        let inertia = r.mat3();
        check_inertia(&inertia, &format!("{path}.inertia"), false)?;
        let inertia = (inertia + inertia.transpose()) * 0.5;
        let mut omega = Vec::with_capacity(m);
        for i in 0..m {
            let f = r.scalar();
            if !(f > 0.0) {
                return Err(r.error(
                    &format!("frequencies_hz[{i}]"),
                    format!("must be > 0 (cantilevered modes have no rigid motion), got {f}"),
                ));
            }
            omega.push(2.0 * std::f64::consts::PI * f);
        }
        let participation = DMatrix::from_row_slice(6, m, &p[25 + m..]);
        let cx = skew(&c);
        let mut rigid_mass = Matrix6::zeros();
        rigid_mass.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * mass));
        rigid_mass.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx * mass));
        rigid_mass.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * mass));
        rigid_mass.fixed_view_mut::<3, 3>(3, 3).copy_from(&(inertia - cx * cx * mass));
        let out = ModalAppendage { attach, orientation, rigid_mass, omega, participation };
        out.check_residual(path)?;
        Ok(out)
    }

    /// M_bb − ΓΓᵀ, the mass the kept modes leave on the hub (about P, appendage frame).
    pub fn residual_mass(&self) -> Matrix6<f64> {
        let g = &self.participation;
        let ggt = g * g.transpose();
        self.rigid_mass - Matrix6::from_fn(|r, c| ggt[(r, c)])
    }

    /// Reject participation factors whose effective mass exceeds the rigid mass,
    /// compared in the scaling of M_bb's diagonal (units kg and kg·m² alike).
    fn check_residual(&self, path: &str) -> Result<()> {
        let res = self.residual_mass();
        let d = self.rigid_mass.diagonal();
        let floor = d.max() * 1e-12;
        let scale = DMatrix::from_fn(6, 6, |r, c| res[(r, c)] / (d[r].max(floor) * d[c].max(floor)).sqrt());
        let (lam, vecs) = sym_eigen(&((&scale + scale.transpose()) * 0.5), &format!("{path}: residual mass"))?;
        if lam[0] < -RESIDUAL_TOL {
            let v = vecs.column(0);
            let worst = (0..6).max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs())).unwrap_or(0);
            let names = ["Tx", "Ty", "Tz", "Rx", "Ry", "Rz"];
            return Err(CoreError::invalid(
                format!("{path}.participation"),
                format!(
                    "the modes' effective mass exceeds the appendage's rigid mass (mostly along {}, \
                     by {:.3e} of it): check that the factors are about the attachment point, in the \
                     appendage frame, for mass-normalised modes, and that mass, center_of_mass and \
                     inertia describe the same appendage",
                    names[worst], -lam[0]
                ),
            ));
        }
        Ok(())
    }

    /// T: [θ, x] → [v_P, ω] in the appendage frame.
    fn drive(&self) -> Matrix6<f64> {
        let c = self.orientation;
        let mut t = Matrix6::zeros();
        t.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-c * skew(&self.attach)));
        t.fixed_view_mut::<3, 3>(0, 3).copy_from(&c);
        t.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
        t
    }

    /// Hybrid-coordinate blocks (module documentation).
    pub fn blocks(&self) -> ElementBlocks {
        let m = self.omega.len();
        let t = self.drive();
        let m_rr = t.transpose() * self.rigid_mass * t;
        let tt = DMatrix::from_fn(6, 6, |r, c| t[(c, r)]);
        ElementBlocks {
            m_rr: (m_rr + m_rr.transpose()) * 0.5,
            m_re: tt * &self.participation,
            m_ee: DMatrix::identity(m, m),
            k_ee: DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(m, self.omega.iter().map(|w| w * w))),
            flexibility: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(com: [f64; 3], participation: [f64; 6]) -> Vec<f64> {
        let mut p = vec![0.0, 1.0, 0.0];
        p.extend([0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        p.push(2.0);
        p.extend(com);
        p.extend([0.1, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.2]);
        p.push(0.5);
        p.extend(participation);
        p
    }

    #[test]
    fn a_rigid_appendage_adds_its_mass_properties_about_the_hub() {
        // No participation: the appendage is a rigid body at P + Cᵀ c.
        let a = ModalAppendage::from_params(&params([1.0, 0.0, 0.0], [0.0; 6]), "modal_appendage[0]").unwrap();
        let b = a.blocks();
        assert!((b.m_rr[(3, 3)] - 2.0).abs() < 1e-14);
        // CoM in the body frame: P + Cᵀ c = (0, 1, 0) + (0, 1, 0) = (0, 2, 0).
        // Inertia about z: I_c(about body z = app z) 0.2 + m·2² = 8.2.
        assert!((b.m_rr[(2, 2)] - 8.2).abs() < 1e-12);
        // First moment: m_rr[θ, x] = m [ρ]×ᵀ... check one entry: θz–x coupling = −m ρ_y.
        assert!((b.m_rr[(2, 3)] + 4.0).abs() < 1e-12);
        assert_eq!(b.k_ee[(0, 0)], (std::f64::consts::PI).powi(2));
    }

    #[test]
    fn too_much_effective_mass_is_rejected_with_its_direction() {
        // CoM at P: M_bb = diag(2, 2, 2, 0.1, 0.2, 0.2), so Ty may take up to √2.
        let at_p = [0.0; 3];
        let err = ModalAppendage::from_params(&params(at_p, [0.0, 1.5, 0.0, 0.0, 0.0, 0.0]), "ma").unwrap_err();
        let text = err.to_string();
        assert!(text.starts_with("ma.participation: the modes' effective mass exceeds"), "{text}");
        assert!(text.contains("along Ty"), "{text}");
        assert!(ModalAppendage::from_params(&params(at_p, [0.0, 1.4, 0.0, 0.0, 0.0, 0.0]), "ma").is_ok());
        // With the CoM 1 m off P, a translation Ty must come with a rotation Rz.
        let off = [1.0, 0.0, 0.0];
        assert!(ModalAppendage::from_params(&params(off, [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]), "ma").is_err());
        assert!(ModalAppendage::from_params(&params(off, [0.0, 1.0, 0.0, 0.0, 0.0, 1.0]), "ma").is_ok());
    }

    #[test]
    fn bad_orientation_and_frequency_are_named() {
        let mut p = params([0.0; 3], [0.0; 6]);
        p[3] = 2.0;
        let err = ModalAppendage::from_params(&p, "ma").unwrap_err().to_string();
        assert!(err.starts_with("ma.orientation: must be a rotation matrix"), "{err}");
        let mut p = params([0.0; 3], [0.0; 6]);
        p[25] = 0.0;
        let err = ModalAppendage::from_params(&p, "ma").unwrap_err().to_string();
        assert!(err.starts_with("ma.frequencies_hz[0]: must be > 0"), "{err}");
    }
}
