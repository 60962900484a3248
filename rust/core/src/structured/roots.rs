//! The roots of the secular matrix, all at once.
//!
//! Every root starts in its pole-free interval (from the counts at the poles)
//! at the zero of a one-pole model, or, in a sweep, at its prediction from the
//! previous points ([`Secular::roots_from`]), and all unconverged roots advance in
//! lockstep: one matrix product evaluates T and T' at every iterate
//! ([`Secular::eval_many`]), then each root takes one safeguarded step on a
//! d × d matrix with no allocation: an LDLᵀ inertia count narrows its bracket
//! and names the branch of T whose zero it is, one step of shifted inverse
//! iteration from the previous iterate's eigenvector gives that branch's value
//! and slope (checked by two more counts; a Jacobi decomposition otherwise).
//! Each root is iterated in its offset τ = λ − p from the pole p its model
//! starts from, so the distance to that pole, and the k that depends on it,
//! keep relative precision however weakly the appendage couples.

use super::beside::{BesideScratch, Pending};
use super::scalar::ScalarScratch;
use super::secular::{packed_form, unpack, Batch, Root, Secular, EPS, MAX_ITER, POLISH_FRACTION};
use super::small::{count_unpivoted, jacobi, ldl, ldl_solve, nonpositive_count, rational_step, Pivot};
use crate::error::{CoreError, Result};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, DVector};

/// A bracket narrower than this fraction of λ is collapsed even when it does not
/// contain the origin's rounding (a root whose offset underflows the model).
const COLLAPSE_FRACTION: f64 = 1e-30;
/// Largest Newton step (relative to the offset) with which an iterate whose T
/// is at its rounding bound is accepted at once: λ (after that step) and the
/// k of u and T' there (∝ 1/(p − λ)²) then within 1e-12 and 2e-12.
const FINE_STEP: f64 = 1e-12;
/// Relative precision of the offset below which T's rounding counts as
/// cancellation ([`Secular::finish`]).
const CANCELLATION: f64 = 1e-13;
/// T's entries carry ε λ tr S_g/δ of rounding from a pole δ away: closer than
/// this × λ tr S_g (where it passes 1e-4 of T's unit part) its counts are
/// unreliable, so no iterate goes there (two panels whose poles differed by
/// 2.3e-12 had the one-pole start 1e-23 from the other pole, where the counts
/// shrank the bracket onto it).
const POLE_GUARD: f64 = 1e4 * EPS;
/// Rounds a root started from a prediction may take before it is started
/// afresh from the counts at the poles (a good prediction takes one).
const PREDICTED_ROUNDS: usize = 12;

/// One root being iterated: x = origin + τ, bracket [lo, hi] in τ.
struct Iter {
    i: usize,
    /// The interval (p_a, p_{a+1}) that holds the root.
    a: usize,
    origin: f64,
    tau: f64,
    lo: f64,
    hi: f64,
    /// Unit eigenvector of the branch followed, from the previous iterate (or
    /// the one-pole model at the start), with the branch's predicted value here.
    u: Vec<f64>,
    guess: Option<(isize, f64)>,
    /// Started from a prediction: the interval is the prediction's, not proved
    /// by the counts at its poles, so only counts at evaluated points bound the
    /// root (`seen`: lo, hi come from such counts).
    predicted: bool,
    seen: (bool, bool),
    /// Moved by one Newton step from an iterate whose T was at its rounding
    /// bound: accepted here at that bound, whatever its step.
    settling: bool,
    /// The last two moves |Δτ| by a rational step or a bisection, newest first:
    /// a rational step longer than half the older one bisects instead (as
    /// Numerical Recipes' rtsafe), so that steps which bounce across two roots of
    /// one interval without closing in (a craft whose root 6 took 200) halve
    /// the bracket.
    steps: [f64; 2],
    /// A predicted root that its interval does not hold, or that did not
    /// converge in [`PREDICTED_ROUNDS`]: to be started afresh.
    failed: bool,
    result: Option<Root>,
}

/// Buffers of the root iteration, reusable across solutions (a sweep's worker
/// keeps one in its [`super::Continuation`]): the batch of one round's
/// evaluations (2 × roots × poles weights) and the d × d scratch.
#[derive(Default)]
pub struct Scratch {
    batch: Batch,
    work: Option<Work>,
}

/// d × d scratch.
struct Work {
    t: Vec<f64>,
    /// The LDLᵀ factors of T at the iterate (and their pivots), kept for the
    /// inverse-iteration solve at σ = 0.
    f: Vec<f64>,
    piv: Vec<Pivot>,
    /// Whether `f` is regular (a solve may use it).
    regular: bool,
    a: Vec<f64>,
    apiv: Vec<Pivot>,
    v: Vec<f64>,
    y: Vec<f64>,
    order: Vec<usize>,
    w: Vec<f64>,
    /// The scalar refinement of predictions.
    scalar: ScalarScratch,
    /// The roots beside a strongly coupled pole, refined at the end.
    beside: BesideScratch,
}

