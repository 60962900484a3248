//! The dynamic portrait (the paper's section 4): the modal physical model over a
//! grid of structural parameters.
//!
//! A [`Target`] is a set of flat parameters set to the same value (a path with
//! `[*]`, or both entries of a symmetric matrix); a [`Grid`] gives the values,
//! as a product of one value list per target or as an explicit list of points.
//! [`Sweep::run`] computes a chunk of grid points in parallel (rayon, one
//! scratch description per worker). Each point is computed on its own from the
//! base description, so the results do not depend on the thread count or the
//! chunking. On the dense route (small craft) points go through a per-point
//! pipeline (`dense.rs`, docs/dense_route.md): elements no target touches are
//! condensed and scattered once, in [`Sweep::new`], a swept element whose
//! blocks its own code declares affine in the swept slots (or a drive angle)
//! is updated from terms condensed once, its checks proved over the box of
//! swept values ([`Sweep::rebuilt_elements`] lists the others, rebuilt and
//! checked per point), every buffer is allocated once per worker, and a
//! worker's consecutive points go through the reduction and eigen stages four
//! at a time, one per SIMD lane (`lanes.rs`), each lane's result bit for bit
//! the point's own, so grouping changes nothing either; on the structured
//! route (large craft, see [`crate::structured`]) each worker keeps an
//! [`ElementCache`].
//!
//! With `track = Some(axis)` the points are visited with that grid axis
//! innermost; along each such line modes are tracked by MAC ([`tracking`]) and
//! reported in tracked order: mode `i` of a line is the mode that was `i`-th in
//! frequency at the line's first point.

mod dense;
mod dense_assembly;
mod dense_shapes;
mod dense_update;
mod extract;
mod kernels;
mod lanes;
// The eigen stage's lane kernels: public only for their bench (benches/lanes_eigen.rs).
#[doc(hidden)]
pub mod lanes_eigen;
mod layout;
mod point_model;
pub mod refine;
mod rows;
mod stage_costs;
pub mod tracking;

pub use point_model::{PointModel, PointScratch};
pub use rows::{Chunk, Rows};

use crate::condense::{condense, Condensed};
use crate::constrained::in_constrained_modes;
use crate::description::Description;
use crate::elements::element_blocks;
use crate::error::{CoreError, Result};
use crate::modal::{ModalOptions, ModalSolution};
use crate::structured::{self, Continuation, ElementCache, Solver, StructuredOptions};
use dense::{DensePlan, DenseWork};
use extract::Criteria;
use lanes::LANES;
use nalgebra::DMatrix;
use rayon::prelude::*;
use rows::{split, Row};
use std::ops::Range;

/// Flat parameters that a sweep sets together, and the name used in messages:
/// parameter `indices[i]` is set to `scales[i]` × the swept value (1 for a path
/// with `[*]`, −1 for the drive angle of a mirror-image wing, for instance).
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub name: String,
    pub indices: Vec<usize>,
    pub scales: Vec<f64>,
}

/// The parameter values of a portrait.
#[derive(Debug, Clone, PartialEq)]
pub enum Grid {
    /// One value list per target; the grid is their product, row-major (the
    /// last target varies fastest). Shape: the list lengths.
    Product(Vec<Vec<f64>>),
    /// One column per target, all of the same length: point p sets target t to
    /// `columns[t][p]`. Shape: `[n_points]`.
    Points(Vec<Vec<f64>>),
}

/// What to extract at every point.
#[derive(Debug, Clone, PartialEq)]
pub struct PortraitOptions {
    /// Control axes (0, 1, 2 = x, y, z) for k, α_c, LFS flags and dominant mode.
    pub axes: Vec<usize>,
    /// Control acceleration f = Γ_α/J_α of α_c = f k/ω² (rad/s²).
    pub f: f64,
    /// Reference time of the LFS criterion ω² t² ≤ 2k (s).
    pub reference_time: f64,
    /// Grid axis along which modes are tracked; `None` reports frequency order.
    pub track: Option<usize>,
    /// MAC threshold of the tracking rule ([`tracking::match_modes`]).
    pub mac_min: f64,
    pub modal: ModalOptions,
    /// Eigen-solver route ([`Solver::Auto`]: structured for large models).
    pub solver: Solver,
}

impl Default for PortraitOptions {
    fn default() -> Self {
        PortraitOptions {
            axes: vec![0, 1, 2],
            f: 1.0,
            reference_time: 1.0,
            track: None,
            mac_min: tracking::DEFAULT_MAC_MIN,
            modal: ModalOptions::default(),
            solver: Solver::Auto,
        }
    }
}

