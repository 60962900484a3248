//! The dense route's assembly of a point: the partitioned blocks A = M_r'r',
//! B = M_r'e, M_ee and K_ee (flat column-major buffers), the elements no
//! target touches scattered once ([`Assembly::new`]); per point
//! ([`Assembly::assemble`]) a copy of them, each swept element updated from
//! its terms where that is proved valid over the sweep (`dense_update.rs`),
//! rebuilt, checked and written over the copy otherwise.

use super::dense_update::{Bounds, Dims, Flat, Update};
use super::kernels::{cholesky_in_place, lower_inverse};
use super::layout::{scatter, scatter_with, Expansion, Place};
use crate::condense::{Condensed, MASSLESS_TOL};
use crate::description::Description;
use crate::elements::{element_blocks_at, ElementBlocks};
use crate::error::Result;
use nalgebra::DMatrix;

/// A swept element: its place, base blocks and base condensation.
#[derive(Debug, Clone)]
struct Swept {
    j: usize,
    path: String,
    place: Place,
    base_m: DMatrix<f64>,
    base_k: DMatrix<f64>,
    base: Condensed,
    /// When the base condensation only reorders the raw coordinates
    /// (mechanisms first, nothing massless): the raw coordinate of each
    /// condensed one.
    order: Option<Vec<usize>>,
    /// The base condensation's expansion (tracked shapes).
    base_expand: Expansion,
    /// The update from terms, when proved valid over the sweep (its
    /// constant part is in the constant blocks); `None`: rebuilt per point.
    update: Option<Update>,
}

/// Raw coordinate of each condensed one, when `expand` is a permutation.
fn permutation(expand: &DMatrix<f64>) -> Option<Vec<usize>> {
    if expand.nrows() != expand.ncols() {
        return None;
    }
    (0..expand.ncols())
        .map(|c| {
            let col = expand.column(c);
            let one = col.iter().position(|&v| v == 1.0)?;
            col.iter().enumerate().all(|(i, &v)| i == one || v == 0.0).then_some(one)
        })
        .collect()
}

/// Whether the mass matrix surely has no combination the condensation would
/// call massless (no eigenvalue ≤ [`MASSLESS_TOL`] of the largest): λ_min ≥
/// 1/‖L⁻¹‖²_F and λ_max ≤ tr M bound them without an eigen-decomposition.
fn surely_massive(m: &DMatrix<f64>, l: &mut Vec<f64>, inv: &mut Vec<f64>, rdiag: &mut Vec<f64>) -> bool {
    let n = m.nrows();
    l.clear();
    l.extend_from_slice(m.as_slice());
    rdiag.resize(n, 0.0);
    if !cholesky_in_place(l, n, rdiag) {
        return false;
    }
    inv.resize(n * n, 0.0);
    lower_inverse(l, rdiag, n, inv);
    let inv2: f64 = inv.iter().map(|v| v * v).sum();
    let trace: f64 = (0..n).map(|i| m[(i, i)]).sum();
    1.0 / inv2 > MASSLESS_TOL * trace
}

/// [`scatter`] of an element whose condensation reorders its raw coordinates:
/// condensed coordinate c is raw coordinate `order[c]` (M_ee and K_ee
/// symmetrised, as a condensation gives them).
#[allow(clippy::too_many_arguments)]
fn scatter_reordered(
    p: &Place,
    nr: usize,
    d: usize,
    n: usize,
    blocks: &ElementBlocks,
    order: &[usize],
    a: &mut [f64],
    b: &mut [f64],
    m: &mut [f64],
    k: &mut [f64],
) {
    fn sym<'a>(x: &'a DMatrix<f64>, order: &'a [usize]) -> impl Fn(usize, usize) -> f64 + 'a {
        move |r, c| 0.5 * (x[(order[r], order[c])] + x[(order[c], order[r])])
    }
    let re = |r: usize, c: usize| blocks.m_re[(r, order[c])];
    scatter_with(p, nr, d, n, &blocks.m_rr, (re, sym(&blocks.m_ee, order), sym(&blocks.k_ee, order)), a, b, m, k);
}

/// The sweep-constant part of the assembly.
#[derive(Debug, Clone)]
pub(super) struct Assembly {
    pub(super) nr: usize,
    /// Size of r' (rigid + mechanisms) and of the elastic set.
    pub(super) d: usize,
    pub(super) n: usize,
    pub(super) n_raw: usize,
    /// A, B, M_ee, K_ee with the constant elements in place (column-major).
    a0: Vec<f64>,
    b0: Vec<f64>,
    m0: Vec<f64>,
    k0: Vec<f64>,
    /// K_ee's diagonal blocks (elastic offset, size), one per element.
    pub(super) k_blocks: Vec<(usize, usize)>,
    swept: Vec<Swept>,
    /// Raw-coordinate expansion of the constant elements (tracked shapes).
    fixed_expand: Vec<(Place, Expansion)>,
}