impl Work {
    fn new(d: usize) -> Self {
        let z = vec![0.0; d * d];
        Work {
            t: z.clone(),
            f: z.clone(),
            piv: Vec::with_capacity(d),
            regular: false,
            a: z.clone(),
            apiv: Vec::with_capacity(d),
            v: z,
            y: vec![0.0; d],
            order: vec![0; d],
            w: Vec::new(),
            scalar: ScalarScratch::default(),
            beside: BesideScratch::default(),
        }
    }
}

/// One pole's data for the start of the roots next to it.
struct AtPole {
    /// N(p_g): the number of roots left of p_g.
    count: usize,
    /// γ = cᵀR(p_g)⁻¹c for a rank-one pole (R: T(p_g) without its term), and
    /// R⁻¹c normalised: the null vector of the one-pole model.
    gamma: Option<(f64, Vec<f64>)>,
}

impl Secular {
    /// Every coupled root, ascending, with its null vector.
    pub fn roots(&self) -> Result<Vec<Root>> {
        self.roots_from(None, &mut Scratch::default())
    }

    /// Every coupled root, each started from `predicted[i]` (λ and a null
    /// vector: a sweep's previous points) when one of the right size is given.
    /// A prediction is only a start: the root is the one the counts at its own
    /// iterates prove to be root i, and a root its prediction's interval does
    /// not hold (or that converges slowly) is started afresh from the counts at
    /// the poles, which are then formed (they cost ≈ 10 % of a solution).
    pub fn roots_from(&self, predicted: Option<Vec<Root>>, scratch: &mut Scratch) -> Result<Vec<Root>> {
        let n = self.n_roots();
        if n == 0 {
            return Ok(Vec::new());
        }
        let Scratch { batch, work } = scratch;
        if work.as_ref().is_none_or(|w| w.y.len() != self.d) {
            *work = Some(Work::new(self.d));
        }
        let ws = work.as_mut().expect("scratch sized above");
        ws.beside.pending.clear();
        let mut done: Vec<Option<Root>> = vec![None; n];
        let usable = predicted.filter(|p| p.len() == n && p.iter().all(|r| r.u.len() == self.d));
        let afresh = match usable {
            Some(p) => {
                let (mut active, mut afresh) = (Vec::with_capacity(n), Vec::new());
                for (i, guess) in p.into_iter().enumerate() {
                    match self.start_near(i, guess) {
                        Some(s) => active.push(s),
                        None => afresh.push(i),
                    }
                }
                self.refine_starts(&mut active, ws);
                afresh.extend(self.iterate(active, &mut done, PREDICTED_ROUNDS, batch, ws)?);
                afresh
            }
            None => (0..n).collect(),
        };
        if !afresh.is_empty() {
            let at_poles = self.at_poles(batch, ws)?;
            let counts: Vec<usize> = at_poles.iter().map(|p| p.count).collect();
            let active = afresh
                .iter()
                .map(|&i| {
                    // Root i lies between the last pole with N(p) ≤ i and the next one
                    // (N(p_0) = 0 by interlacing, so there is always a last one).
                    let b = counts.partition_point(|&c| c <= i);
                    self.start(i, b.saturating_sub(1), &at_poles)
                })
                .collect();
            if let Some(&i) = self.iterate(active, &mut done, MAX_ITER, batch, ws)?.first() {
                return Err(CoreError::NoConvergence {
                    what: format!("secular equation, root {i}"),
                    iterations: MAX_ITER,
                });
            }
        }
        self.refine_beside_poles(&mut done, batch, &mut ws.beside);
        Ok(done.into_iter().flatten().collect())
    }

    /// Advance `active` in lockstep for at most `rounds` rounds, converged roots
    /// into `done`; returns the roots that failed or did not converge.
    fn iterate(
        &self,
        mut active: Vec<Iter>,
        done: &mut [Option<Root>],
        rounds: usize,
        batch: &mut Batch,
        ws: &mut Work,
    ) -> Result<Vec<usize>> {
        let mut failed = Vec::new();
        let (mut origin, mut tau) = (Vec::with_capacity(active.len()), Vec::with_capacity(active.len()));
        for _ in 0..rounds {
            if active.is_empty() {
                break;
            }
            origin.clear();
            origin.extend(active.iter().map(|s| s.origin));
            tau.clear();
            tau.extend(active.iter().map(|s| s.tau));
            self.eval_many(&origin, &tau, None, batch);
            // The d × d step compiled for the common sizes (locked or free hub,
            // no mechanism), so its loops unroll; any other d at run time.
            match self.d {
                3 => self.advance_all::<3>(&mut active, batch, ws)?,
                6 => self.advance_all::<6>(&mut active, batch, ws)?,
                _ => self.advance_all::<0>(&mut active, batch, ws)?,
            }
            active.retain_mut(|s| match s.result.take() {
                Some(root) => {
                    done[s.i] = Some(root);
                    false
                }
                None if s.failed => {
                    failed.push(s.i);
                    false
                }
                None => true,
            });
        }
        failed.extend(active.iter().map(|s| s.i));
        Ok(failed)
    }