/// State carried from one chunk to the next: the last point's shapes
/// (frequency order) and the tracked label of each of its modes, and the
/// workers (element caches, iteration buffers, the secular roots of the points
/// each visited last, so that the chunk's first segment continues the line
/// where the previous chunk left it).
#[derive(Default)]
pub struct Carry {
    prev: Option<(Vec<f64>, Vec<usize>)>,
    workers: Vec<Worker>,
    /// A tracked chunk's buffers, reused by the next chunk.
    steps: Steps,
}

impl Carry {
    /// How the points run with this carry so far were solved.
    pub fn stats(&self) -> SweepStats {
        self.workers.iter().fold(SweepStats::default(), |acc, w| acc.add(&w.stats))
    }
}

/// How a sweep's points were solved: by the dense route's per-point pipeline
/// (`dense`), or by the general modal solution (`general`: the structured
/// route, or what the pipeline leaves to it: soft modes that need refinement,
/// equal-frequency clusters when tracking, a swept element whose coordinates
/// change, failures).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SweepStats {
    pub dense: usize,
    pub general: usize,
}

/// Seconds per stage of the dense route over a run ([`Sweep::breakdown`]):
/// swept elements rebuilt and scattered, reduction to the standard form,
/// eigen-decomposition, extraction of ω, k (and shapes); and the counts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Breakdown {
    pub assembly: f64,
    pub reduction: f64,
    pub eigen: f64,
    pub extraction: f64,
    pub stats: SweepStats,
}

impl SweepStats {
    fn add(self, o: &SweepStats) -> SweepStats {
        SweepStats { dense: self.dense + o.dense, general: self.general + o.general }
    }

    /// Number of points counted.
    pub fn points(&self) -> usize {
        self.dense + self.general
    }
}

/// The worker threads a sweep runs on: rayon's global pool, or a pool of its own.
#[derive(Debug)]
pub struct Workers(Option<rayon::ThreadPool>);

impl Workers {
    /// `None` uses rayon's global pool (`RAYON_NUM_THREADS`, default one thread per
    /// core); `Some(n)` a pool of `n ≥ 1` threads.
    pub fn new(threads: Option<usize>) -> Result<Self> {
        match threads {
            None => Ok(Workers(None)),
            Some(0) => Err(CoreError::invalid("threads", "must be >= 1")),
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map(|p| Workers(Some(p)))
                .map_err(|e| CoreError::invalid("threads", format!("cannot start {n} threads: {e}"))),
        }
    }

    /// Run `f` with these workers serving its parallel iterators.
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        match &self.0 {
            None => f(),
            Some(pool) => pool.install(f),
        }
    }
}

/// A prepared sweep: the base description, cached elements, the visiting order.
#[derive(Debug, Clone)]
pub struct Sweep {
    base: Description,
    targets: Vec<Target>,
    grid: Grid,
    opts: PortraitOptions,
    shape: Vec<usize>,
    /// Visiting order: grid axes, the tracked one last.
    order: Vec<usize>,
    cache: Vec<Option<Condensed>>,
    /// Swept elements at the base values: raw (m_ee, k_ee) and their condensation.
    base_swept: Vec<Option<BaseElement>>,
    /// The route every point takes (resolved once, from the base description
    /// and the elements the targets touch).
    route: Solver,
    /// The dense route's per-point pipeline (dense route only).
    dense: Option<DensePlan>,
    n_modes: usize,
}

/// A swept element at the base values: raw m_ee, k_ee and their condensation.
type BaseElement = (DMatrix<f64>, DMatrix<f64>, Condensed);

/// One worker's state: its copy of the description, its element cache, and
/// the roots of the points it visited last (each new grid line starts afresh).
struct Worker {
    ws: Description,
    cache: ElementCache,
    cont: Continuation,
    dense: DenseWork,
    track: TrackWork,
    stats: SweepStats,
    /// Visiting position of the worker's last point.
    last: Option<usize>,
}

impl Worker {
    /// A worker with nothing cached, on a copy of `base`.
    fn new(base: &Description) -> Self {
        Worker {
            ws: base.clone(),
            cache: ElementCache::new(),
            cont: Continuation::new(),
            dense: DenseWork::default(),
            track: TrackWork::default(),
            stats: SweepStats::default(),
            last: None,
        }
    }
}

/// A worker's tracking state along its segment: the shapes of its last point
/// (raw coordinates, column-major), those of its segment's first point (matched
/// once the previous segment is done), and the tracker's scratch.
#[derive(Default)]
struct TrackWork {
    prev: Vec<f64>,
    first: Vec<f64>,
    matcher: tracking::Matcher,
}

