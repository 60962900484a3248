//! A swept element updated per point from terms computed once per sweep,
//! where its own code says how its blocks depend on the swept slots
//! ([`crate::elements::slots`]) and the sweep's box of values is proved to
//! keep every check passing and the condensation as at the base.
//!
//! The blocks are then X(v) = C + Σ_t f_t(v) D_t: for slots that enter
//! affinely (masses, inertias, stiffnesses) f_t = v_t, C the element with
//! the swept slots at zero and D_t = X(e_t) − X(0) with every affine slot of
//! the kind at zero (exact where a block is homogeneous in them: no rounding
//! of a constant part scaled by a large value); for a drive angle the
//! polynomial in (cos γ, sin γ). C and every D_t are condensed with the
//! base's condensation and scattered once into the partitioned blocks: a
//! point adds f_t D_t over the entries each term touches, and neither builds
//! the element nor checks, allocates or formats anything.

use super::layout::{scatter, Place};
use super::{Grid, Target};
use crate::condense::{Condensed, MASSLESS_TOL};
use crate::description::{Description, ElementKind};
use crate::elements::slots::{self, Blocks, Dependence};
use crate::elements::solar_panel::SolarPanel;
use crate::elements::{unchecked_blocks, ElementBlocks};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, Matrix6};

/// Most targets touching one element whose box is proved corner by corner
/// (2^8 corners); an element touched by more is rebuilt per point.
const MAX_BOX_DIMS: usize = 8;

/// The box of a sweep's values: each target's parameters and the range of
/// its finite values (a non-finite value fails at its point before the
/// assembly).
pub(super) struct Bounds<'a> {
    targets: &'a [Target],
    ranges: Vec<Option<(f64, f64)>>,
}

impl<'a> Bounds<'a> {
    pub(super) fn new(targets: &'a [Target], grid: &Grid) -> Self {
        let (Grid::Product(columns) | Grid::Points(columns)) = grid;
        let range = |c: &Vec<f64>| {
            let finite = c.iter().copied().filter(|v| v.is_finite());
            finite.fold(None, |r: Option<(f64, f64)>, v| Some(r.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v)))))
        };
        Bounds { targets, ranges: columns.iter().map(range).collect() }
    }

    /// Element `j`'s swept slots, and its parameters at every corner of the
    /// box of the targets that set them (`None`: no box).
    fn corners(&self, desc: &Description, j: usize) -> (Vec<usize>, Option<Vec<Vec<f64>>>) {
        let mut slots = Vec::new();
        let mut axes: Vec<Vec<(usize, f64)>> = Vec::new();
        let mut ranges = Vec::new();
        for (t, target) in self.targets.iter().enumerate() {
            let mine: Vec<(usize, f64)> = target
                .indices
                .iter()
                .zip(&target.scales)
                .filter_map(|(&i, &s)| desc.locate(i).filter(|l| l.0 == j).map(|l| (l.1, s)))
                .collect();
            if !mine.is_empty() {
                slots.extend(mine.iter().map(|m| m.0));
                axes.push(mine);
                ranges.push(self.ranges[t]);
            }
        }
        let Some(ranges) = ranges.into_iter().collect::<Option<Vec<_>>>().filter(|_| axes.len() <= MAX_BOX_DIMS) else {
            return (slots, None);
        };
        let base = desc.element_params(j);
        let corners = (0..1usize << axes.len())
            .map(|c| {
                let mut p = base.to_vec();
                for (a, (axis, (lo, hi))) in axes.iter().zip(&ranges).enumerate() {
                    let v = if c >> a & 1 == 0 { *lo } else { *hi };
                    axis.iter().for_each(|&(slot, scale)| p[slot] = scale * v);
                }
                p
            })
            .collect();
        (slots, Some(corners))
    }
}

/// How each term's coefficient follows from the element's parameters.
#[derive(Debug, Clone)]
enum Coefficients {
    /// Term t: the value of slot `slots[t]`.
    Linear(Vec<usize>),
    /// Terms cos γ, sin γ, cos²γ, cos γ sin γ, sin²γ of the drive angle in
    /// slot `.0` (degrees).
    Turn(usize),
}

/// One term's entries in the flat A, B, M_ee, K_ee (index, value).
#[derive(Debug, Clone, Default)]
struct Term {
    a: Vec<(usize, f64)>,
    b: Vec<(usize, f64)>,
    m: Vec<(usize, f64)>,
    k: Vec<(usize, f64)>,
}