    /// The bracket of root i in (p_a, p_{a+1}) as offsets from an origin o (a
    /// pole): the upper interlacing bound q + width is never formed as a float,
    /// so its offset keeps relative precision.
    fn bounds(&self, i: usize, a: usize, o: f64) -> (f64, f64) {
        let (q, width) = self.bracket(i);
        let lo = q.max(self.poles[a]) - o;
        let hi = self.poles.get(a + 1).map_or(f64::INFINITY, |p| p - o).min((q - o) + width);
        (lo, hi.max(lo))
    }

    /// Root i started at its prediction `p`, iterated from the pole of the
    /// prediction's interval nearer to it (and refined by
    /// [`Secular::refine_starts`] before its first evaluation); None when the
    /// prediction lies outside the interlacing bracket of root i or on a pole.
    fn start_near(&self, i: usize, p: Root) -> Option<Iter> {
        let x = p.lambda;
        let a = self.poles.partition_point(|&q| q < x).checked_sub(1)?;
        let origin = match self.poles.get(a + 1) {
            Some(&q) if q - x < x - self.poles[a] => q,
            _ => self.poles[a],
        };
        let (lo, hi) = self.bounds(i, a, origin);
        let tau = x - origin;
        (tau > lo && tau < hi).then(|| Iter {
            i,
            a,
            origin,
            tau,
            lo,
            hi,
            u: p.u.data.into(),
            guess: Some((0, 0.0)),
            predicted: true,
            seen: (false, false),
            settling: false,
            steps: [f64::INFINITY; 2],
            failed: false,
            result: None,
        })
    }

    /// Refine the starts of predicted roots on their scalar secular functions
    /// (`scalar.rs`), all at once, each within its bracket.
    fn refine_starts(&self, active: &mut [Iter], ws: &mut Work) {
        let (r_n, d) = (active.len(), self.d);
        let sc = &mut ws.scalar;
        sc.u.resize(r_n * d, 0.0);
        for (r, s) in active.iter().enumerate() {
            for c in 0..d {
                sc.u[r + c * r_n] = s.u[c];
            }
        }
        let origin: Vec<f64> = active.iter().map(|s| s.origin).collect();
        let mut tau: Vec<f64> = active.iter().map(|s| s.tau).collect();
        let lo: Vec<f64> = active.iter().map(|s| s.lo).collect();
        let hi: Vec<f64> = active.iter().map(|s| s.hi).collect();
        self.refine_on_vectors(&origin, &mut tau, &lo, &hi, sc);
        for (s, t) in active.iter_mut().zip(tau) {
            s.tau = t;
            self.reorigin(s);
        }
    }

    /// N(p_g) for every pole, and the one-pole model's γ. As σ → p_g⁻ the r_g
    /// eigenvalues of T along S_g go to +∞ and the others tend to those of
    /// ZᵀR(p_g)Z, with Z spanning the null space of S_g = V_g V_gᵀ; their
    /// nonpositive count is that of the bordered [[R, V_g], [V_gᵀ, 0]] less r_g
    /// (its inertia is ZᵀRZ's plus (r_g, r_g, 0)), from an LDLᵀ factorisation;
    /// for a rank-one pole with R regular, from R's own LDLᵀ and the sign of γ.
    fn at_poles(&self, batch: &mut Batch, ws: &mut Work) -> Result<Vec<AtPole>> {
        let d = self.d;
        self.eval_at_poles(batch);
        let mut bordered = Vec::new();
        let mut out = Vec::with_capacity(self.poles.len());
        for g in 0..self.poles.len() {
            let r = self.cum[g + 1] - self.cum[g];
            unpack(batch, g, d, &mut ws.t);
            let v = &self.basis[self.cum[g] * d..self.cum[g + 1] * d];
            // A rank-one pole: the LDLᵀ of R gives γ = vᵀR⁻¹v, and with it the
            // count (Haynsworth: In[[R, v], [vᵀ, 0]] = In(R) + In(−γ)).
            let single = (r == 1).then(|| {
                ws.a.copy_from_slice(&ws.t);
                ws.y.copy_from_slice(v);
                let (np, regular) = ldl(&mut ws.a, d, &mut ws.apiv);
                (regular && ldl_solve(&ws.a, d, &ws.apiv, &mut ws.y)).then(|| {
                    let gamma: f64 = v.iter().zip(&ws.y).map(|(a, b)| a * b).sum();
                    normalise(&mut ws.y).then(|| (np, gamma, ws.y.clone()))
                })
            });
            let single = single.flatten().flatten();
            let from_gamma =
                single.as_ref().and_then(|(np, gamma, _)| (np + usize::from(*gamma >= 0.0)).checked_sub(1));
            let nonpositive = if r == d {
                0
            } else if let Some(c) = from_gamma {
                c
            } else {
                let m = d + r;
                bordered.clear();
                bordered.resize(m * m, 0.0);
                for c in 0..d {
                    bordered[c * m..c * m + d].copy_from_slice(&ws.t[c * d..(c + 1) * d]);
                }
                for j in 0..r {
                    ws.y.copy_from_slice(&v[j * d..(j + 1) * d]);
                    normalise(&mut ws.y);
                    for (i, &x) in ws.y.iter().enumerate() {
                        bordered[i + (d + j) * m] = x;
                        bordered[d + j + i * m] = x;
                    }
                }
                nonpositive_count(&mut bordered, m, &mut ws.apiv).checked_sub(r).ok_or_else(|| {
                    CoreError::NoConvergence {
                        what: format!("inertia of the secular matrix at pole {g}"),
                        iterations: 1,
                    }
                })?
            };
            let gamma = single.map(|(_, gamma, u)| (gamma, u));
            out.push(AtPole { count: self.cum[g] - nonpositive, gamma });
        }
        Ok(out)
    }

