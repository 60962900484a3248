//! Refinement between grid points, batched: the zeros of signed quantities on
//! segments (boundaries: the LFS margin, a mode's significance, the dominant
//! mode) and the minima of a mode's ω, k or α_c, each by new solves of the
//! sweep's description at the parameter values it asks for.
//!
//! A [`Sweep`] resolves its parameter paths once; every task here only sets
//! the swept values and solves (the dense route reuses the elements no target
//! touches), one rayon worker per task, so a batch of thousands of tasks over
//! all lines and modes costs its solves and nothing per evaluation beyond them.
//!
//! Zeros are located by Brent's method (Brent 1973, ch. 4, `zeroin`): bisection
//! safeguards inverse quadratic interpolation, so a bracketed zero is found in at
//! most about log₂(1/tol)² evaluations and, for a smooth quantity, in a handful.
//! Minima by Brent's `fmin` (ch. 5): golden section safeguarding parabolic steps.
//!
//! Mode identity along a segment: mode `rank` (in frequency order) at the
//! segment's start, followed either by frequency rank ([`Follow::Frequency`]:
//! the eigenvalue branches, continuous in the parameters) or by mode shape
//! ([`Follow::Shapes`]: MAC against the start's shapes, [`tracking::match_modes`]).

use super::{tracking, Sweep, Worker};
use crate::brent::{minimize, Start, GOLD};
use crate::error::{CoreError, Result};
use crate::modal::ModalSolution;
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::f64::consts::PI;

/// π²/4: the least k of a significant mode (the paper's eq. 25).
const K_THRESHOLD: f64 = PI * PI / 4.0;

/// A mode's value refined at its minimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Value {
    Omega,
    K,
    AlphaC,
}

/// A signed quantity whose zero is a boundary, or a value to minimise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// The craft's LFS margin S = maxᵢ min(kᵢ/(π²/4) − 1, 2kᵢ/(ωᵢ² t_ref²) − 1)
    /// about `axis` (−1 without modes): ≥ 0 exactly where the craft is an LFS.
    LfsMargin { axis: usize },
    /// Mode `rank`'s significance margin min(k/(π²/4) − 1, 2k/(ω² t_ref²) − 1).
    Significance { rank: usize, axis: usize },
    /// (α_a − α_m)/(α_a + α_m) of mode a = `rank` against the largest α_m of
    /// the other modes: > 0 exactly where mode a is dominant (0 when no mode is
    /// excited).
    Dominance { rank: usize, axis: usize },
    /// A mode's ω (rad/s), k or α_c (rad) about `axis`.
    Mode { rank: usize, value: Value, axis: usize },
    /// ω_{r+1} − ω_r (rad/s) of the frequency branches r = `rank` and r + 1:
    /// its minima are where two modes cross (≈ 0) or veer (> 0).
    Gap { rank: usize },
}

/// How a mode is followed from a segment's start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Follow {
    Frequency,
    Shapes,
}

/// A zero of `quantity` on the segment `start + t (end − start)`, t ∈ [0, 1],
/// wanted to `tol` in t.
#[derive(Debug, Clone, PartialEq)]
pub struct RootTask {
    pub start: Vec<f64>,
    pub end: Vec<f64>,
    pub quantity: Quantity,
    pub tol: f64,
}

/// A minimum of `quantity` on the path `at + s (hi − at)` (s ≥ 0) or
/// `at + s (at − lo)` (s < 0), s ∈ [−1, 1], wanted to `tol` in s.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimumTask {
    pub lo: Vec<f64>,
    pub at: Vec<f64>,
    pub hi: Vec<f64>,
    pub quantity: Quantity,
    pub tol: f64,
    /// The quantity at `lo` and `hi` when known (the grid's values): the search
    /// then starts with the parabola through the three points instead of a
    /// golden-section step, two to three times fewer solves on smooth minima.
    pub ends: Option<(f64, f64)>,
}

/// A located point: its position (t or s), the quantity there and the number
/// of solves it took. A root task whose ends do not bracket a sign change gets
/// `position` NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Located {
    pub position: f64,
    pub value: f64,
    pub solves: usize,
}

/// The solves of one task: the worker's description, and the mode followed.
struct Probe<'a> {
    sweep: &'a Sweep,
    worker: &'a mut Worker,
    quantity: Quantity,
    follow: Follow,
    /// Mode shapes at the task's reference point (following by shape).
    origin: Option<DMatrix<f64>>,
    solves: usize,
}

