//! Elements hand the assembler their own mass and stiffness blocks.
//!
//! Every element is built from its parameter slice (layout in
//! [`crate::description`]) and returns [`ElementBlocks`] over the generalized
//! coordinates [θ (3), x (3), q_e (its own n_e)]. Elastic coordinates of different
//! elements never share a mass or stiffness entry: appendages couple only through
//! the hub's six rigid coordinates. The structured solver relies on that.

pub mod beam;
mod body;
pub mod hinged_panel;
pub mod hub;
pub mod modal_appendage;
pub mod params;
pub mod platform;
pub mod slots;
pub mod solar_panel;

pub use body::Body;

use crate::description::{Description, ElementKind};
use crate::error::Result;
use nalgebra::{DMatrix, Matrix6};

/// One element's contribution to the Lagrange model A q̈ + B q = C Γ.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementBlocks {
    /// Mass coupling of the six rigid coordinates [θ, x] (kg·m², kg·m, kg).
    pub m_rr: Matrix6<f64>,
    /// Rigid–elastic mass coupling, 6 × n_e.
    pub m_re: DMatrix<f64>,
    /// Elastic mass, n_e × n_e.
    pub m_ee: DMatrix<f64>,
    /// Elastic stiffness, n_e × n_e (the element's potential energy Hessian).
    /// A coordinate no spring holds (a zero rigidity) has an exactly zero row
    /// and column, and the stiffness over the other coordinates is positive
    /// definite: that is how the condensation finds mechanisms, whatever the
    /// spread of the element's stiffnesses.
    pub k_ee: DMatrix<f64>,
    /// K_ee⁻¹ in closed form, from elements whose stiffness comes from a mesh
    /// (beams): the soft constrained modes are resolved from it; `None` for
    /// the others.
    pub flexibility: Option<DMatrix<f64>>,
}

impl ElementBlocks {
    /// Number of elastic coordinates.
    pub fn n_coords(&self) -> usize {
        self.m_ee.nrows()
    }

    /// Blocks of a set of rigid bodies moving with the element's coordinates,
    /// plus the element's stiffness: M = Σ m GᵀG + HᵀIH (docs/theory.rst section 1).
    pub fn from_bodies(bodies: &[Body], k_ee: DMatrix<f64>) -> Self {
        let n = k_ee.nrows();
        let mut m_rr = Matrix6::zeros();
        let mut m_re = DMatrix::zeros(6, n);
        let mut m_ee = DMatrix::zeros(n, n);
        for b in bodies {
            b.add_mass_to(&mut m_rr, &mut m_re, &mut m_ee);
        }
        ElementBlocks { m_rr, m_re, m_ee, k_ee, flexibility: None }
    }

    /// Σ cᵢ Xᵢ over blocks of one shape (no flexibility): the terms of a
    /// swept element's blocks.
    pub fn combination(parts: &[(f64, &ElementBlocks)]) -> Self {
        let (_, first) = parts[0];
        let n = first.n_coords();
        let mut out = ElementBlocks {
            m_rr: Matrix6::zeros(),
            m_re: DMatrix::zeros(6, n),
            m_ee: DMatrix::zeros(n, n),
            k_ee: DMatrix::zeros(n, n),
            flexibility: None,
        };
        for &(c, x) in parts {
            out.m_rr += x.m_rr * c;
            out.m_re += &x.m_re * c;
            out.m_ee += &x.m_ee * c;
            out.k_ee += &x.k_ee * c;
        }
        out
    }
}

/// Element `kind` from its parameters `p` without the range checks
/// ([`params::Reader::unchecked`]), for the kinds whose slots
/// [`slots::dependence`] describes (`None` for the others).
pub(crate) fn unchecked_blocks(kind: ElementKind, p: &[f64], path: &str) -> Option<ElementBlocks> {
    let r = params::Reader::unchecked(p, path);
    match kind {
        ElementKind::Hub => hub::Hub::read(r).ok().map(|e| e.blocks()),
        ElementKind::SolarPanel => solar_panel::SolarPanel::read(r).ok().map(|e| e.blocks()),
        ElementKind::Platform => platform::Platform::read(r).ok().map(|e| e.blocks()),
        ElementKind::HingedPanel => hinged_panel::HingedPanel::read(r).ok().map(|e| e.blocks()),
        ElementKind::Beam | ElementKind::ModalAppendage => None,
    }
}

/// Build element `j` of a description.
///
/// # Errors
/// `InvalidParameter` for a value out of its range, and when a mass or
/// stiffness entry overflows double precision (finite parameters whose
/// products exceed ~1.8e308, e.g. a mass of 1e300 kg on a 1e5 m arm).
pub fn element_blocks(desc: &Description, j: usize) -> Result<ElementBlocks> {
    element_blocks_at(desc, j, &desc.path(j))
}

/// [`element_blocks`] with the element's path (`desc.path(j)`) given, so that a
/// sweep point that rebuilds it formats nothing.
///
/// # Errors
/// As [`element_blocks`].
pub fn element_blocks_at(desc: &Description, j: usize, path: &str) -> Result<ElementBlocks> {
    let blocks = build(desc, j, path)?;
    let mut entries = blocks.m_rr.iter().chain(&blocks.m_re).chain(&blocks.m_ee).chain(&blocks.k_ee);
    if entries.any(|x| !x.is_finite()) {
        return Err(crate::error::CoreError::invalid(
            path,
            "its mass or stiffness overflows double precision: a value is far outside any \
             physical range (check the units)",
        ));
    }
    Ok(blocks)
}

fn build(desc: &Description, j: usize, path: &str) -> Result<ElementBlocks> {
    let p = desc.element_params(j);
    match desc.kinds()[j] {
        ElementKind::Hub => hub::Hub::from_params(p, path).map(|e| e.blocks()),
        ElementKind::SolarPanel => solar_panel::SolarPanel::from_params(p, path).map(|e| e.blocks()),
        ElementKind::Platform => platform::Platform::from_params(p, path).map(|e| e.blocks()),
        ElementKind::HingedPanel => hinged_panel::HingedPanel::from_params(p, path).map(|e| e.blocks()),
        ElementKind::Beam => beam::Beam::from_params(p, path).map(|e| e.blocks()),
        ElementKind::ModalAppendage => modal_appendage::ModalAppendage::from_params(p, path).map(|e| e.blocks()),
    }
}