    /// The starting point of root i in (p_a, p_{a+1}). Next to a rank-one pole p
    /// with coupling c, freezing the rest R of T at the pole leaves
    /// det(R + λ/(p − λ) c cᵀ) = 0 at λ − p = p γ/(1 − γ), γ = cᵀR⁻¹c (exact for
    /// a lone appendage, off by the change of R across the offset otherwise): the
    /// first root of the interval may start so from p_a, the last from p_{a+1};
    /// where neither fits, the j-th of the m roots starts at its share of the bracket.
    fn start(&self, i: usize, a: usize, at_poles: &[AtPole]) -> Iter {
        let b = a + 1;
        let bounds = |o: f64| self.bounds(i, a, o);
        let m = at_poles.get(b).map_or(self.n_roots(), |p| p.count) - at_poles[a].count;
        let j = i - at_poles[a].count;
        let model = |g: usize, right: bool| {
            let (gamma, u) = at_poles.get(g)?.gamma.as_ref()?;
            let p = self.poles[g];
            let tau = p * gamma / (1.0 - gamma);
            let (lo, hi) = bounds(p);
            let fits = *gamma < 1.0
                && (tau > 0.0) == right
                && tau != 0.0
                && tau > lo
                && tau < hi
                && !self.near_pole(a, p, tau);
            fits.then_some((p, tau, Some(u)))
        };
        let left = if j == 0 { model(a, true) } else { None };
        let right = if j + 1 == m { model(b, false) } else { None };
        let (origin, tau, u) = match (left, right) {
            (Some(l), Some(r)) if (r.1 / r.0).abs() < (l.1 / l.0).abs() => r,
            (Some(l), _) => l,
            (None, Some(r)) => r,
            (None, None) => {
                let (lo, hi) = bounds(self.poles[a]);
                let x = self.poles[a] + lo + (hi - lo) * (j + 1) as f64 / (m + 1) as f64;
                let origin = match self.poles.get(b) {
                    Some(&p) if p - x < x - self.poles[a] => p,
                    _ => self.poles[a],
                };
                (origin, x - origin, None)
            }
        };
        // The model's null vector belongs to the branch that vanishes at its root:
        // the top nonpositive one (k = ν) approached from the left, else the
        // lowest positive one; the count confirms or discards it.
        let guess = u.map(|_| (0, 0.0));
        let u = u.cloned().unwrap_or_else(|| vec![0.0; self.d]);
        let (lo, hi) = bounds(origin);
        Iter {
            i,
            a,
            origin,
            tau,
            lo,
            hi,
            u,
            guess,
            predicted: false,
            seen: (true, true),
            settling: false,
            steps: [f64::INFINITY; 2],
            failed: false,
            result: None,
        }
    }

    /// One step of every active root (row r of `batch` is root r's evaluation),
    /// with d = `D`, or `self.d` when `D` = 0.
    fn advance_all<const D: usize>(&self, active: &mut [Iter], batch: &Batch, ws: &mut Work) -> Result<()> {
        for (r, s) in active.iter_mut().enumerate() {
            self.advance::<D>(s, batch, r, ws)?;
        }
        Ok(())
    }