/// A swept element's per-point update ([module documentation](self)).
#[derive(Debug, Clone)]
pub(super) struct Update {
    coefficients: Coefficients,
    terms: Vec<Term>,
    /// Whether the element's checks and condensation are proved over the
    /// sweep's box: no point needs them.
    pub(super) proved: bool,
    /// Whether the terms hold at a point whose own condensation has the
    /// base's layout in another basis (swept masses alone on a Guyan
    /// condensation); otherwise only where it is the base's.
    pub(super) any_basis: bool,
    /// The constant part's M_rr, in the constant blocks' rigid block.
    pub(super) rigid: Matrix6<f64>,
}

/// The flat blocks' sizes: r (rigid), r' and the elastic set.
#[derive(Debug, Clone, Copy)]
pub(super) struct Dims {
    pub(super) nr: usize,
    pub(super) d: usize,
    pub(super) n: usize,
}

/// The flat A, B, M_ee and K_ee.
pub(super) struct Flat<'a> {
    pub(super) a: &'a mut [f64],
    pub(super) b: &'a mut [f64],
    pub(super) m: &'a mut [f64],
    pub(super) k: &'a mut [f64],
}

impl Update {
    /// Add the element's terms at its parameters `p` to the blocks (the
    /// constant part is in them already).
    pub(super) fn apply(&self, p: &[f64], a: &mut [f64], b: &mut [f64], m: &mut [f64], k: &mut [f64]) {
        let add = |t: &Term, f: f64, a: &mut [f64], b: &mut [f64], m: &mut [f64], k: &mut [f64]| {
            for (dst, entries) in [(a, &t.a), (b, &t.b), (m, &t.m), (k, &t.k)] {
                for &(i, v) in entries {
                    dst[i] += f * v;
                }
            }
        };
        match &self.coefficients {
            Coefficients::Linear(slots) => {
                for (t, &s) in self.terms.iter().zip(slots) {
                    add(t, p[s], a, b, m, k);
                }
            }
            Coefficients::Turn(s) => {
                // As the builder: γ in radians, its cosine and sine.
                let g = p[*s].to_radians();
                let (c, sn) = (g.cos(), g.sin());
                for (t, f) in self.terms.iter().zip([c, sn, c * c, c * sn, sn * sn]) {
                    add(t, f, a, b, m, k);
                }
            }
        }
    }

    /// The update of swept element `j` at `place`, with its base
    /// condensation `base` (`order`: the raw coordinate of each condensed
    /// one when it only reorders them), over the box `bounds`; its constant
    /// part scattered into `flat`. `None` where a slot's dependence is not
    /// declared (or mixes a drive angle with other slots), a check is not
    /// proved over the box, or the condensation could change inside it: the
    /// element is then rebuilt and checked per point.
    pub(super) fn plan(
        desc: &Description,
        j: usize,
        place: &Place,
        (base, order): (&Condensed, Option<&[usize]>),
        bounds: &Bounds<'_>,
        dims: Dims,
        flat: Flat<'_>,
    ) -> Option<Self> {
        let kind = desc.kinds()[j];
        let (slots, corners) = bounds.corners(desc, j);
        let deps: Vec<Dependence> = slots.iter().map(|&s| slots::dependence(kind, s)).collect::<Option<_>>()?;
        let (touches, constant, raw, coefficients) = raw_terms(desc, j, &slots, &deps)?;
        if constant.n_coords() != base.expand.nrows() {
            return None;
        }
        let moves_condensation = touches.meets(Blocks::M_EE.union(Blocks::K_EE));
        // A Guyan condensation holds the terms for swept masses alone.
        let any_basis = order.is_none() && moves_condensation;
        if any_basis && !masses_only(kind, &slots, touches, base) {
            return None;
        }
        let corners = corners.filter(|c| slots::proved(kind, &slots, c));
        // Largest |coefficient| of each term over the box.
        let reach: Option<Vec<f64>> = corners.as_ref().map(|corners| match &coefficients {
            Coefficients::Linear(s) => {
                s.iter().map(|&s| corners.iter().fold(0.0f64, |r, p| r.max(p[s].abs()))).collect()
            }
            Coefficients::Turn(_) => vec![1.0; raw.len()],
        });
        let mut proved = corners.is_some();
        if let (Some(corners), Coefficients::Linear(swept), true) = (&corners, &coefficients, moves_condensation) {
            // The blocks at each corner (only affine slots touch m_ee and k_ee).
            let at = |p: &[f64]| {
                let parts: Vec<(f64, &ElementBlocks)> =
                    std::iter::once((1.0, &constant)).chain(swept.iter().map(|&s| p[s]).zip(&raw)).collect();
                ElementBlocks::combination(&parts)
            };
            let at_corners: Vec<ElementBlocks> = corners.iter().map(|p| at(p)).collect();
            proved = match order {
                Some(order) => same_condensation(base, order, &constant, &raw, &at_corners, touches),
                None => same_massless_part(base, &at(desc.element_params(j)), &at_corners),
            };
        }
        let t = &base.expand;
        let cond = |x: &ElementBlocks, fill: Option<&Condensed>| Condensed4::of(x, t, touches, fill);
        let c = cond(&constant, Some(base));
        let terms: Vec<Term> = raw.iter().map(|x| cond(x, None).entries(place, dims)).collect();
        // No entry can overflow at a point: |C| + Σ_t max|f_t| |D_t| bounded.
        if let Some(reach) = reach.filter(|_| proved) {
            let mut bound = Term::default();
            bound.extend_abs(&c.entries(place, dims), 1.0);
            for (term, r) in terms.iter().zip(&reach) {
                bound.extend_abs(term, *r);
            }
            proved = bound.lists().iter().all(|l| l.iter().all(|e| e.1 < f64::MAX / 4.0));
        }
        let Flat { a, b, m, k } = flat;
        scatter(place, dims.nr, dims.d, dims.n, (&c.m_rr, &c.m_re, &c.m_ee, &c.k_ee), a, b, m, k);
        Some(Update { coefficients, terms, proved, any_basis, rigid: c.m_rr })
    }
}

