//! Assembly of the Lagrange model A q̈ + B q = C Γ (the paper's eq. 3) from the
//! elements' blocks, over [θ (3), x (3, free translation only), q].

use crate::condense::{condense, Condensed};
use crate::description::Description;
use crate::elements::{element_blocks, ElementBlocks};
use crate::error::Result;
use nalgebra::{DMatrix, Matrix6};

/// The assembled model: mass A, stiffness B, input C (torque on θ), and a label
/// per generalized coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct LagrangeModel {
    /// Number of rigid coordinates (6 free, 3 locked), first in the ordering.
    pub n_rigid: usize,
    pub mass: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// (n_rigid + n) × 3: hub torque enters the attitude equations only.
    pub input: DMatrix<f64>,
    pub labels: Vec<String>,
}

fn rigid_labels(n_rigid: usize) -> Vec<String> {
    ["theta_x", "theta_y", "theta_z", "x", "y", "z"][..n_rigid].iter().map(|s| s.to_string()).collect()
}

/// The four blocks every element (raw or condensed) hands the assembler.
pub trait Blocks {
    fn m_rr(&self) -> &Matrix6<f64>;
    fn m_re(&self) -> &DMatrix<f64>;
    fn m_ee(&self) -> &DMatrix<f64>;
    fn k_ee(&self) -> &DMatrix<f64>;
}

/// Both block types carry the four blocks as fields of the same names.
macro_rules! impl_blocks {
    ($($t:ty),*) => {$(
        impl Blocks for $t {
            fn m_rr(&self) -> &Matrix6<f64> {
                &self.m_rr
            }
            fn m_re(&self) -> &DMatrix<f64> {
                &self.m_re
            }
            fn m_ee(&self) -> &DMatrix<f64> {
                &self.m_ee
            }
            fn k_ee(&self) -> &DMatrix<f64> {
                &self.k_ee
            }
        }
    )*};
}
impl_blocks!(ElementBlocks, Condensed);

/// Scatter element blocks into global (M, K): rigid blocks add up, elastic
/// blocks sit on the diagonal, couplings in the rigid rows and columns.
fn scatter<B: Blocks>(n_rigid: usize, blocks: &[B]) -> (DMatrix<f64>, DMatrix<f64>) {
    let n: usize = n_rigid + blocks.iter().map(|b| b.m_ee().nrows()).sum::<usize>();
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut at = n_rigid;
    for b in blocks {
        let ne = b.m_ee().nrows();
        for c in 0..n_rigid {
            for r in 0..n_rigid {
                m[(r, c)] += b.m_rr()[(r, c)];
            }
        }
        let m_re = b.m_re().rows(0, n_rigid);
        m.view_mut((0, at), (n_rigid, ne)).copy_from(&m_re);
        m.view_mut((at, 0), (ne, n_rigid)).copy_from(&m_re.transpose());
        m.view_mut((at, at), (ne, ne)).copy_from(b.m_ee());
        k.view_mut((at, at), (ne, ne)).copy_from(b.k_ee());
        at += ne;
    }
    (m, k)
}

fn input_matrix(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, 3, |r, c| if r == c { 1.0 } else { 0.0 })
}

/// Build every element's blocks.
pub fn element_blocks_all(desc: &Description) -> Result<Vec<ElementBlocks>> {
    (0..desc.kinds().len()).map(|j| element_blocks(desc, j)).collect()
}

/// Condense every element (massless combinations removed, mechanisms first).
pub fn condensed_elements(desc: &Description) -> Result<Vec<Condensed>> {
    (0..desc.kinds().len()).map(|j| condense(element_blocks(desc, j)?, &desc.path(j))).collect()
}

/// The Lagrange model in the raw coordinates of the elements (massless
/// combinations included: its mass matrix is then singular, as the paper's is).
pub fn lagrange_model(desc: &Description) -> Result<LagrangeModel> {
    let n_rigid = desc.translation.n_rigid();
    let blocks = element_blocks_all(desc)?;
    let (mass, stiffness) = scatter(n_rigid, &blocks);
    let mut labels = rigid_labels(n_rigid);
    for (j, kind) in desc.kinds().iter().enumerate() {
        let prefix = desc.path(j);
        labels.extend(kind.coord_names(desc.element_params(j)).iter().map(|c| format!("{prefix}.{c}")));
    }
    let input = input_matrix(mass.nrows());
    Ok(LagrangeModel { n_rigid, mass, stiffness, input, labels })
}

/// The Lagrange model over condensed coordinates (positive definite mass).
pub fn condensed_model(desc: &Description) -> Result<LagrangeModel> {
    let n_rigid = desc.translation.n_rigid();
    let elems = condensed_elements(desc)?;
    let (mass, stiffness) = scatter(n_rigid, &elems);
    let mut labels = rigid_labels(n_rigid);
    for (j, e) in elems.iter().enumerate() {
        let prefix = desc.path(j);
        labels.extend((0..e.n_coords()).map(|i| format!("{prefix}.c{i}")));
    }
    let input = input_matrix(mass.nrows());
    Ok(LagrangeModel { n_rigid, mass, stiffness, input, labels })
}