    /// One step of root `s` from its evaluation, row `r` of `batch`: narrow the
    /// bracket by the count, then a rational or Newton step on the branch the
    /// count names, or a bisection; sets `s.result` when converged.
    #[inline(always)]
    fn advance<const D: usize>(&self, s: &mut Iter, batch: &Batch, r: usize, ws: &mut Work) -> Result<()> {
        let d = if D == 0 { self.d } else { D };
        let x = s.origin + s.tau;
        unpack(batch, r, d, &mut ws.t);
        ws.f.copy_from_slice(&ws.t);
        let (nu, regular) = ldl(&mut ws.f, d, &mut ws.piv);
        ws.regular = regular;
        let nu = nu as isize;
        let below = self.cum[s.a + 1] as isize - nu;
        let target = s.i as isize;
        let moving_right = below <= target;
        // Between poles the branches rise monotonically: going right, root i is
        // where the (i − N(x))-th nonpositive eigenvalue from the top crosses 0.
        let k = if moving_right {
            s.lo = s.tau;
            s.seen.0 = true;
            nu - (target - below)
        } else {
            s.hi = s.tau;
            s.seen.1 = true;
            nu + (below - target)
        };
        let collapsed = s.hi - s.lo <= 4.0 * EPS * s.lo.abs().max(s.hi.abs()) || s.hi - s.lo <= COLLAPSE_FRACTION * x;
        // A predicted root whose interval cannot hold it (no branch of T to
        // follow, or a bracket that closed on a pole never evaluated).
        if s.predicted && (!(1..=d as isize).contains(&k) || (collapsed && !(s.seen.0 && s.seen.1))) {
            s.failed = true;
            return Ok(());
        }
        let start = s.guess.take();
        let settling = std::mem::take(&mut s.settling);
        if (1..=d as isize).contains(&k) {
            let shift = start.and_then(|(kp, sigma)| (kp == k || kp == 0).then_some(sigma));
            let t = eigenpair::<D>(ws, d, k as usize, nu as usize, shift, &mut s.u)?;
            let slope = packed_form(batch, r, d, &s.u);
            // Converged: a Newton step below 4 ulp of the offset, no room left,
            // or T at its rounding bound. That bound overstates T's actual
            // rounding where T's slope is small: an iterate there could be
            // 2e-10 of its offset off the root (2e-12 of λ, k off by 2e-9), so
            // unless its Newton step is below FINE_STEP it takes that step and
            // is accepted at the next iterate, within T's actual rounding.
            let newton = if slope > 0.0 { s.tau - t / slope } else { s.tau };
            let in_bracket = newton > s.lo && newton < s.hi;
            // T's rounding bound locates the root only to 8 ε scale / slope: an
            // iterate within that of a pole (where scale explodes: one 1e-25 from
            // a pole had a bound of 2e9, and T there is rounding) is no root's,
            // whatever its value; nor is one on a branch without a positive slope.
            let located = slope > 0.0 && 8.0 * EPS * batch.scale[r] / slope <= 0.5 * self.pole_gap(s);
            let at_rounding = t.abs() <= 8.0 * EPS * batch.scale[r] && located;
            let fine = slope > 0.0 && t.abs() <= FINE_STEP * s.tau.abs() * slope;
            if at_rounding && !(fine || settling) && in_bracket {
                s.tau = newton;
                s.settling = true;
                s.guess = Some((k, 0.0));
                self.reorigin(s);
                return Ok(());
            }
            if at_rounding || (slope > 0.0 && t.abs() <= 4.0 * EPS * s.tau.abs() * slope) || collapsed {
                // The last Newton step still moves λ to within T's actual rounding.
                let tau = if in_bracket { newton } else { s.tau };
                return self.end_at(s, tau, slope, batch.scale[r], ws);
            }
            if slope > 0.0 {
                // The top r_b branches run to +∞ at p_b, the bottom r_a to −∞ at p_a.
                let (ra, rb) =
                    (self.cum[s.a + 1] - self.cum[s.a], self.cum.get(s.a + 2).map_or(0, |c| c - self.cum[s.a + 1]));
                let pole = if moving_right {
                    self.poles.get(s.a + 1).filter(|_| k > (d - rb) as isize)
                } else {
                    Some(&self.poles[s.a]).filter(|_| k <= ra as isize)
                };
                let tn = rational_step(s.tau, t, slope, pole.map(|p| p - s.origin), moving_right);
                let closing = (tn - s.tau).abs() <= 0.5 * s.steps[1];
                if tn > s.lo && tn < s.hi && closing && !self.near_pole(s.a, s.origin, tn) {
                    if (tn - s.tau).abs() <= 2.0 * EPS * s.tau.abs() {
                        return self.end_at(s, tn, slope, batch.scale[r], ws);
                    }
                    s.steps = [(tn - s.tau).abs(), s.steps[0]];
                    s.tau = tn;
                    s.guess = Some((k, 0.0));
                    self.reorigin(s);
                    return Ok(());
                }
            }
            let mid = 0.5 * (s.lo + s.hi);
            s.guess = Some((k, t + slope.max(0.0) * (mid - s.tau)));
        }
        if collapsed {
            let tau = 0.5 * (s.lo + s.hi);
            let root = self.settle(s.origin, tau, &mut ws.w)?;
            return self.finish(s, root, tau, batch.scale[r], ws);
        }
        let mid = 0.5 * (s.lo + s.hi);
        s.steps = [(mid - s.tau).abs(), s.steps[0]];
        s.tau = mid;
        self.reorigin(s);
        Ok(())
    }