/// A tracked chunk's per-point results in frequency order: ω (len × n), k
/// (len × n × n_axes) and each point's step from its predecessor (`from`, MAC
/// per current mode; `matched` false at a line's first point), and the
/// tracked label of every mode (len × n).
#[derive(Default)]
struct Steps {
    n: usize,
    na: usize,
    omega: Vec<f64>,
    k: Vec<f64>,
    from: Vec<usize>,
    macs: Vec<f64>,
    matched: Vec<bool>,
    labels: Vec<usize>,
}

/// [`Steps`] of one segment, for its worker to write.
struct SegmentSteps<'a> {
    n: usize,
    na: usize,
    omega: &'a mut [f64],
    k: &'a mut [f64],
    from: &'a mut [usize],
    macs: &'a mut [f64],
    matched: &'a mut [bool],
}

impl Steps {
    /// Room for `len` points of `n` modes on `na` axes, none matched (the
    /// buffers of the previous chunk, grown where needed: every other entry
    /// is written before it is read).
    fn reset(&mut self, len: usize, n: usize, na: usize) {
        (self.n, self.na) = (n, na);
        self.omega.resize(len * n, 0.0);
        self.k.resize(len * n * na, 0.0);
        self.from.resize(len * n, 0);
        self.macs.resize(len * n, 0.0);
        self.labels.resize(len * n, 0);
        self.matched.clear();
        self.matched.resize(len, false);
    }

    /// One [`SegmentSteps`] per segment of the chunk (contiguous, in order).
    fn split(&mut self, segments: &[Range<usize>]) -> Vec<SegmentSteps<'_>> {
        let (n, na) = (self.n, self.na);
        let (mut omega, mut k, mut from, mut macs, mut matched) =
            (&mut self.omega[..], &mut self.k[..], &mut self.from[..], &mut self.macs[..], &mut self.matched[..]);
        segments
            .iter()
            .map(|seg| {
                let l = seg.len();
                let (o, ro) = std::mem::take(&mut omega).split_at_mut(l * n);
                let (kk, rk) = std::mem::take(&mut k).split_at_mut(l * n * na);
                let (f, rf) = std::mem::take(&mut from).split_at_mut(l * n);
                let (m, rm) = std::mem::take(&mut macs).split_at_mut(l * n);
                let (t, rt) = std::mem::take(&mut matched).split_at_mut(l);
                (omega, k, from, macs, matched) = (ro, rk, rf, rm, rt);
                SegmentSteps { n, na, omega: o, k: kk, from: f, macs: m, matched: t }
            })
            .collect()
    }
}

impl SegmentSteps<'_> {
    fn omega(&mut self, o: usize) -> &mut [f64] {
        &mut self.omega[o * self.n..(o + 1) * self.n]
    }

    fn k(&mut self, o: usize) -> &mut [f64] {
        let w = self.n * self.na;
        &mut self.k[o * w..(o + 1) * w]
    }

    fn step(&mut self, o: usize) -> (&mut [usize], &mut [f64]) {
        let n = self.n;
        (&mut self.from[o * n..(o + 1) * n], &mut self.macs[o * n..(o + 1) * n])
    }
}