/// Element `j`'s raw terms for its swept `slots` (dependences `deps`): the
/// blocks they touch, the constant part C, each term's D_t and how its
/// coefficient follows from the parameters ([module documentation](self)).
fn raw_terms(
    desc: &Description,
    j: usize,
    slots: &[usize],
    deps: &[Dependence],
) -> Option<(Blocks, ElementBlocks, Vec<ElementBlocks>, Coefficients)> {
    let kind = desc.kinds()[j];
    let p0 = desc.element_params(j);
    let path = desc.path(j);
    if deps.contains(&Dependence::Turn) {
        if slots.len() != 1 || kind != ElementKind::SolarPanel {
            return None;
        }
        let mut at0 = p0.to_vec();
        at0[slots[0]] = 0.0;
        let [k, rest @ ..] = SolarPanel::from_params(&at0, &path).ok()?.drive_terms();
        return Some((Blocks::RIGID, k, rest.to_vec(), Coefficients::Turn(slots[0])));
    }
    let touches = deps.iter().fold(Blocks::default(), |acc, d| match d {
        Dependence::Linear { touches, .. } => acc.union(*touches),
        Dependence::Turn => acc,
    });
    let with = |zero: &dyn Fn(usize) -> bool, one: Option<usize>| {
        let p: Vec<f64> = (0..p0.len())
            .map(|s| {
                if Some(s) == one {
                    1.0
                } else if zero(s) {
                    0.0
                } else {
                    p0[s]
                }
            })
            .collect();
        unchecked_blocks(kind, &p, &path)
    };
    let constant = with(&|s| slots.contains(&s), None)?;
    let affine = |s: usize| matches!(slots::dependence(kind, s), Some(Dependence::Linear { .. }));
    let zero = with(&affine, None)?;
    let raw = slots
        .iter()
        .map(|&s| with(&affine, Some(s)).map(|x| ElementBlocks::combination(&[(1.0, &x), (-1.0, &zero)])))
        .collect::<Option<Vec<_>>>()?;
    Some((touches, constant, raw, Coefficients::Linear(slots.to_vec())))
}