    /// (g, |p_g − x|) for the poles g of interval a, the distances formed in
    /// offsets from `origin` (x = origin + τ), so they keep relative precision.
    fn interval_gaps(&self, a: usize, origin: f64, tau: f64) -> impl Iterator<Item = (usize, f64)> + '_ {
        [a, a + 1]
            .into_iter()
            .filter(|&g| g < self.poles.len())
            .map(move |g| (g, ((self.poles[g] - origin) - tau).abs()))
    }

    /// Whether x = origin + τ in interval a is within [`POLE_GUARD`] λ tr S_g
    /// of either of its poles (a root's own offset from its pole is at least
    /// λ ‖c‖² · O(1), so only an iterate next to a strongly coupled pole that
    /// is not its root's is kept away).
    fn near_pole(&self, a: usize, origin: f64, tau: f64) -> bool {
        let x = origin + tau;
        self.interval_gaps(a, origin, tau).any(|(g, gap)| gap < POLE_GUARD * x * self.tr[g])
    }

    /// Distance from root `s`'s iterate to the nearer pole of its interval.
    fn pole_gap(&self, s: &Iter) -> f64 {
        self.interval_gaps(s.a, s.origin, s.tau).map(|(_, gap)| gap).fold(f64::INFINITY, f64::min)
    }

    /// Move the origin to the interval's other pole when the iterate is nearer
    /// to it, so the root ends up held in its offset from its nearest pole.
    fn reorigin(&self, s: &mut Iter) {
        let x = s.origin + s.tau;
        let near = match self.poles.get(s.a + 1) {
            Some(&p) if p - x < x - self.poles[s.a] => p,
            _ => self.poles[s.a],
        };
        if near != s.origin {
            let shift = s.origin - near;
            s.origin = near;
            s.tau += shift;
            s.lo += shift;
            s.hi += shift;
        }
    }

    /// End root `s` at offset `tau` from its origin with slope uᵀT'u = `slope`:
    /// the iterate's vector moves into the root ([`Secular::finish`]).
    fn end_at(&self, s: &mut Iter, tau: f64, slope: f64, scale: f64, ws: &mut Work) -> Result<()> {
        let u = DVector::from_vec(std::mem::take(&mut s.u));
        let root = Root { lambda: s.origin + tau, u, curvature: slope };
        self.finish(s, root, tau, scale, ws)
    }

    /// Store the converged `root`, at offset `tau` from `s.origin` (with
    /// relative precision, which root.λ − origin would lose); one that ended
    /// next to another pole is refined in its offset from that one
    /// ([`Secular::polish`]).
    ///
    /// T's entries carry the rounding of its largest terms (`scale`, e.g. a
    /// strongly coupled pole next to a root whose null vector is nearly
    /// orthogonal to that pole's coupling): where that bound is above
    /// [`CANCELLATION`] of the offset times the slope, λ, u and uᵀT'u are taken
    /// again from the complement of the origin's pole term (`beside.rs`), which
    /// carries no such cancellation (a root 2.4e-5 λ from a pole of ‖c‖² = 0.7
    /// had k off by 2e-9 from the packed T', one 3.6e-7 λ from a pole of
    /// ‖c‖² = 0.36 ω off by 2.5e-12).
    fn finish(&self, s: &mut Iter, root: Root, tau: f64, scale: f64, ws: &mut Work) -> Result<()> {
        let near_other = (root.lambda - s.origin).abs() > self.pole_distance(root.lambda)
            && self.pole_distance(root.lambda) <= POLISH_FRACTION * root.lambda;
        if near_other {
            s.result = Some(self.polish(root, s.origin + s.lo, s.origin + s.hi, &mut ws.w)?);
            return Ok(());
        }
        if EPS * scale > CANCELLATION * tau.abs() * root.curvature.abs() {
            // The origin is the interval's nearer pole (`reorigin`).
            if let Ok(g) = self.poles.binary_search_by(|p| p.total_cmp(&s.origin)) {
                let reach = 8.0 * EPS * scale / root.curvature.abs();
                ws.beside.pending.push(Pending::new(s.i, g, tau, reach));
            }
        }
        s.result = Some(root);
        Ok(())
    }
}

