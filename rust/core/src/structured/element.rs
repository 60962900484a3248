//! Hub-fixed (constrained, cantilever) modes of one element, and their cache.
//!
//! After condensation an element has coordinates c = [mechanisms, elastic]. Its
//! constrained modes solve K_e ψ = ω_c² M_e ψ over the elastic block with the hub
//! (and the mechanisms) held fixed, ΨᵀM_eΨ = I, ΨᵀK_eΨ = Λ_c. In these
//! coordinates the element hands the structured solver its poles Λ_c and its
//! participation P = M_r'e Ψ in the extended rigid set r' = (θ, x, mechanisms).

use crate::condense::condense;
use crate::constrained::constrained_modes;
use crate::description::{Description, ElementKind};
use crate::elements::element_blocks;
use crate::error::{CoreError, Result};
use nalgebra::{DMatrix, Matrix6};
use std::collections::HashMap;
use std::sync::Arc;

/// One element in hybrid coordinates: rigid blocks, mechanism blocks and its
/// mass-normalised constrained modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementModes {
    /// The element's contribution to the rigid mass [θ, x] (6 × 6).
    pub m_rr: Matrix6<f64>,
    /// Number of zero-stiffness mechanism coordinates.
    pub n_mech: usize,
    /// Rigid–mechanism mass coupling (6 × n_mech).
    pub m_rm: DMatrix<f64>,
    /// Mechanism mass (n_mech × n_mech).
    pub m_mm: DMatrix<f64>,
    /// Constrained eigenvalues ω_c² (rad²/s²), ascending, all > 0.
    pub lambda: Vec<f64>,
    /// Participation of the constrained modes in [θ, x]: M_re Ψ (6 × n_el).
    pub p_rigid: DMatrix<f64>,
    /// Participation in the element's mechanisms: M_me Ψ (n_mech × n_el).
    pub p_mech: DMatrix<f64>,
    /// Constrained modes over the element's raw coordinates (n_raw × n_el).
    pub raw_modes: DMatrix<f64>,
    /// Mechanism coordinates over the raw coordinates (n_raw × n_mech).
    pub raw_mech: DMatrix<f64>,
}

impl ElementModes {
    /// Number of elastic (constrained-mode) coordinates.
    pub fn n_elastic(&self) -> usize {
        self.lambda.len()
    }

    /// Condense element `j` of `desc` and solve its constrained modes.
    pub fn build(desc: &Description, j: usize) -> Result<Self> {
        let path = desc.path(j);
        let c = condense(element_blocks(desc, j)?, &path)?;
        let (nm, nc) = (c.n_mech, c.n_coords());
        let ne = nc - nm;
        let (lambda, psi) = if ne > 0 {
            let m_e = c.m_ee.view((nm, nm), (ne, ne)).into_owned();
            let k_e = c.k_ee.view((nm, nm), (ne, ne)).into_owned();
            constrained_modes(&m_e, &k_e, c.flexibility.as_ref(), &path)?
        } else {
            (Vec::new(), DMatrix::zeros(0, 0))
        };
        if let Some(&bad) = lambda.iter().find(|&&l| !(l > 0.0)) {
            return Err(CoreError::NotPositiveDefinite {
                what: format!("{path}: elastic stiffness (constrained ω² = {bad:.3e})"),
            });
        }
        let n_raw = c.expand.nrows();
        let (raw_modes, raw_mech) = if n_raw > 0 {
            (c.expand.columns(nm, ne) * &psi, c.expand.columns(0, nm).into_owned())
        } else {
            (DMatrix::zeros(0, ne), DMatrix::zeros(0, nm))
        };
        Ok(ElementModes {
            m_rr: c.m_rr,
            n_mech: nm,
            m_rm: c.m_re.columns(0, nm).into_owned(),
            m_mm: c.m_ee.view((0, 0), (nm, nm)).into_owned(),
            p_rigid: c.m_re.columns(nm, ne) * &psi,
            p_mech: c.m_ee.view((0, nm), (nm, ne)) * &psi,
            lambda,
            raw_modes,
            raw_mech,
        })
    }
}

/// Entries kept before the cache starts over (a long sweep of one element
/// would otherwise grow it without bound).
pub const CACHE_CAPACITY: usize = 4096;

/// Constrained modes keyed by (element kind, exact parameter slice): in a sweep
/// only the elements whose parameters change are solved again.
#[derive(Debug, Default, Clone)]
pub struct ElementCache {
    map: HashMap<(ElementKind, Vec<u64>), Arc<ElementModes>>,
    /// The parameter bits of the key being looked up, reused across lookups that hit.
    bits: Vec<u64>,
    hits: usize,
    misses: usize,
}

impl ElementCache {
    /// An empty cache. Keep one per thread of a sweep.
    pub fn new() -> Self {
        Self::default()
    }

    /// The constrained modes of element `j`, solved once per distinct parameter slice.
    pub fn modes(&mut self, desc: &Description, j: usize) -> Result<Arc<ElementModes>> {
        let mut bits = std::mem::take(&mut self.bits);
        bits.clear();
        bits.extend(desc.element_params(j).iter().map(|v| v.to_bits()));
        let key = (desc.kinds()[j], bits);
        if let Some(m) = self.map.get(&key) {
            self.hits += 1;
            let m = Arc::clone(m);
            self.bits = key.1;
            return Ok(m);
        }
        self.misses += 1;
        let modes = Arc::new(ElementModes::build(desc, j)?);
        if self.map.len() >= CACHE_CAPACITY {
            self.map.clear();
        }
        self.map.insert(key, Arc::clone(&modes));
        Ok(modes)
    }

    /// (hits, misses) since the cache was made.
    pub fn stats(&self) -> (usize, usize) {
        (self.hits, self.misses)
    }

    /// Number of cached elements.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    /// Whether nothing is cached.
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }
}