/// Whether the base condensation (a reordering `order` of the raw
/// coordinates, mechanisms first) stays the element's condensation over
/// the box whose corners' blocks are `at_corners`: the same coordinates
/// free (each one's stiffness row identically zero, or its diagonal a sum
/// of non-negative terms positive at every corner), and nothing massless
/// (λ_min of m_ee is concave and λ_max convex in the affine values, so
/// min λ_min over the corners > 2 · [`MASSLESS_TOL`] · max λ_max bounds
/// their ratio inside).
fn same_condensation(
    base: &Condensed,
    order: &[usize],
    constant: &ElementBlocks,
    raw: &[ElementBlocks],
    at_corners: &[ElementBlocks],
    touches: Blocks,
) -> bool {
    let n_raw = constant.n_coords();
    if touches.meets(Blocks::K_EE) {
        for i in 0..n_raw {
            let zero_row = |k: &DMatrix<f64>| k.row(i).iter().chain(k.column(i).iter()).all(|&x| x == 0.0);
            let free = zero_row(&constant.k_ee) && raw.iter().all(|x| zero_row(&x.k_ee));
            let non_negative = constant.k_ee[(i, i)] >= 0.0 && raw.iter().all(|x| x.k_ee[(i, i)] >= 0.0);
            let held = non_negative && at_corners.iter().all(|x| x.k_ee[(i, i)] > 0.0);
            if !(free || held) {
                return false;
            }
            let base_free = order.iter().position(|&r| r == i).is_some_and(|c| c < base.n_mech);
            if free != base_free {
                return false;
            }
        }
    }
    if touches.meets(Blocks::M_EE) {
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for x in at_corners {
            let Ok((mu, _)) = sym_eigen(&x.m_ee, "mass matrix") else { return false };
            let (Some(&first), Some(&last)) = (mu.first(), mu.last()) else { return false };
            (lo, hi) = (lo.min(first), hi.max(last));
        }
        if !(lo > 2.0 * MASSLESS_TOL * hi) {
            return false;
        }
    }
    true
}

/// Whether the swept `slots` are masses alone (Gram terms SᵀS, checked
/// `> 0`, not touching K) of an element without closed-form flexibility.
fn masses_only(kind: ElementKind, slots: &[usize], touches: Blocks, base: &Condensed) -> bool {
    let masses = slots.iter().all(|&s| {
        matches!(
            slots::dependence(kind, s),
            Some(Dependence::Linear { touches: t, check: slots::Check::Positive }) if !t.meets(Blocks::K_EE)
        )
    });
    masses && !touches.meets(Blocks::K_EE) && base.flexibility.is_none()
}

/// Whether the base condensation T = Q − N Z (massless combinations N
/// following the massive ones Q through the stiffness, Guyan) stays valid
/// over the box, for swept masses alone: K and the free coordinates are as
/// at the base, and m_ee = C + Σ m_t D_t with D_t = SᵀS a Gram matrix and
/// every m_t > 0 (proved) has the null space of C ∩ ⋂ D_t's, the base's N.
/// Nothing else may become massless: λ_min of m_ee over the base's massive
/// eigenvectors is concave along the box, and above 2 · [`MASSLESS_TOL`] ·
/// max λ_max at the corners. The element's condensed blocks are then
/// TᵀX T in the base's coordinates (the general route's own T at the point
/// spans the same space: the same modes and shapes).
fn same_massless_part(base: &Condensed, at_base: &ElementBlocks, at_corners: &[ElementBlocks]) -> bool {
    let Ok((mu, v)) = sym_eigen(&at_base.m_ee, "mass matrix") else { return false };
    if mu.is_empty() {
        return false;
    }
    let (n, mu_max) = (mu.len(), mu[mu.len() - 1]);
    let n_null = mu.iter().take_while(|&&m| m <= MASSLESS_TOL * mu_max).count();
    if n - n_null != base.n_coords() {
        return false;
    }
    let q = v.columns(n_null, n - n_null);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for x in at_corners {
        let (Ok((all, _)), Ok((massive, _))) =
            (sym_eigen(&x.m_ee, "mass matrix"), sym_eigen(&(q.transpose() * &x.m_ee * q), "mass matrix"))
        else {
            return false;
        };
        let (Some(&first), Some(&last)) = (massive.first(), all.last()) else { return false };
        (lo, hi) = (lo.min(first), hi.max(last));
    }
    lo > 2.0 * MASSLESS_TOL * hi
}

/// An element's blocks in the base's condensed coordinates.
struct Condensed4 {
    m_rr: Matrix6<f64>,
    m_re: DMatrix<f64>,
    m_ee: DMatrix<f64>,
    k_ee: DMatrix<f64>,
}

impl Condensed4 {
    fn zeros(nc: usize) -> Self {
        Condensed4 {
            m_rr: Matrix6::zeros(),
            m_re: DMatrix::zeros(6, nc),
            m_ee: DMatrix::zeros(nc, nc),
            k_ee: DMatrix::zeros(nc, nc),
        }
    }