/// Eigenvalue k (1-based, ascending) of the symmetric `ws.t` (d × d), its unit
/// eigenvector left in `u`. With `shift`, one step of inverse iteration
/// (T − σI)y = u from the previous vector (without, two at σ = 0 from a fixed
/// one), accepted when the counts at θ ∓ ρ
/// (ρ the residual ‖Tu − θu‖, so an eigenvalue lies within ρ of the Rayleigh
/// quotient θ) isolate eigenvalue k there (ν = #{eigenvalues ≤ 0}); otherwise
/// a Jacobi decomposition. `D` = d where the step is compiled for it (0: d at
/// run time), so that the isolating counts can skip the pivoting.
#[inline(always)]
fn eigenpair<const D: usize>(
    ws: &mut Work,
    d: usize,
    k: usize,
    nu: usize,
    shift: Option<f64>,
    u: &mut [f64],
) -> Result<f64> {
    let Work { t, f, piv, regular, a, apiv, v, y, order, .. } = ws;
    // Without a previous vector: two steps at σ = 0 from a fixed vector with no
    // special direction (the branch is the one nearest 0 on its side).
    let (sigma, steps) = match shift {
        Some(sigma) => {
            y.copy_from_slice(u);
            (sigma, 1)
        }
        None => {
            y.iter_mut().enumerate().for_each(|(c, x)| *x = 1.0 + 0.1 * c as f64);
            (0.0, 2)
        }
    };
    // At σ = 0 the factors of T from the count serve; otherwise factor T − σI.
    let (factors, pivots, solvable) = if sigma == 0.0 {
        (&f[..], &piv[..], *regular)
    } else {
        a.copy_from_slice(t);
        (0..d).for_each(|c| a[c * d + c] -= sigma);
        let (_, reg) = ldl(a, d, apiv);
        (&a[..], &apiv[..], reg)
    };
    let iterated = solvable
        && (0..steps).all(|_| {
            let solved = ldl_solve(factors, d, pivots, y);
            normalise(y) && solved
        });
    if iterated {
        let (mut theta, mut t_norm) = (0.0, 0.0);
        for c in 0..d {
            let col = &t[c * d..(c + 1) * d];
            theta += y[c] * col.iter().zip(y.iter()).map(|(p, q)| p * q).sum::<f64>();
            t_norm += col.iter().map(|a| a * a).sum::<f64>();
        }
        let mut rho2 = 0.0;
        for rr in 0..d {
            let ty: f64 = (0..d).map(|c| t[rr + c * d] * y[c]).sum();
            rho2 += (ty - theta * y[rr]).powi(2);
        }
        let rho = rho2.sqrt() + 16.0 * EPS * t_norm.sqrt();
        let mut below = |at: f64, m: &mut [f64]| {
            if let Some(count) = (D > 0).then(|| count_unpivoted::<D>(t, at)).flatten() {
                return count;
            }
            m.copy_from_slice(t);
            (0..d).for_each(|c| m[c * d + c] -= at);
            nonpositive_count(m, d, apiv)
        };
        // #{≤ 0} = ν bounds one side for free when [θ − ρ, θ + ρ] lies on
        // the branch's side of 0 (k = ν below it, k = ν + 1 above).
        let isolated = if k == nu && theta + rho <= 0.0 {
            below(theta - rho, a) == k - 1
        } else if k == nu + 1 && theta - rho > 0.0 {
            below(theta + rho, a) == k
        } else {
            below(theta - rho, a) == k - 1 && below(theta + rho, a) == k
        };
        if isolated {
            u.copy_from_slice(y);
            return Ok(theta);
        }
    }
    a.copy_from_slice(t);
    v.iter_mut().for_each(|x| *x = 0.0);
    (0..d).for_each(|c| v[c * d + c] = 1.0);
    if !jacobi(a, v, d) {
        let (vals, vecs) = sym_eigen(&DMatrix::from_column_slice(d, d, t), "secular matrix T(λ)")?;
        u.copy_from_slice(vecs.column(k - 1).as_slice());
        return Ok(vals[k - 1]);
    }
    (0..d).for_each(|c| order[c] = c);
    let diag = |c: usize| a[c * d + c];
    order.sort_unstable_by(|&p, &q| diag(p).total_cmp(&diag(q)));
    let col = order[k - 1];
    u.copy_from_slice(&v[col * d..(col + 1) * d]);
    Ok(diag(col))
}