impl Probe<'_> {
    fn solve(&mut self, values: &[f64]) -> Result<ModalSolution> {
        self.solves += 1;
        self.sweep.solve_values(self.worker, values)
    }

    /// Solve the reference point (its shapes anchor the followed mode).
    fn anchor(&mut self, values: &[f64]) -> Result<f64> {
        let sol = self.solve(values)?;
        let v = self.quantity_of(&sol, None);
        if self.follow == Follow::Shapes && needs_mode(self.quantity) {
            self.origin = Some(sol.shapes);
        }
        Ok(v)
    }

    fn eval(&mut self, values: &[f64]) -> Result<f64> {
        let sol = self.solve(values)?;
        let rank = match (&self.origin, mode_rank(self.quantity)) {
            (Some(origin), Some(rank)) => {
                let (from, _) = tracking::match_modes(origin, &sol.shapes, self.sweep.opts.mac_min);
                from.iter().position(|&p| p == rank)
            }
            _ => None,
        };
        Ok(self.quantity_of(&sol, rank))
    }

    /// The quantity at `sol`, mode `rank` (default: the task's own rank).
    fn quantity_of(&self, sol: &ModalSolution, rank: Option<usize>) -> f64 {
        let t2 = self.sweep.opts.reference_time * self.sweep.opts.reference_time;
        let f = self.sweep.opts.f;
        let margin = |w: f64, k: f64| (k / K_THRESHOLD - 1.0).min(2.0 * k / (w * w * t2) - 1.0);
        match self.quantity {
            Quantity::LfsMargin { axis } => {
                let k = sol.axis(axis).k;
                sol.omega.iter().zip(&k).map(|(&w, &k)| margin(w, k)).fold(-1.0, f64::max)
            }
            Quantity::Significance { rank: r, axis } => {
                let r = rank.unwrap_or(r);
                margin(sol.omega[r], sol.axis(axis).k[r])
            }
            Quantity::Dominance { rank: r, axis } => {
                let r = rank.unwrap_or(r);
                let k = sol.axis(axis).k;
                let alpha: Vec<f64> = sol.omega.iter().zip(&k).map(|(&w, &k)| k / (w * w)).collect();
                let other = alpha.iter().enumerate().filter(|&(j, _)| j != r).map(|(_, &a)| a).fold(0.0, f64::max);
                let sum = alpha[r] + other;
                if sum > 0.0 {
                    (alpha[r] - other) / sum
                } else {
                    0.0
                }
            }
            Quantity::Gap { rank: r } => sol.omega[r + 1] - sol.omega[r],
            Quantity::Mode { rank: r, value, axis } => {
                let r = rank.unwrap_or(r);
                let w = sol.omega[r];
                match value {
                    Value::Omega => w,
                    Value::K => sol.axis(axis).k[r],
                    Value::AlphaC => f * sol.axis(axis).k[r] / (w * w),
                }
            }
        }
    }
}

fn mode_rank(q: Quantity) -> Option<usize> {
    match q {
        Quantity::LfsMargin { .. } | Quantity::Gap { .. } => None,
        Quantity::Significance { rank, .. } | Quantity::Dominance { rank, .. } | Quantity::Mode { rank, .. } => {
            Some(rank)
        }
    }
}

fn needs_mode(q: Quantity) -> bool {
    mode_rank(q).is_some()
}

fn lerp(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(&x, &y)| x + t * (y - x)).collect()
}

impl Sweep {
    /// The modal solution with the targets set to `values` (one per target),
    /// on `w`'s description, solved afresh (no continuation). Errors are the
    /// point's own (the caller says where refinement was).
    fn solve_values(&self, w: &mut Worker, values: &[f64]) -> Result<ModalSolution> {
        for (target, &v) in self.targets.iter().zip(values) {
            for (&j, &s) in target.indices.iter().zip(&target.scales) {
                w.ws.set(j, s * v)?;
            }
        }
        let sol = self.modal(&w.ws, &mut w.cache, None)?;
        if sol.n_modes() != self.n_modes {
            return Err(CoreError::Degenerate {
                path: "sweeps".into(),
                reason: format!(
                    "the number of flexure modes changes from {} to {} between grid points",
                    self.n_modes,
                    sol.n_modes()
                ),
            });
        }
        Ok(sol)
    }