impl Sweep {
    /// Check the targets, grid and options against `base`, and build the
    /// elements no target touches.
    pub fn new(base: Description, targets: Vec<Target>, grid: Grid, opts: PortraitOptions) -> Result<Self> {
        let columns = match &grid {
            Grid::Product(c) | Grid::Points(c) => c,
        };
        if targets.is_empty() || columns.len() != targets.len() {
            return Err(CoreError::invalid(
                "sweeps",
                format!(
                    "need one value list per swept parameter ({} parameters, {} lists)",
                    targets.len(),
                    columns.len()
                ),
            ));
        }
        let shape: Vec<usize> = match &grid {
            Grid::Product(c) => c.iter().map(Vec::len).collect(),
            Grid::Points(c) => {
                if c.iter().any(|col| col.len() != c[0].len()) {
                    return Err(CoreError::invalid("points", "every parameter needs one value per point"));
                }
                vec![c[0].len()]
            }
        };
        if shape.contains(&0) {
            return Err(CoreError::invalid("sweeps", "every sweep needs at least one value"));
        }
        let mut owner = vec![None::<usize>; base.params().len()];
        for (t, target) in targets.iter().enumerate() {
            if target.indices.is_empty() {
                return Err(CoreError::invalid(&target.name, "addresses no parameter"));
            }
            if target.scales.len() != target.indices.len() || target.scales.iter().any(|s| !s.is_finite()) {
                return Err(CoreError::invalid(&target.name, "needs one finite scale per parameter"));
            }
            for &i in &target.indices {
                match owner.get(i).copied() {
                    None => return Err(CoreError::invalid(&target.name, format!("parameter index {i} out of range"))),
                    Some(Some(other)) => {
                        return Err(CoreError::invalid(
                            &target.name,
                            format!("sets the same parameter as {}; sweep it once", targets[other].name),
                        ))
                    }
                    Some(None) => owner[i] = Some(t),
                }
            }
        }
        if let Some(&a) = opts.axes.iter().find(|&&a| a > 2) {
            return Err(CoreError::invalid("axis", format!("must be 0, 1 or 2, got {a}")));
        }
        if !(opts.f.is_finite() && opts.reference_time > 0.0 && opts.reference_time.is_finite()) {
            return Err(CoreError::invalid("f", "f and reference_time must be finite, reference_time > 0"));
        }
        if !(0.0..=1.0).contains(&opts.mac_min) {
            return Err(CoreError::invalid("mac_min", format!("must be in [0, 1], got {}", opts.mac_min)));
        }
        let mut order: Vec<usize> = (0..shape.len()).collect();
        if let Some(t) = opts.track {
            if t >= shape.len() {
                return Err(CoreError::invalid(
                    "track",
                    format!("grid axis {t} does not exist (the grid has {} axes)", shape.len()),
                ));
            }
            order.retain(|&a| a != t);
            order.push(t);
        }
        let n_el = base.kinds().len();
        let mut touched = vec![false; n_el];
        for i in targets.iter().flat_map(|t| t.indices.iter()) {
            if let Some((j, _)) = base.locate(*i) {
                touched[j] = true;
            }
        }
        let cache = (0..n_el)
            .map(|j| (!touched[j]).then(|| condense_for_modes(element_blocks(&base, j)?, &base.path(j))).transpose())
            .collect::<Result<Vec<_>>>()?;
        let base_swept = (0..n_el)
            .map(|j| {
                touched[j]
                    .then(|| {
                        let blocks = element_blocks(&base, j)?;
                        let (m, k) = (blocks.m_ee.clone(), blocks.k_ee.clone());
                        Ok((m, k, condense_for_modes(blocks, &base.path(j))?))
                    })
                    .transpose()
            })
            .collect::<Result<Vec<_>>>()?;
        let route = opts.solver.resolve_sweep(&base, &touched);
        let bounds = dense_update::Bounds::new(&targets, &grid);
        let dense = (route == Solver::Dense)
            .then(|| DensePlan::new(&base, &cache, &base_swept, &bounds, opts.modal.cluster_tol));
        let mut sweep = Sweep { base, targets, grid, opts, shape, order, cache, base_swept, route, dense, n_modes: 0 };
        let base = sweep.base.clone();
        sweep.n_modes = sweep.modal(&base, &mut ElementCache::new(), None)?.n_modes();
        Ok(sweep)
    }

    /// The paths of the swept elements the dense route rebuilds, with every
    /// check of their parameters, at each point: those whose update from
    /// precomputed terms is not proved valid over the whole grid (a slot
    /// whose dependence the element does not declare, a check that does not
    /// hold at a corner of the box of swept values, a condensation that could
    /// change inside it). Such an element still takes its terms at a point
    /// whose own condensation is the base's, so that a point's numbers do
    /// not depend on its grid. Empty on the structured route.
    pub fn rebuilt_elements(&self) -> Vec<&str> {
        self.dense.as_ref().map(|p| p.asm.rebuilt().collect()).unwrap_or_default()
    }

    /// Grid shape: the value-list lengths, or `[n_points]`.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// Number of grid points.
    pub fn n_points(&self) -> usize {
        self.shape.iter().product()
    }

    /// Number of flexure modes (that of the base description).
    pub fn n_modes(&self) -> usize {
        self.n_modes
    }

    /// The flat row-major grid index of the `i`-th point visited.
    pub fn grid_index(&self, i: usize) -> usize {
        // Axis a's index (the visiting order's last axis fastest) times its
        // row-major stride, without a multi-index per point.
        let mut rest = i;
        let mut g = 0;
        for &a in self.order.iter().rev() {
            g += rest % self.shape[a] * self.shape[a + 1..].iter().product::<usize>();
            rest /= self.shape[a];
        }
        g
    }

    /// The value of every target at grid point `g` (flat row-major index).
    pub fn values(&self, g: usize) -> Vec<f64> {
        match &self.grid {
            Grid::Points(cols) => cols.iter().map(|c| c[g]).collect(),
            Grid::Product(lists) => {
                let mut rest = g;
                let mut out = vec![0.0; lists.len()];
                for (t, list) in lists.iter().enumerate().rev() {
                    out[t] = list[rest % list.len()];
                    rest /= list.len();
                }
                out
            }
        }
    }

