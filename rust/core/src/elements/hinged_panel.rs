//! A rigid panel on a torsion-spring hinge (what Basilisk calls a hinged rigid
//! body): one coordinate β, the rotation about the hinge axis.

use super::params::Reader;
use super::{Body, ElementBlocks};
use crate::error::Result;
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// Rigid body hinged to the hub.
#[derive(Debug, Clone, PartialEq)]
pub struct HingedPanel {
    /// Hinge point (m).
    pub hinge: Vector3<f64>,
    /// Unit hinge axis h.
    pub axis: Vector3<f64>,
    /// Hinge → CoM (m).
    pub arm: Vector3<f64>,
    /// Mass (kg).
    pub mass: f64,
    /// Inertia about the panel CoM (kg·m²).
    pub inertia: Matrix3<f64>,
    /// Torsional hinge stiffness c (N·m/rad); 0 makes a free mechanism.
    pub stiffness: f64,
}

impl HingedPanel {
    /// Decode `[hinge (3), hinge_axis (3), arm (3), mass, inertia (9), stiffness]`.
    pub fn from_params(p: &[f64], path: &str) -> Result<Self> {
        Self::read(Reader::new(p, path))
    }

    /// [`HingedPanel::from_params`] from a reader (checked or not).
    pub(crate) fn read(mut r: Reader<'_>) -> Result<Self> {
        let hinge = r.vec3();
        let axis = r.unit("hinge_axis")?;
        let arm = r.vec3();
        let mass = r.positive("mass")?;
        let inertia = r.inertia("inertia", false)?;
        let stiffness = r.non_negative("stiffness")?;
        Ok(HingedPanel { hinge, axis, arm, mass, inertia, stiffness })
    }

    /// A rotation β about h moves the CoM by (h × d) β and turns the body by h β.
    pub fn blocks(&self) -> ElementBlocks {
        let body = Body {
            rho: self.hinge + self.arm,
            mass: self.mass,
            inertia: (self.inertia + self.inertia.transpose()) * 0.5,
            s: Matrix3xX::from_column_slice(self.axis.cross(&self.arm).as_slice()),
            r: Matrix3xX::from_column_slice(self.axis.as_slice()),
        };
        ElementBlocks::from_bodies(&[body], DMatrix::from_element(1, 1, self.stiffness))
    }
}