    fn check_task(&self, name: &str, parts: &[&[f64]], q: Quantity, tol: f64, follow: Follow) -> Result<()> {
        let n = self.targets.len();
        if follow == Follow::Shapes && self.opts.track.is_none() && needs_mode(q) {
            // Following by shape needs the shapes, which a sweep computes when tracking.
            return Err(CoreError::invalid(name, "following a mode by shape needs a sweep built with track = Some(_)"));
        }
        if parts.iter().any(|p| p.len() != n || p.iter().any(|v| !v.is_finite())) {
            return Err(CoreError::invalid(name, format!("every point needs {n} finite values")));
        }
        let (rank, axis) = match q {
            Quantity::LfsMargin { axis } => (None, axis),
            Quantity::Gap { rank } => (Some(rank + 1), 0),
            Quantity::Significance { rank, axis }
            | Quantity::Dominance { rank, axis }
            | Quantity::Mode { rank, axis, .. } => (Some(rank), axis),
        };
        if axis > 2 {
            return Err(CoreError::invalid(name, format!("axis must be 0, 1 or 2, got {axis}")));
        }
        if let Some(r) = rank.filter(|&r| r >= self.n_modes) {
            return Err(CoreError::invalid(name, format!("mode {r} does not exist ({} modes)", self.n_modes)));
        }
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(CoreError::invalid(name, format!("tolerance must be finite and > 0, got {tol}")));
        }
        Ok(())
    }

    fn new_worker(&self) -> Worker {
        Worker::new(&self.base)
    }

    /// The zero of each task's quantity on its segment, in parallel.
    ///
    /// # Errors
    /// A malformed task, or the error of a failing solve.
    pub fn roots(&self, tasks: &[RootTask], follow: Follow) -> Result<Vec<Located>> {
        for t in tasks {
            self.check_task("segments", &[&t.start, &t.end], t.quantity, t.tol, follow)?;
        }
        self.batch(
            tasks,
            follow,
            |t| t.quantity,
            |probe, task| {
                let f0 = probe.anchor(&task.start)?;
                let f1 = probe.eval(&task.end)?;
                let at = |p: &mut Probe<'_>, t: f64| p.eval(&lerp(&task.start, &task.end, t));
                zeroin(probe, at, f0, f1, task.tol)
            },
        )
    }

    /// The minimum of each task's quantity on its two-piece path, in parallel.
    ///
    /// # Errors
    /// A malformed task, or the error of a failing solve.
    pub fn minima(&self, tasks: &[MinimumTask], follow: Follow) -> Result<Vec<Located>> {
        for t in tasks {
            self.check_task("minima", &[&t.lo, &t.at, &t.hi], t.quantity, t.tol, follow)?;
        }
        self.batch(
            tasks,
            follow,
            |t| t.quantity,
            |probe, task| {
                let centre = probe.anchor(&task.at)?;
                let path = |s: f64| if s >= 0.0 { lerp(&task.at, &task.hi, s) } else { lerp(&task.at, &task.lo, -s) };
                let start = task.ends.map(|(lo, hi)| (centre, lo, hi));
                let f = |p: &mut Probe<'_>, s: f64| p.eval(&path(s));
                let (s, v) = fmin(probe, f, -1.0, 1.0, task.tol, start)?;
                Ok(if centre <= v { (0.0, centre) } else { (s, v) })
            },
        )
    }

    /// `run` on every task in parallel, one worker (description, element cache)
    /// per rayon job: (position, value) and the solves each took.
    fn batch<T: Sync>(
        &self,
        tasks: &[T],
        follow: Follow,
        quantity: impl Fn(&T) -> Quantity + Sync,
        run: impl Fn(&mut Probe<'_>, &T) -> Result<(f64, f64)> + Sync,
    ) -> Result<Vec<Located>> {
        tasks
            .par_iter()
            .map_init(
                || self.new_worker(),
                |w, task| {
                    let mut probe =
                        Probe { sweep: self, worker: w, quantity: quantity(task), follow, origin: None, solves: 0 };
                    let (position, value) = run(&mut probe, task)?;
                    Ok(Located { position, value, solves: probe.solves })
                },
            )
            .collect()
    }
}