    /// The value of target `t` at grid point `g` (as [`Sweep::values`], without
    /// allocating).
    fn value(&self, g: usize, t: usize) -> f64 {
        match &self.grid {
            Grid::Points(cols) => cols[t][g],
            Grid::Product(lists) => {
                let stride: usize = lists[t + 1..].iter().map(Vec::len).product();
                lists[t][(g / stride) % lists[t].len()]
            }
        }
    }

    /// `err` as the error of grid point `g`, with the point's values.
    fn at_point(&self, err: CoreError, g: usize) -> CoreError {
        let values = self.targets.iter().zip(self.values(g)).map(|(t, v)| (t.name.clone(), v)).collect();
        CoreError::AtPoint { source: Box::new(err), index: g, values }
    }

    /// Set every target's value at grid point `g` in `ws`.
    fn set_values(&self, ws: &mut Description, g: usize) -> Result<()> {
        for (t, target) in self.targets.iter().enumerate() {
            let v = self.value(g, t);
            for (&j, &s) in target.indices.iter().zip(&target.scales) {
                ws.set(j, s * v)?;
            }
        }
        Ok(())
    }

    /// Record that `w` visits position `i` next: points continue the worker's
    /// previous one along a grid line.
    fn visit(&self, w: &mut Worker, i: usize) {
        let line = self.shape[*self.order.last().unwrap_or(&0)];
        if w.last.is_none_or(|l| l + 1 != i) || i.is_multiple_of(line) {
            w.cont.clear();
        }
        w.last = Some(i);
    }

    /// The points visited at `group` (consecutive positions: [`LANES`] of
    /// them or one) on `w`, in order: each point's ω, k (and raw shapes when
    /// tracking) into the worker's buffers, then `done(w, i)`. On the dense
    /// route the points go through the reduction and eigen stages together,
    /// one per lane. Stops at the first failing point: its position and error.
    fn solve_group(
        &self,
        w: &mut Worker,
        group: Range<usize>,
        done: &mut impl FnMut(&mut Worker, usize),
    ) -> std::result::Result<(), (usize, CoreError)> {
        match &self.dense {
            Some(plan) if group.len() == LANES => self.solve_lanes::<LANES>(plan, w, group.start, done),
            Some(plan) => group.into_iter().try_for_each(|i| self.solve_lanes::<1>(plan, w, i, done)),
            None => group.into_iter().try_for_each(|i| {
                let g = self.grid_index(i);
                self.visit(w, i);
                w.stats.general += 1;
                self.set_values(&mut w.ws, g)
                    .and_then(|()| self.solve_general(w, g, 0))
                    .map_err(|e| (i, self.at_point(e, g)))?;
                done(w, i);
                Ok(())
            }),
        }
    }

    /// [`Sweep::solve_group`] of the L points from position `start` on the
    /// dense route: each assembled into its lane, the group reduced and
    /// decomposed at once, then each extracted in order, or solved by the
    /// general route where the pipeline hands it back. A point whose assembly
    /// fails reports its error in its turn, after the points before it.
    fn solve_lanes<const L: usize>(
        &self,
        plan: &DensePlan,
        w: &mut Worker,
        start: usize,
        done: &mut impl FnMut(&mut Worker, usize),
    ) -> std::result::Result<(), (usize, CoreError)> {
        let tracked = self.opts.track.is_some();
        let grid: [usize; L] = std::array::from_fn(|l| self.grid_index(start + l));
        let assembled: [Result<bool>; L] = std::array::from_fn(|l| {
            self.set_values(&mut w.ws, grid[l]).and_then(|()| plan.assemble(&w.ws, &mut w.dense, l, tracked))
        });
        let ok = plan.decompose::<L>(&mut w.dense, std::array::from_fn(|l| matches!(assembled[l], Ok(true))), tracked);
        for (l, pre) in assembled.into_iter().enumerate() {
            let (i, g) = (start + l, grid[l]);
            self.visit(w, i);
            let at = |e| (i, self.at_point(e, g));
            pre.map_err(at)?;
            if ok[l] && plan.extract::<L>(&mut w.dense, l, &self.opts.axes, tracked) {
                w.stats.dense += 1;
            } else {
                w.stats.general += 1;
                self.set_values(&mut w.ws, g).and_then(|()| self.solve_general(w, g, plan.n_raw())).map_err(at)?;
            }
            done(w, i);
        }
        Ok(())
    }