    /// The blocks `touches` of raw `x` condensed by T (M_re T, Tᵀ X T
    /// symmetrised, as the condensation forms them); the others `fill`'s, or
    /// zero.
    fn of(x: &ElementBlocks, t: &DMatrix<f64>, touches: Blocks, fill: Option<&Condensed>) -> Self {
        let mut out = Self::zeros(t.ncols());
        let sym = |y: &DMatrix<f64>| {
            let c = t.transpose() * y * t;
            (&c + c.transpose()) * 0.5
        };
        if touches.meets(Blocks::M_RR) {
            out.m_rr = x.m_rr;
        } else if let Some(f) = fill {
            out.m_rr = f.m_rr;
        }
        if touches.meets(Blocks::M_RE) {
            out.m_re = &x.m_re * t;
        } else if let Some(f) = fill {
            out.m_re.copy_from(&f.m_re);
        }
        if touches.meets(Blocks::M_EE) {
            out.m_ee = sym(&x.m_ee);
        } else if let Some(f) = fill {
            out.m_ee.copy_from(&f.m_ee);
        }
        if touches.meets(Blocks::K_EE) {
            out.k_ee = sym(&x.k_ee);
        } else if let Some(f) = fill {
            out.k_ee.copy_from(&f.k_ee);
        }
        out
    }

    /// The entries these blocks set in the flat blocks at `place`.
    fn entries(&self, place: &Place, dims: Dims) -> Term {
        let Dims { nr, d, n } = dims;
        let (mut a, mut b, mut m, mut k) = (vec![0.0; d * d], vec![0.0; d * n], vec![0.0; n * n], vec![0.0; n * n]);
        scatter(place, nr, d, n, (&self.m_rr, &self.m_re, &self.m_ee, &self.k_ee), &mut a, &mut b, &mut m, &mut k);
        let nonzero = |x: Vec<f64>| x.into_iter().enumerate().filter(|e| e.1 != 0.0).collect();
        Term { a: nonzero(a), b: nonzero(b), m: nonzero(m), k: nonzero(k) }
    }
}

impl Term {
    fn lists(&self) -> [&Vec<(usize, f64)>; 4] {
        [&self.a, &self.b, &self.m, &self.k]
    }