/// Scale `y` to unit length, by its largest entry first: a solve against a
/// nearly singular T returns entries near 1/ε² (an appendage coupled by 1e-100
/// to an axis), whose squares would overflow to ∞ and leave y = 0. False when y
/// is zero or not finite.
fn normalise(y: &mut [f64]) -> bool {
    let big = y.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(big > 0.0 && y.iter().all(|x| x.is_finite())) {
        return false;
    }
    y.iter_mut().for_each(|x| *x /= big);
    let norm = y.iter().map(|x| x * x).sum::<f64>().sqrt();
    y.iter_mut().for_each(|x| *x /= norm);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::standard_form;
    use crate::structured::hybrid::Groups;

    /// d × n couplings with no structure, ‖C‖² ≈ `strength`, and n distinct poles.
    fn secular(d: usize, n: usize, strength: f64) -> (Secular, DMatrix<f64>, Vec<f64>) {
        let c = DMatrix::from_fn(d, n, |r, j| ((r * 31 + j * 7) as f64 * 0.71 + 0.3).sin() / (n as f64).sqrt());
        let (s, _) = sym_eigen(&(&c * c.transpose()), "test").unwrap();
        let c = c * (strength / s[d - 1]).sqrt();
        let poles: Vec<f64> = (0..n).map(|j| 1.0 + 0.37 * j as f64 + 0.1 * (j as f64).sin()).collect();
        let mut groups = Groups::new(d);
        (0..n).for_each(|j| groups.push(poles[j], c.column(j).as_slice()));
        (Secular::new(groups, strength), c, poles)
    }

    /// The eigenvalues of Λη = μ(I − CᵀC)η, dense.
    fn dense(c: &DMatrix<f64>, poles: &[f64]) -> Vec<f64> {
        let n = poles.len();
        let m = DMatrix::identity(n, n) - c.transpose() * c;
        let (k, _) = standard_form(&DMatrix::from_diagonal(&DVector::from_column_slice(poles)), &m, "test").unwrap();
        sym_eigen(&k, "test").unwrap().0
    }

    #[test]
    fn pole_counts_and_roots_match_the_dense_spectrum() {
        // d = 3 and 6 take the compiled step, 4 the run-time one; strong coupling
        // makes R(p_g) indefinite, so the sign of γ decides the counts.
        for (d, n, strength) in [(3, 12, 0.5), (4, 20, 0.8), (6, 30, 0.6), (6, 30, 0.95)] {
            let (sec, c, poles) = secular(d, n, strength);
            let mu = dense(&c, &poles);
            let mut ws = Work::new(d);
            let at = sec.at_poles(&mut Batch::default(), &mut ws).unwrap();
            for (g, p) in at.iter().enumerate() {
                let expect = mu.iter().filter(|&&m| m < poles[g]).count();
                assert_eq!(p.count, expect, "d {d}, ‖C‖² {strength}: N(p_{g})");
            }
            let roots = sec.roots().unwrap();
            assert_eq!(roots.len(), n);
            for (r, m) in roots.iter().zip(&mu) {
                assert!((r.lambda - m).abs() <= 1e-12 * m, "d {d}: {} vs {m}", r.lambda);
            }
        }
    }

    #[test]
    fn predicted_starts_give_the_roots_of_cold_starts_however_poor() {
        for (d, n, strength) in [(3, 12, 0.5), (4, 20, 0.8), (6, 40, 0.6), (6, 30, 0.95)] {
            let (sec, _, _) = secular(d, n, strength);
            let cold = sec.roots().unwrap();
            let shifted = |by: usize| -> Vec<Root> { (0..n).map(|i| cold[(i + by) % n].clone()).collect() };
            let with_lambda = |f: &dyn Fn(usize, f64) -> f64| -> Vec<Root> {
                cold.iter().enumerate().map(|(i, r)| Root { lambda: f(i, r.lambda), ..r.clone() }).collect()
            };
            let cases: Vec<(&str, Vec<Root>)> = vec![
                ("exact", cold.clone()),
                ("1e-6 off", with_lambda(&|_, l| l * (1.0 + 1e-6))),
                ("neighbour's root", shifted(1)),
                ("three roots on", shifted(3)),
                ("all at the first root", with_lambda(&|_, _| cold[0].lambda)),
                ("on a pole", with_lambda(&|i, _| sec.poles[i.min(sec.poles.len() - 1)])),
                ("beyond every pole", with_lambda(&|_, l| 1e3 * l)),
                ("not a number", with_lambda(&|_, _| f64::NAN)),
            ];
            let mut scratch = Scratch::default();
            for (what, guess) in cases {
                let warm = sec.roots_from(Some(guess), &mut scratch).unwrap();
                assert_eq!(warm.len(), n, "{what}");
                for (w, c) in warm.iter().zip(&cold) {
                    // Both are zeros of T to its rounding (ε · scale / slope: 3e-14 λ for
                    // the root far above the poles at ‖C‖² = 0.95, whose slope is small).
                    assert!(
                        (w.lambda - c.lambda).abs() <= 1e-13 * c.lambda,
                        "d {d}, {what}: {} vs {}",
                        w.lambda,
                        c.lambda
                    );
                    assert!((w.curvature / c.curvature - 1.0).abs() < 1e-11, "d {d}, {what}: slope");
                    assert!((w.u.dot(&c.u).abs() - 1.0).abs() < 1e-11, "d {d}, {what}: null vector");
                }
            }
        }
    }

    #[test]
    fn a_lone_weak_pole_keeps_its_slope_to_relative_precision() {
        // One appendage: the root λ = p/(1 − γ) lies on the interlacing bound,
        // γ p/(1 − γ) above the pole; T'(λ)'s form is p γ/(λ − p)². With the bound
        // formed as the float p/(1 − γ) its ulp cut the bracket short of the
        // root (slope off by 5e-5 at γ = 1e-12, k by 1e-9 at γ = 1e-7).
        let p = 1.2277e7_f64;
        for gamma in [1e-3_f64, 1.2e-7, 1e-12, 1e-14] {
            let c = DMatrix::from_column_slice(3, 1, &[0.0, 0.8 * gamma.sqrt(), 0.6 * gamma.sqrt()]);
            let g2 = c.norm_squared();
            let mut groups = Groups::new(3);
            groups.push(p, c.as_slice());
            let sec = Secular::new(groups, g2);
            let roots = sec.roots().unwrap();
            let offset = p * g2 / (1.0 - g2);
            let slope = p * g2 / (offset * offset);
            assert!(
                (roots[0].curvature / slope - 1.0).abs() < 1e-14,
                "γ {gamma:e}: {}",
                roots[0].curvature / slope - 1.0
            );
        }
    }
}
