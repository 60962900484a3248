//! The rigid centre body: mass m0 and inertia J0 about its own CoM (the origin).

use super::params::Reader;
use super::ElementBlocks;
use crate::error::Result;
use nalgebra::{DMatrix, Matrix3, Matrix6};

/// Rigid hub at the origin of the body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Hub {
    /// Mass m0 (kg).
    pub mass: f64,
    /// Inertia J0 about the hub CoM (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl Hub {
    /// Decode `[mass, inertia (9, row-major)]`.
    pub fn from_params(p: &[f64], path: &str) -> Result<Self> {
        Self::read(Reader::new(p, path))
    }

    /// [`Hub::from_params`] from a reader (checked or not).
    pub(crate) fn read(mut r: Reader<'_>) -> Result<Self> {
        let mass = r.positive("mass")?;
        let inertia = r.inertia("inertia", true)?;
        Ok(Hub { mass, inertia })
    }

    /// The hub adds J0 on θ and m0 on x, and no elastic coordinates.
    pub fn blocks(&self) -> ElementBlocks {
        let mut m_rr = Matrix6::zeros();
        m_rr.fixed_view_mut::<3, 3>(0, 0).copy_from(&((self.inertia + self.inertia.transpose()) * 0.5));
        m_rr.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * self.mass));
        ElementBlocks {
            m_rr,
            m_re: DMatrix::zeros(6, 0),
            m_ee: DMatrix::zeros(0, 0),
            k_ee: DMatrix::zeros(0, 0),
            flexibility: None,
        }
    }
}