/// A point's assembled blocks and the assembly's scratch, allocated once per
/// worker.
#[derive(Debug, Clone, Default)]
pub(super) struct AssemblyWork {
    /// A (d × d), B (d × n), M_ee and K_ee (n × n) of the point.
    pub(super) a: Vec<f64>,
    pub(super) b: Vec<f64>,
    pub(super) m: Vec<f64>,
    pub(super) k: Vec<f64>,
    /// An element mass matrix's factor, its diagonal's reciprocals and its
    /// inverse ([`surely_massive`]).
    scratch: Vec<f64>,
    scratch_rdiag: Vec<f64>,
    scratch_inv: Vec<f64>,
    /// Each swept element's expansion when it is not its base one (tracked
    /// shapes), and its M_re in condensed coordinates when the base one is.
    expand: Vec<Option<Expansion>>,
    re: Vec<DMatrix<f64>>,
}

impl Assembly {
    /// The assembly of a sweep: `cached[j]` is element j condensed (constant)
    /// or `None` (swept), `base_swept[j]` a swept element's base blocks and
    /// condensation, `bounds` the box of the swept values.
    pub(super) fn new(
        desc: &Description,
        cached: &[Option<Condensed>],
        base_swept: &[Option<super::BaseElement>],
        bounds: &Bounds<'_>,
    ) -> Self {
        let nr = desc.translation.n_rigid();
        let condensed = |j: usize| cached[j].as_ref().or(base_swept[j].as_ref().map(|b| &b.2));
        let (mut om, mut oe, mut raw) = (nr, 0, 0);
        let mut places = Vec::new();
        for j in 0..cached.len() {
            let c = condensed(j).expect("every element is either cached or swept");
            let (nm, ne) = (c.n_mech, c.n_coords() - c.n_mech);
            places.push(Place { om, nm, oe, ne, raw, n_raw: c.expand.nrows() });
            om += nm;
            oe += ne;
            raw += c.expand.nrows();
        }
        let (d, n) = (om, oe);
        let (mut a0, mut b0, mut m0, mut k0) = (vec![0.0; d * d], vec![0.0; d * n], vec![0.0; n * n], vec![0.0; n * n]);
        let mut swept = Vec::new();
        let mut fixed_expand = Vec::new();
        for (j, p) in places.iter().enumerate() {
            match (&cached[j], &base_swept[j]) {
                (Some(c), _) => {
                    scatter(p, nr, d, n, (&c.m_rr, &c.m_re, &c.m_ee, &c.k_ee), &mut a0, &mut b0, &mut m0, &mut k0);
                    fixed_expand.push((*p, Expansion::of(&c.expand)));
                }
                (None, Some((m, k, c))) => {
                    let order = permutation(&c.expand).filter(|_| c.flexibility.is_none());
                    let flat = Flat { a: &mut a0, b: &mut b0, m: &mut m0, k: &mut k0 };
                    let update = Update::plan(desc, j, p, (c, order.as_deref()), bounds, Dims { nr, d, n }, flat);
                    swept.push(Swept {
                        j,
                        path: desc.path(j),
                        place: *p,
                        base_m: m.clone(),
                        base_k: k.clone(),
                        base: c.clone(),
                        order,
                        base_expand: Expansion::of(&c.expand),
                        update,
                    })
                }
                (None, None) => {}
            }
        }
        let k_blocks = places.iter().filter(|p| p.ne > 0).map(|p| (p.oe, p.ne)).collect();
        Assembly { nr, d, n, n_raw: raw, a0, b0, m0, k0, k_blocks, swept, fixed_expand }
    }