    /// Add `s` |other| entry by entry (the lists kept sorted by index).
    fn extend_abs(&mut self, other: &Term, s: f64) {
        for (mine, theirs) in
            [(&mut self.a, &other.a), (&mut self.b, &other.b), (&mut self.m, &other.m), (&mut self.k, &other.k)]
        {
            for &(i, v) in theirs {
                match mine.binary_search_by_key(&i, |e| e.0) {
                    Ok(at) => mine[at].1 += s * v.abs(),
                    Err(at) => mine.insert(at, (i, s * v.abs())),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::dense_assembly::{Assembly, AssemblyWork};
    use super::super::{PortraitOptions, Sweep};
    use super::*;
    use crate::description::Translation;
    use crate::structured::Solver;

    /// A free-floating hub with one element of every kind that declares its slots.
    fn craft() -> Description {
        let hub = [500.0, 800.0, 0.0, 0.0, 0.0, 760.0, 0.0, 0.0, 0.0, 640.0];
        let panel = [
            0.0, 1.3, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 15.0, 69.0, 4.0, 6.5, 6.5, 6.5, 9.5, 1.25, -1.25, 24000.0,
            24000.0, 600.0, 600.0, 100.0,
        ];
        let platform = [
            0.2, 0.1, 1.0, 0.0, 0.2, 1.0, 1.5, 5000.0, 3000.0, 50.0, 5.0, 0.0, 0.0, 0.0, 6.0, 0.0, 0.0, 0.0, 8.0, 0.1,
            0.0, 0.3,
        ];
        let hinged =
            [1.0, 0.0, 0.4, 0.0, 1.0, 0.0, 1.5, 0.0, 0.1, 40.0, 3.0, 0.0, 0.0, 0.0, 7.0, 0.0, 0.0, 0.0, 9.0, 300.0];
        let kinds = vec![ElementKind::Hub, ElementKind::SolarPanel, ElementKind::Platform, ElementKind::HingedPanel];
        Description::from_parts(Translation::Free, kinds, &[&hub, &panel, &platform, &hinged]).expect("craft")
    }

    /// An element's raw blocks from its terms at parameters `p`.
    fn from_terms(
        constant: &ElementBlocks,
        raw: &[ElementBlocks],
        coefficients: &Coefficients,
        p: &[f64],
    ) -> ElementBlocks {
        let f: Vec<f64> = match coefficients {
            Coefficients::Linear(s) => s.iter().map(|&s| p[s]).collect(),
            Coefficients::Turn(s) => {
                let g = p[*s].to_radians();
                let (c, sn) = (g.cos(), g.sin());
                vec![c, sn, c * c, c * sn, sn * sn]
            }
        };
        let parts: Vec<(f64, &ElementBlocks)> =
            std::iter::once((1.0, constant)).chain(f.into_iter().zip(raw)).collect();
        ElementBlocks::combination(&parts)
    }

    #[test]
    fn terms_equal_the_rebuilt_element_and_a_point_does_not_depend_on_its_grid() {
        let desc = craft();
        let mut lines = 0;
        for j in 0..desc.kinds().len() {
            let (kind, p) = (desc.kinds()[j], desc.element_params(j));
            let at: usize = (0..j).map(|i| desc.element_params(i).len()).sum();
            for (slot, &v0) in p.iter().enumerate() {
                let Some(dep) = slots::dependence(kind, slot) else { continue };
                let turn = dep == Dependence::Turn;
                if v0 == 0.0 && !turn {
                    continue; // an off-diagonal inertia entry swept alone is not symmetric
                }
                let values: Vec<f64> = (0..400)
                    .map(|i| i as f64 / 399.0)
                    .map(|t| if turn { 360.0 * t } else { v0 * (0.9 + 0.2 * t) })
                    .collect();
                let what = format!("{} slot {slot}", desc.path(j));
                // The terms against the element's own builder, every block.
                let (_, constant, raw, coefficients) = raw_terms(&desc, j, &[slot], &[dep]).expect("terms");
                let mut ws = desc.clone();
                for &v in &values {
                    ws.set(at + slot, v).expect("finite");
                    let built = crate::elements::element_blocks(&ws, j).expect("valid");
                    let mine = from_terms(&constant, &raw, &coefficients, ws.element_params(j));
                    let pairs = [
                        (mine.m_rr.as_slice(), built.m_rr.as_slice()),
                        (mine.m_re.as_slice(), built.m_re.as_slice()),
                        (mine.m_ee.as_slice(), built.m_ee.as_slice()),
                        (mine.k_ee.as_slice(), built.k_ee.as_slice()),
                    ];
                    for (x, y) in pairs {
                        let scale = y.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                        let err = x.iter().zip(y).fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
                        assert!(err <= 16.0 * f64::EPSILON * scale, "{what} = {v}: {err:e} of {scale:e}");
                    }
                }
                // A proved sweep and one without a box (each point checked)
                // assemble the same numbers.
                let targets = vec![Target { name: "t".into(), indices: vec![at + slot], scales: vec![1.0] }];
                let opts = PortraitOptions { solver: Solver::Dense, ..PortraitOptions::default() };
                let sweep = Sweep::new(desc.clone(), targets.clone(), Grid::Product(vec![values.clone()]), opts)
                    .expect("sweep");
                let proved = &sweep.dense.as_ref().expect("dense route").asm;
                // A solar panel's springs move its Guyan condensation: rebuilt.
                let spring = matches!(dep, Dependence::Linear { touches, .. } if touches == Blocks::K_EE);
                let updated = !(kind == ElementKind::SolarPanel && spring);
                assert_eq!(proved.rebuilt().count(), usize::from(!updated), "{what}");
                let none = Bounds { targets: &targets, ranges: vec![None] };
                let checked = Assembly::new(&sweep.base, &sweep.cache, &sweep.base_swept, &none);
                assert_eq!(checked.rebuilt().count(), 1, "{what}");
                let (mut wp, mut wc) = (AssemblyWork::default(), AssemblyWork::default());
                for &v in &values {
                    ws.set(at + slot, v).expect("finite");
                    assert!(proved.assemble(&ws, &mut wp, false).expect("valid"), "{what}");
                    assert!(checked.assemble(&ws, &mut wc, false).expect("valid"), "{what}");
                    if updated {
                        assert!(wp.a == wc.a && wp.b == wc.b && wp.m == wc.m && wp.k == wc.k, "{what} = {v}");
                    }
                }
                lines += 1;
            }
        }
        // Hub mass and 3 moments, drive angle, solar masses and springs (7),
        // platform bending, torsion, mass and 3 moments, hinged panel mass, 3
        // moments and stiffness.
        assert_eq!(lines, 4 + 1 + 7 + 6 + 5);
    }
}