/// Brent's zeroin on [0, 1] with f(0) = `f0`, f(1) = `f1`: (t, f(t)), the
/// bracket narrowed to `tol`; t = NaN when f0 and f1 have the same sign. A
/// zero at an end (f = 0 there) is that end.
fn zeroin<P>(
    p: &mut P,
    mut f: impl FnMut(&mut P, f64) -> Result<f64>,
    f0: f64,
    f1: f64,
    tol: f64,
) -> Result<(f64, f64)> {
    let (mut a, mut b, mut fa, mut fb) = (0.0_f64, 1.0_f64, f0, f1);
    if fa == 0.0 {
        return Ok((a, fa));
    }
    if fb == 0.0 {
        return Ok((b, fb));
    }
    if !(fa.is_finite() && fb.is_finite()) || (fa > 0.0) == (fb > 0.0) {
        return Ok((f64::NAN, f64::NAN));
    }
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    loop {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol1 || fb == 0.0 {
            return Ok((b, fb));
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Secant or inverse quadratic interpolation.
            let s = fb / fa;
            let (mut pp, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let (q0, r) = (fa / fc, fb / fc);
                (s * (2.0 * m * q0 * (q0 - r) - (b - a) * (r - 1.0)), (q0 - 1.0) * (r - 1.0) * (s - 1.0))
            };
            if pp > 0.0 {
                q = -q;
            } else {
                pp = -pp;
            }
            if 2.0 * pp < (3.0 * m * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = pp / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(m) };
        fb = f(p, b)?;
    }
}

/// Brent's fmin on [lo, hi]: (x, f(x)) with x to about `tol` (and √ε
/// relative, below which a minimum is flat in double precision). With `start` =
/// (f(mid), f(lo), f(hi)) known, the search starts from those three points.
fn fmin<P>(
    p: &mut P,
    f: impl FnMut(&mut P, f64) -> Result<f64>,
    lo: f64,
    hi: f64,
    tol: f64,
    start: Option<(f64, f64, f64)>,
) -> Result<(f64, f64)> {
    let start = match start {
        Some((mid, fl, fh)) if mid.is_finite() && fl.is_finite() && fh.is_finite() => {
            Start::Parabola { mid, lo: fl, hi: fh }
        }
        _ => Start::At(lo + GOLD * (hi - lo)),
    };
    minimize(p, f, lo, hi, start, |x| f64::EPSILON.sqrt() * x.abs() + tol / 3.0, usize::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(f: impl Fn(f64) -> f64) -> impl FnMut(&mut usize, f64) -> Result<f64> {
        move |n: &mut usize, t: f64| {
            *n += 1;
            Ok(f(t))
        }
    }

    #[test]
    fn zeroin_finds_a_smooth_zero_in_few_steps() {
        let g = |t: f64| (t - 0.3141592653589793).sin() * (1.0 + t * t);
        let mut n = 0;
        let (t, _) = zeroin(&mut n, count(g), g(0.0), g(1.0), 1e-12).unwrap();
        assert!((t - 0.3141592653589793).abs() < 1e-12);
        assert!(n < 12, "{n} evaluations");
    }

    #[test]
    fn zeroin_reports_no_bracket_as_nan() {
        let mut n = 0;
        let (t, _) = zeroin(&mut n, count(|t| 1.0 + t), 1.0, 2.0, 1e-9).unwrap();
        assert!(t.is_nan());
        assert_eq!(n, 0);
    }

    #[test]
    fn zeroin_bisects_a_step() {
        // A jump, not a zero: bisection's safeguard still closes the bracket on it.
        let g = |t: f64| if t < 0.7 { -1.0 } else { 1.0 };
        let mut n = 0;
        let (t, _) = zeroin(&mut n, count(g), -1.0, 1.0, 1e-10).unwrap();
        assert!((t - 0.7).abs() < 1e-10);
    }

    #[test]
    fn fmin_finds_an_off_centre_minimum() {
        let g = |s: f64| (s - 0.123456789).powi(2) + 2.0;
        let mut n = 0;
        let (s, v) = fmin(&mut n, count(g), -1.0, 1.0, 1e-10, None).unwrap();
        assert!((s - 0.123456789).abs() < 1e-7, "{s}");
        assert!((v - 2.0).abs() < 1e-13);
        assert!(n < 30, "{n} evaluations");
    }

    #[test]
    fn fmin_finds_a_kink() {
        let g = |s: f64| (s + 0.4).abs();
        let mut n = 0;
        let (s, _) = fmin(&mut n, count(g), -1.0, 1.0, 1e-10, None).unwrap();
        assert!((s + 0.4).abs() < 1e-9, "{s}");
    }

    #[test]
    fn fmin_started_from_three_points_takes_fewer_steps() {
        let g = |s: f64| (s - 0.3).powi(2) * (1.0 + 0.2 * s);
        let (mut cold, mut warm) = (0, 0);
        let (s0, _) = fmin(&mut cold, count(g), -1.0, 1.0, 1e-10, None).unwrap();
        let (s1, _) = fmin(&mut warm, count(g), -1.0, 1.0, 1e-10, Some((g(0.0), g(-1.0), g(1.0)))).unwrap();
        assert!((s0 - 0.3).abs() < 1e-7 && (s1 - 0.3).abs() < 1e-7, "{s0} {s1}");
        assert!(warm < cold, "{warm} solves started from the grid, {cold} cold");
    }
}