    /// A point of [`Sweep::solve_group`] by the general modal solution, into the
    /// same buffers.
    fn solve_general(&self, w: &mut Worker, g: usize, n_raw: usize) -> Result<()> {
        let values = match self.route {
            Solver::Structured => self.values(g),
            _ => Vec::new(),
        };
        let sol = self.modal(&w.ws, &mut w.cache, Some((&mut w.cont, &values)))?;
        if sol.n_modes() != self.n_modes {
            return Err(CoreError::Degenerate {
                path: "sweeps".into(),
                reason: format!(
                    "the number of flexure modes changes from {} to {}: a swept mass or stiffness reaches zero; \
                     keep the sweep inside the physical range",
                    self.n_modes,
                    sol.n_modes()
                ),
            });
        }
        let out = &mut w.dense;
        out.omega.clone_from(&sol.omega);
        let na = self.opts.axes.len();
        out.k_out.resize(self.n_modes * na, 0.0);
        for (ai, &a) in self.opts.axes.iter().enumerate() {
            for (i, k) in sol.axis(a).k.iter().enumerate() {
                out.k_out[i * na + ai] = *k;
            }
        }
        if self.opts.track.is_some() {
            debug_assert!(n_raw == 0 || n_raw == sol.shapes.nrows());
            out.shapes.clear();
            out.shapes.extend_from_slice(sol.shapes.as_slice());
        }
        Ok(())
    }

    /// The modal solution of `ws`: structured route with the worker's element
    /// cache (and its roots started from `cont`'s prediction at the swept values),
    /// or the dense route reusing the elements no target touches.
    fn modal(
        &self,
        ws: &Description,
        cache: &mut ElementCache,
        cont: Option<(&mut Continuation, &[f64])>,
    ) -> Result<ModalSolution> {
        if self.route == Solver::Structured {
            let opts = StructuredOptions { modal: self.opts.modal, shapes: self.opts.track.is_some() };
            return match cont {
                Some((cont, at)) => structured::compute_continued(ws, &opts, cache, cont, at),
                None => structured::compute(ws, &opts, cache),
            };
        }
        let mut fresh = Vec::new();
        for (j, base) in self.base_swept.iter().enumerate() {
            if let Some((m_ee, k_ee, c)) = base {
                let blocks = element_blocks(ws, j)?;
                fresh.push(if same(&blocks.m_ee, m_ee) && same(&blocks.k_ee, k_ee) {
                    // Only the rigid couplings moved (a drive angle, a position):
                    // the condensation depends on m_ee and k_ee alone.
                    Condensed { m_rr: blocks.m_rr, m_re: &blocks.m_re * &c.expand, ..c.clone() }
                } else {
                    condense_for_modes(blocks, &ws.path(j))?
                });
            }
        }
        let mut fresh_iter = fresh.iter();
        let refs: Vec<&Condensed> =
            self.cache.iter().filter_map(|c| c.as_ref().or_else(|| fresh_iter.next())).collect();
        ModalSolution::compute_condensed_with(ws.translation, &refs, &self.opts.modal, self.opts.track.is_some())
    }

    /// The dense route's per-point stages timed over the points visited at
    /// `range`, in order on one worker and in groups as [`Sweep::run`] solves
    /// them (a bench's breakdown; the timings cost a few clock reads per
    /// point): seconds per stage, a group's reduction and eigen stage counted
    /// once for its points, and how the points were solved. On the structured
    /// route only the counts.
    ///
    /// # Errors
    /// As [`Sweep::run`].
    pub fn breakdown(&self, range: Range<usize>) -> Result<Breakdown> {
        self.check_range(&range)?;
        let mut carry = Carry::default();
        let mut w = self.workers_for(std::slice::from_ref(&range), &mut carry).remove(0);
        w.dense.timing = Some([0.0; 4]);
        for group in groups(range) {
            self.solve_group(&mut w, group, &mut |_, _| {}).map_err(|(_, e)| e)?;
        }
        let [assembly, reduction, eigen, extraction] = w.dense.timing.unwrap_or_default();
        Ok(Breakdown { assembly, reduction, eigen, extraction, stats: w.stats })
    }

    /// Whether points are visited in row-major grid order (no tracking, or
    /// tracking along the last grid axis): visit position `i` is grid point `i`.
    pub fn visits_in_grid_order(&self) -> bool {
        self.order.windows(2).all(|w| w[0] < w[1])
    }

    /// Compute the points visited at positions `range` (a sub-range of
    /// `0..n_points()`), in parallel. Chunks must be run in order with the same
    /// `carry` when tracking.
    ///
    /// # Errors
    /// As [`Sweep::run_into`].
    pub fn run(&self, range: Range<usize>, carry: &mut Carry) -> Result<Chunk> {
        self.check_range(&range)?;
        let mut out = Chunk::with_points(range.len(), self.n_modes, self.opts.axes.len(), self.opts.track.is_some());
        self.run_into(range.clone(), carry, out.rows())?;
        for (slot, i) in out.index.iter_mut().zip(range) {
            *slot = self.grid_index(i);
        }
        Ok(out)
    }

