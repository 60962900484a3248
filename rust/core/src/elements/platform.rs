//! The paper's type-2 appendage (Fig. 3): a rigid body (antenna, docked module) on
//! a massless elastic link.
//!
//! Coordinates (q_x, q_y, φ_x, φ_y, φ_z) of the link tip in a link frame
//! (e_x, e_y, e_z = link axis): tip displacement u = q_x e_x + q_y e_y, tip
//! rotation φ. The link is an Euler–Bernoulli cantilever: per bending plane the
//! tip stiffness (EI/L³)[[12, ∓6L], [∓6L, 4L²]] (a rotation φ_y tilts the tip
//! towards +x, φ_x towards −y), torsion GJ/L. Bending is isotropic, so the choice
//! of e_x about e_z does not change any result.

use super::body::skew;
use super::params::Reader;
use super::{Body, ElementBlocks};
use crate::error::Result;
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// Rigid body on an elastic link.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    pub attach: Vector3<f64>,
    /// Link frame columns e_x, e_y, e_z (e_z the unit link axis).
    pub frame: Matrix3<f64>,
    /// Link length L (m).
    pub length: f64,
    /// Bending rigidity EI (N·m²).
    pub bending: f64,
    /// Torsional rigidity GJ (N·m²).
    pub torsion: f64,
    /// Tip body mass (kg).
    pub mass: f64,
    /// Tip body inertia about its CoM (kg·m²).
    pub inertia: Matrix3<f64>,
    /// Tip → body CoM (m).
    pub offset: Vector3<f64>,
}

/// A right-handed orthonormal frame whose third column is `ez`, chosen
/// deterministically from the coordinate axis least aligned with `ez`.
fn link_frame(ez: &Vector3<f64>) -> Matrix3<f64> {
    let i = ez.iamin();
    let mut c = Vector3::zeros();
    c[i] = 1.0;
    let ex = (c - ez * ez.dot(&c)).normalize();
    let ey = ez.cross(&ex);
    Matrix3::from_columns(&[ex, ey, *ez])
}

impl Platform {
    /// Decode `[attach, axis, length, bending, torsion, mass, inertia (9), offset]`.
    pub fn from_params(p: &[f64], path: &str) -> Result<Self> {
        Self::read(Reader::new(p, path))
    }

    /// [`Platform::from_params`] from a reader (checked or not).
    pub(crate) fn read(mut r: Reader<'_>) -> Result<Self> {
        let attach = r.vec3();
        let frame = link_frame(&r.unit("axis")?);
        let length = r.positive("length")?;
        let bending = r.non_negative("bending")?;
        let torsion = r.non_negative("torsion")?;
        let mass = r.positive("mass")?;
        let inertia = r.inertia("inertia", false)?;
        let offset = r.vec3();
        Ok(Platform { attach, frame, length, bending, torsion, mass, inertia, offset })
    }

    /// One rigid body at attach + L e_z + offset.
    pub fn blocks(&self) -> ElementBlocks {
        let ez = self.frame.column(2).into_owned();
        let turn = -skew(&self.offset) * self.frame; // φ × offset = −[offset]× φ
        let mut s = Matrix3xX::zeros(5);
        let mut r = Matrix3xX::zeros(5);
        s.column_mut(0).copy_from(&self.frame.column(0));
        s.column_mut(1).copy_from(&self.frame.column(1));
        s.view_mut((0, 2), (3, 3)).copy_from(&turn);
        r.view_mut((0, 2), (3, 3)).copy_from(&self.frame);
        let body = Body {
            rho: self.attach + ez * self.length + self.offset,
            mass: self.mass,
            inertia: (self.inertia + self.inertia.transpose()) * 0.5,
            s,
            r,
        };
        ElementBlocks::from_bodies(&[body], self.stiffness())
    }

    /// Cantilever tip stiffness over (q_x, q_y, φ_x, φ_y, φ_z).
    pub fn stiffness(&self) -> DMatrix<f64> {
        let (l, ei) = (self.length, self.bending);
        let c = ei / l.powi(3);
        let mut k = DMatrix::zeros(5, 5);
        for (q, phi, sign) in [(0usize, 3usize, -1.0), (1, 2, 1.0)] {
            k[(q, q)] = 12.0 * c;
            k[(q, phi)] = sign * 6.0 * l * c;
            k[(phi, q)] = sign * 6.0 * l * c;
            k[(phi, phi)] = 4.0 * l * l * c;
        }
        k[(4, 4)] = self.torsion / l;
        k
    }
}