    /// Assemble the point `ws` (the swept values already set) into `w`'s
    /// blocks, with the swept elements' expansions when `shapes`. `Ok(false)`:
    /// a swept element's condensation changes its coordinate layout (the
    /// general route solves the point).
    ///
    /// # Errors
    /// Only those of building a swept element (a parameter out of its range).
    pub(super) fn assemble(&self, ws: &Description, w: &mut AssemblyWork, shapes: bool) -> Result<bool> {
        let (nr, d, n) = (self.nr, self.d, self.n);
        w.a.clone_from(&self.a0);
        w.b.clone_from(&self.b0);
        w.m.clone_from(&self.m0);
        w.k.clone_from(&self.k0);
        w.expand.resize(self.swept.len(), None);
        w.re.resize(self.swept.len(), DMatrix::zeros(0, 0));
        for (s, sw) in self.swept.iter().enumerate() {
            let terms = sw.update.as_ref();
            if let Some(u) = terms.filter(|u| u.proved) {
                u.apply(ws.element_params(sw.j), &mut w.a, &mut w.b, &mut w.m, &mut w.k);
                w.expand[s] = None;
                continue;
            }
            let blocks = element_blocks_at(ws, sw.j, &sw.path)?;
            let p = &sw.place;
            // Only the rigid couplings moved (a drive angle, a position): the
            // condensation depends on m_ee and k_ee alone.
            let rigid = super::same(&blocks.m_ee, &sw.base_m) && super::same(&blocks.k_ee, &sw.base_k);
            if rigid || Self::reorders(sw, &blocks, w) {
                w.expand[s] = None;
                if let Some(u) = terms {
                    // The base's condensation holds: the terms, as at a point of
                    // a proved sweep (a point's numbers do not depend on its grid).
                    u.apply(ws.element_params(sw.j), &mut w.a, &mut w.b, &mut w.m, &mut w.k);
                } else if rigid {
                    let re = &mut w.re[s];
                    if re.shape() != (6, sw.base.n_coords()) {
                        *re = DMatrix::zeros(6, sw.base.n_coords());
                    }
                    re.gemm(1.0, &blocks.m_re, &sw.base.expand, 0.0);
                    let c = &sw.base;
                    let (a, b, m, k) = (&mut w.a, &mut w.b, &mut w.m, &mut w.k);
                    scatter(p, nr, d, n, (&blocks.m_rr, re, &c.m_ee, &c.k_ee), a, b, m, k);
                } else {
                    let order = sw.order.as_deref().unwrap_or_default();
                    scatter_reordered(p, nr, d, n, &blocks, order, &mut w.a, &mut w.b, &mut w.m, &mut w.k);
                }
                continue;
            }
            let Some(c) = super::condense_for_modes(blocks, &sw.path).ok() else { return Ok(false) };
            if c.n_mech != p.nm || c.n_coords() - c.n_mech != p.ne || c.expand.nrows() != p.n_raw {
                return Ok(false);
            }
            if let Some(u) = terms.filter(|u| u.any_basis || c.expand == sw.base.expand) {
                u.apply(ws.element_params(sw.j), &mut w.a, &mut w.b, &mut w.m, &mut w.k);
                w.expand[s] = None;
                continue;
            }
            // The constant blocks hold the terms' constant rigid block.
            let m_rr = terms.map_or(c.m_rr, |u| c.m_rr - u.rigid);
            scatter(p, nr, d, n, (&m_rr, &c.m_re, &c.m_ee, &c.k_ee), &mut w.a, &mut w.b, &mut w.m, &mut w.k);
            w.expand[s] = shapes.then(|| Expansion::of(&c.expand));
        }
        Ok(true)
    }

    /// Whether a swept element whose m_ee or k_ee moved condenses, as the
    /// general route would condense it, to the base's reordering of its raw
    /// coordinates: nothing massless at the base and here (m_ee as the base's,
    /// or surely massive), the same coordinates free.
    fn reorders(sw: &Swept, blocks: &ElementBlocks, w: &mut AssemblyWork) -> bool {
        let Some(order) = &sw.order else { return false };
        let free = |i: usize| blocks.k_ee.row(i).iter().chain(blocks.k_ee.column(i).iter()).all(|&x| x == 0.0);
        let nm = sw.base.n_mech;
        order.iter().enumerate().all(|(c, &i)| free(i) == (c < nm))
            && (super::same(&blocks.m_ee, &sw.base_m)
                || surely_massive(&blocks.m_ee, &mut w.scratch, &mut w.scratch_inv, &mut w.scratch_rdiag))
    }

    /// The paths of the swept elements rebuilt (and checked) at every point.
    pub(super) fn rebuilt(&self) -> impl Iterator<Item = &str> {
        self.swept.iter().filter(|s| !s.update.as_ref().is_some_and(|u| u.proved)).map(|s| s.path.as_str())
    }

    /// Every element's place and raw-coordinate expansion at the point `w`
    /// holds: the constant elements', then the swept ones'.
    pub(super) fn expansions<'a>(&'a self, w: &'a AssemblyWork) -> impl Iterator<Item = (Place, &'a Expansion)> {
        let swept = self.swept.iter().zip(&w.expand).map(|(s, e)| (s.place, e.as_ref().unwrap_or(&s.base_expand)));
        self.fixed_expand.iter().map(|(p, e)| (*p, e)).chain(swept)
    }
}