    /// [`Sweep::run`] into `rows`, sized for `range.len()` points: each point is
    /// written by the worker that computed it.
    ///
    /// # Errors
    /// A range outside `0..n_points()`, rows of the wrong length, or the error of
    /// the first failing point in visiting order.
    pub fn run_into(&self, range: Range<usize>, carry: &mut Carry, rows: Rows<'_>) -> Result<()> {
        self.check_range(&range)?;
        let (len, n, na) = (range.len(), self.n_modes, self.opts.axes.len());
        let tracked = self.opts.track.is_some();
        if !rows.fit(len, n, na, tracked) {
            return Err(CoreError::description(format!("output rows do not fit {len} points of {n} modes")));
        }
        let (point_rows, mac) = rows.into_points(len, n, na);
        let segments = segments(range.clone(), SEGMENTS_PER_THREAD * rayon::current_num_threads());
        let mut workers = self.workers_for(&segments, carry);
        let Some(t) = self.opts.track else {
            let mut point_rows = point_rows.into_iter();
            let jobs: Vec<_> =
                segments.iter().map(|seg| point_rows.by_ref().take(seg.len()).collect::<Vec<_>>()).collect();
            let failed = segments
                .into_par_iter()
                .zip(workers.par_iter_mut())
                .zip(jobs)
                .filter_map(|((seg, w), rows)| {
                    // A segment stops at its first failing point.
                    let mut rows = rows.into_iter();
                    let mut done = |w: &mut Worker, _| {
                        let row = rows.next().expect("a row per point");
                        self.extract(&w.dense.omega, &w.dense.k_out, None, row);
                    };
                    groups(seg).try_for_each(|group| self.solve_group(w, group, &mut done)).err()
                })
                .min_by_key(|(i, _)| *i);
            carry.workers = workers;
            return failed.map_or(Ok(()), |(_, e)| Err(e));
        };
        // Each worker matches every point of its segment with the one before
        // it (its own previous point) and writes ω, k in frequency order and
        // the step (`from`, MAC) to the chunk's flat buffers; a segment's first
        // point is matched afterwards with the previous segment's last.
        let line = self.shape[t];
        let mut steps = std::mem::take(&mut carry.steps);
        steps.reset(len, n, na);
        let failed = segments
            .par_iter()
            .zip(workers.par_iter_mut())
            .zip(steps.split(&segments))
            .filter_map(|((seg, w), mut out)| {
                let mut done = |w: &mut Worker, i: usize| {
                    let o = i - seg.start;
                    let d = &mut w.dense;
                    out.omega(o).copy_from_slice(&d.omega);
                    out.k(o).copy_from_slice(&d.k_out);
                    let tr = &mut w.track;
                    if o == 0 {
                        tr.first.clone_from(&d.shapes);
                    } else if !i.is_multiple_of(line) {
                        let (rows, after) = (d.shapes.len() / n.max(1), out.matched[o - 1]);
                        let (from, macs) = out.step(o);
                        if after {
                            // The previous point was matched here last: its norms serve again.
                            tr.matcher.match_following(&d.shapes, rows, self.opts.mac_min, from, macs);
                        } else {
                            tr.matcher.match_into(&tr.prev, &d.shapes, rows, self.opts.mac_min, from, macs);
                        }
                        out.matched[o] = true;
                    }
                    std::mem::swap(&mut tr.prev, &mut d.shapes);
                };
                groups(seg.clone()).try_for_each(|group| self.solve_group(w, group, &mut done)).err()
            })
            .min_by_key(|(i, _)| *i);
        if let Some((_, e)) = failed {
            carry.workers = workers;
            return Err(e);
        }
        // The first point of every segment, after the previous segment's last
        // (the previous chunk's for the first).
        let mut matcher = tracking::Matcher::default();
        let mut before: Option<&[f64]> = carry.prev.as_ref().map(|p| p.0.as_slice());
        for (seg, w) in segments.iter().zip(&workers) {
            if seg.is_empty() {
                continue;
            }
            if let Some(prev) = before.filter(|_| !seg.start.is_multiple_of(line)) {
                let o = seg.start - range.start;
                let first = &w.track.first;
                let (from, macs) = (&mut steps.from[o * n..(o + 1) * n], &mut steps.macs[o * n..(o + 1) * n]);
                matcher.match_into(prev, first, first.len() / n.max(1), self.opts.mac_min, from, macs);
                steps.matched[o] = true;
            }
            before = Some(&w.track.prev);
        }
        let last = before.map(<[f64]>::to_vec);
        // Labels along the chunk: mode j of point o continues its predecessor's
        // mode from[j], whose label it takes; the MAC goes to the label's slot.
        let labels = &mut steps.labels;
        let mut prev_labels = carry.prev.take().map(|p| p.1).unwrap_or_else(|| (0..n).collect());
        for (o, mac_row) in split(mac, n).take(len).enumerate() {
            let here = &mut labels[o * n..(o + 1) * n];
            mac_row.fill(f64::NAN);
            if steps.matched[o] {
                for j in 0..n {
                    here[j] = prev_labels[steps.from[o * n + j]];
                    mac_row[here[j]] = steps.macs[o * n + j];
                }
            } else {
                here.iter_mut().enumerate().for_each(|(j, l)| *l = j);
            }
            prev_labels.copy_from_slice(here);
        }
        if let Some(shapes) = last {
            carry.prev = Some((shapes, prev_labels));
        }
        carry.workers = workers;
        point_rows.into_par_iter().enumerate().for_each(|(o, row)| {
            let label = &steps.labels[o * n..(o + 1) * n];
            self.extract(&steps.omega[o * n..(o + 1) * n], &steps.k[o * n * na..(o + 1) * n * na], Some(label), row);
        });
        carry.steps = steps;
        Ok(())
    }

    /// One worker per segment, from those `carry` kept: a segment that starts
    /// right after a worker's last point gets that worker (its roots continue
    /// the line), the others any kept worker (its element cache still serves)
    /// or a new one.
    fn workers_for(&self, segments: &[Range<usize>], carry: &mut Carry) -> Vec<Worker> {
        let mut kept = std::mem::take(&mut carry.workers);
        let mut out: Vec<Option<Worker>> = segments
            .iter()
            .map(|seg| {
                let at = kept.iter().position(|w| w.last.is_some_and(|l| l + 1 == seg.start))?;
                Some(kept.swap_remove(at))
            })
            .collect();
        for slot in out.iter_mut().filter(|w| w.is_none()) {
            *slot = Some(kept.pop().unwrap_or_else(|| Worker::new(&self.base)));
        }
        out.into_iter().flatten().collect()
    }

    fn check_range(&self, range: &Range<usize>) -> Result<()> {
        if range.end > self.n_points() || range.start > range.end {
            return Err(CoreError::description(format!("chunk {range:?} outside 0..{}", self.n_points())));
        }
        Ok(())
    }

    /// One point's rows from its results in frequency order; mode `j` goes to
    /// slot `label[j]` (no label: frequency order).
    fn extract(&self, omega: &[f64], k: &[f64], label: Option<&[usize]>, row: Row<'_>) {
        Criteria { f: self.opts.f, reference_time: self.opts.reference_time }.fill(omega, k, label, row);
    }
}

/// Segments per worker thread in a chunk: more than one, so that a thread
/// slowed by other load hands the rest to the other (one per thread gave
/// 1.78× from one to two threads on a shared machine, against 1.85–1.88×).
const SEGMENTS_PER_THREAD: usize = 4;

/// `range` cut into at most `parts` contiguous segments of near-equal length,
/// each visited in order by one worker, so that consecutive points of a grid
/// line fall to the same worker and its roots continue from one to the next
/// (rayon's own splitting of a range restarted them every few points).
fn segments(range: Range<usize>, parts: usize) -> Vec<Range<usize>> {
    let (len, parts) = (range.len(), parts.clamp(1, range.len().max(1)));
    (0..parts).map(|j| range.start + j * len / parts..range.start + (j + 1) * len / parts).collect()
}

/// A segment's groups of points: runs of [`LANES`] consecutive positions,
/// then the rest one by one.
fn groups(seg: Range<usize>) -> impl Iterator<Item = Range<usize>> {
    let full = seg.start + seg.len() / LANES * LANES;
    (seg.start..full).step_by(LANES).map(|s| s..s + LANES).chain((full..seg.end).map(|i| i..i + 1))
}

/// Relative size below which two element blocks count as the same matrix: a
/// rotated panel's m_ee = Σ m SᵀS changes only by the rounding of |n|² = 1.
const SAME_BLOCK_TOL: f64 = 1e-13;

/// `a` equals `b` to [`SAME_BLOCK_TOL`] of `b`'s largest entry.
fn same(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    let tol = SAME_BLOCK_TOL * b.amax();
    a.shape() == b.shape() && a.iter().zip(b.iter()).all(|(x, y)| (x - y).abs() <= tol)
}

/// Condense an element for the dense route ([`in_constrained_modes`]).
fn condense_for_modes(blocks: crate::elements::ElementBlocks, path: &str) -> Result<Condensed> {
    in_constrained_modes(condense(blocks, path)?, path)
}
