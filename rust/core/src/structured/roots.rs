//! The roots of the secular matrix, all at once.
//!
//! Every root starts in its pole-free interval (from the counts at the poles)
//! at the zero of a one-pole model, and all unconverged roots advance in
//! lockstep: one matrix product evaluates T and T' at every iterate
//! ([`Secular::eval_many`]), then each root takes one safeguarded step on a
//! d × d matrix with no allocation (a warm-started Jacobi sweep names the branch
//! and its slope). Each root is iterated in its offset τ = λ − p from the pole
//! p its model starts from, so the distance to that pole, and the k that
//! depends on it, keep relative precision however weakly the appendage couples.

use super::secular::{Batch, Root, Secular, EPS, MAX_ITER, POLISH_FRACTION};
use super::small::{congruence, jacobi, nonpositive_count, rational_step, solve};
use crate::error::{CoreError, Result};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, DVector};

/// A bracket narrower than this fraction of λ is collapsed even when it does not
/// contain the origin's rounding (a root whose offset underflows the model).
const COLLAPSE_FRACTION: f64 = 1e-30;

/// One root being iterated: x = origin + τ, bracket [lo, hi] in τ.
struct Iter {
    i: usize,
    /// The interval (p_a, p_{a+1}) that holds the root.
    a: usize,
    origin: f64,
    tau: f64,
    lo: f64,
    hi: f64,
    /// Eigenvectors of T at the previous iterate, column-major d × d.
    v: Vec<f64>,
    result: Option<Root>,
}

/// Per-call d × d scratch.
struct Work {
    t: Vec<f64>,
    a: Vec<f64>,
    tmp: Vec<f64>,
    order: Vec<usize>,
    w: Vec<f64>,
}

impl Work {
    fn new(d: usize) -> Self {
        Work { t: vec![0.0; d * d], a: vec![0.0; d * d], tmp: vec![0.0; d * d], order: vec![0; d], w: Vec::new() }
    }
}

/// One pole's data for the start of the roots next to it.
struct AtPole {
    /// N(p_g): the number of roots left of p_g.
    count: usize,
    /// γ = cᵀR(p_g)⁻¹c for a rank-one pole (R: T(p_g) without its term).
    gamma: Option<f64>,
}

impl Secular {
    /// Every coupled root, ascending, with its null vector.
    pub fn roots(&self) -> Result<Vec<Root>> {
        let n = self.n_roots();
        if n == 0 {
            return Ok(Vec::new());
        }
        let mut batch = Batch::default();
        let mut ws = Work::new(self.d);
        let at_poles = self.at_poles(&mut batch, &mut ws)?;
        let counts: Vec<usize> = at_poles.iter().map(|p| p.count).collect();
        let mut active: Vec<Iter> = (0..n)
            .map(|i| {
                // Root i lies between the last pole with N(p) ≤ i and the next one
                // (N(p_0) = 0 by interlacing, so there is always a last one).
                let b = counts.partition_point(|&c| c <= i);
                self.start(i, b.saturating_sub(1), &at_poles)
            })
            .collect();
        let mut done: Vec<Option<Root>> = (0..n).map(|_| None).collect();
        let mut pts = Vec::with_capacity(n);
        for _ in 0..MAX_ITER {
            if active.is_empty() {
                break;
            }
            pts.clear();
            pts.extend(active.iter().map(|s| (s.origin, s.tau)));
            self.eval_many(&pts, &mut batch);
            for (r, s) in active.iter_mut().enumerate() {
                self.advance(s, &batch, r, &mut ws)?;
            }
            active.retain_mut(|s| match s.result.take() {
                Some(root) => {
                    done[s.i] = Some(root);
                    false
                }
                None => true,
            });
        }
        if let Some(s) = active.first() {
            return Err(CoreError::NoConvergence {
                what: format!("secular equation, root {}", s.i),
                iterations: MAX_ITER,
            });
        }
        Ok(done.into_iter().flatten().collect())
    }

    /// N(p_g) for every pole, and the one-pole model's γ. As σ → p_g⁻ the r_g
    /// eigenvalues of T along S_g go to +∞ and the others tend to those of
    /// ZᵀR(p_g)Z, with Z spanning the null space of S_g = V_g V_gᵀ; their
    /// nonpositive count is that of the bordered [[R, V_g], [V_gᵀ, 0]] less r_g
    /// (its inertia is ZᵀRZ's plus (r_g, r_g, 0)), from an LDLᵀ factorisation.
    fn at_poles(&self, batch: &mut Batch, ws: &mut Work) -> Result<Vec<AtPole>> {
        let d = self.d;
        self.eval_at_poles(batch);
        let mut bordered = Vec::new();
        let mut out = Vec::with_capacity(self.poles.len());
        for g in 0..self.poles.len() {
            let r = self.cum[g + 1] - self.cum[g];
            unpack(batch, g, d, &mut ws.t);
            let v = &self.basis[self.cum[g] * d..self.cum[g + 1] * d];
            let nonpositive = if r == d {
                0
            } else {
                let m = d + r;
                bordered.clear();
                bordered.resize(m * m, 0.0);
                for c in 0..d {
                    bordered[c * m..c * m + d].copy_from_slice(&ws.t[c * d..(c + 1) * d]);
                }
                for j in 0..r {
                    let col = &v[j * d..(j + 1) * d];
                    let norm = col.iter().map(|x| x * x).sum::<f64>().sqrt();
                    for (i, &x) in col.iter().enumerate() {
                        bordered[i + (d + j) * m] = x / norm;
                        bordered[d + j + i * m] = x / norm;
                    }
                }
                nonpositive_count(&mut bordered, m).checked_sub(r).ok_or_else(|| CoreError::NoConvergence {
                    what: format!("inertia of the secular matrix at pole {g}"),
                    iterations: 1,
                })?
            };
            let gamma = (r == 1).then(|| {
                ws.a.copy_from_slice(&ws.t);
                ws.tmp[..d].copy_from_slice(v);
                solve(&mut ws.a, &mut ws.tmp[..d], d).then(|| v.iter().zip(&ws.tmp[..d]).map(|(a, b)| a * b).sum())
            });
            out.push(AtPole { count: self.cum[g] - nonpositive, gamma: gamma.flatten() });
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
        let (lo0, mut hi) = self.bracket(i);
        let lo = lo0.max(self.poles[a]);
        if let Some(&p) = self.poles.get(b) {
            hi = hi.min(p);
        }
        let m = at_poles.get(b).map_or(self.n_roots(), |p| p.count) - at_poles[a].count;
        let j = i - at_poles[a].count;
        let model = |g: usize, right: bool| {
            let gamma = at_poles.get(g)?.gamma?;
            let p = self.poles[g];
            let tau = p * gamma / (1.0 - gamma);
            let fits = gamma < 1.0 && (tau > 0.0) == right && tau != 0.0 && p + tau > lo && p + tau < hi;
            fits.then_some((p, tau))
        };
        let left = if j == 0 { model(a, true) } else { None };
        let right = if j + 1 == m { model(b, false) } else { None };
        let (origin, tau) = match (left, right) {
            (Some(l), Some(r)) if (r.1 / r.0).abs() < (l.1 / l.0).abs() => r,
            (Some(l), _) => l,
            (None, Some(r)) => r,
            (None, None) => {
                let x = lo + (hi - lo) * (j + 1) as f64 / (m + 1) as f64;
                let origin = match self.poles.get(b) {
                    Some(&p) if p - x < x - self.poles[a] => p,
                    _ => self.poles[a],
                };
                (origin, x - origin)
            }
        };
        let d = self.d;
        let mut v = vec![0.0; d * d];
        (0..d).for_each(|k| v[k * d + k] = 1.0);
        Iter { i, a, origin, tau, lo: lo - origin, hi: hi - origin, v, result: None }
    }

    /// One step of root `s` from its evaluation, row `r` of `batch`: narrow the
    /// bracket by the count, then a rational or Newton step on the branch the
    /// count names, or a bisection; sets `s.result` when converged.
    fn advance(&self, s: &mut Iter, batch: &Batch, r: usize, ws: &mut Work) -> Result<()> {
        let d = self.d;
        let x = s.origin + s.tau;
        unpack(batch, r, d, &mut ws.t);
        congruence(&ws.t, &s.v, d, &mut ws.tmp, &mut ws.a);
        if !jacobi(&mut ws.a, &mut s.v, d) {
            let (vals, vecs) = sym_eigen(&DMatrix::from_column_slice(d, d, &ws.t), "secular matrix T(λ)")?;
            s.v.copy_from_slice(vecs.as_slice());
            ws.a.iter_mut().for_each(|e| *e = 0.0);
            (0..d).for_each(|k| ws.a[k * d + k] = vals[k]);
        }
        let diag = |k: usize| ws.a[k * d + k];
        (0..d).for_each(|k| ws.order[k] = k);
        ws.order.sort_unstable_by(|&p, &q| diag(p).total_cmp(&diag(q)));
        let nu = (0..d).filter(|&k| diag(k) <= 0.0).count() as isize;
        let below = self.cum[s.a + 1] as isize - nu;
        let target = s.i as isize;
        let moving_right = below <= target;
        // Between poles the branches rise monotonically: going right, root i is
        // where the (i − N(x))-th nonpositive eigenvalue from the top crosses 0.
        let k = if moving_right {
            s.lo = s.tau;
            nu - (target - below)
        } else {
            s.hi = s.tau;
            nu + (below - target)
        };
        let collapsed = s.hi - s.lo <= 4.0 * EPS * s.lo.abs().max(s.hi.abs()) || s.hi - s.lo <= COLLAPSE_FRACTION * x;
        if (1..=d as isize).contains(&k) {
            let col = ws.order[(k - 1) as usize];
            let u = &s.v[col * d..(col + 1) * d];
            let t = diag(col);
            let slope = packed_form(batch, r, d, u);
            // Converged: τ at rounding level, a Newton step below 4 ulp of the
            // offset, or no room left.
            if t.abs() <= 8.0 * EPS * batch.scale[r]
                || (slope > 0.0 && t.abs() <= 4.0 * EPS * s.tau.abs() * slope)
                || collapsed
            {
                let root = Root { lambda: x, u: DVector::from_column_slice(u), curvature: slope };
                return self.finish(s, root, ws);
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
                if tn > s.lo && tn < s.hi {
                    if (tn - s.tau).abs() <= 2.0 * EPS * s.tau.abs() {
                        let root = Root { lambda: s.origin + tn, u: DVector::from_column_slice(u), curvature: slope };
                        return self.finish(s, root, ws);
                    }
                    s.tau = tn;
                    return Ok(());
                }
            }
        }
        if collapsed {
            let root = self.settle(s.origin + 0.5 * (s.lo + s.hi), &mut ws.w)?;
            return self.finish(s, root, ws);
        }
        s.tau = 0.5 * (s.lo + s.hi);
        Ok(())
    }

    /// Store the converged `root`. Its offset from `s.origin` has relative
    /// precision; one that ended next to another pole is refined in its offset
    /// from that one ([`Secular::polish`]).
    fn finish(&self, s: &mut Iter, root: Root, ws: &mut Work) -> Result<()> {
        let near_other = (root.lambda - s.origin).abs() > self.pole_distance(root.lambda)
            && self.pole_distance(root.lambda) <= POLISH_FRACTION * root.lambda;
        s.result =
            Some(if near_other { self.polish(root, s.origin + s.lo, s.origin + s.hi, &mut ws.w)? } else { root });
        Ok(())
    }
}

/// T(x_r) (d × d, column-major, both triangles) from row r of a batch.
fn unpack(batch: &Batch, r: usize, d: usize, t: &mut [f64]) {
    let mut k = 0;
    for c in 0..d {
        for rr in 0..=c {
            let v = batch.t(r, k);
            t[rr + c * d] = v;
            t[c + rr * d] = v;
            k += 1;
        }
        t[c + c * d] += 1.0;
    }
}

/// uᵀT'(x_r)u from row r of a batch.
fn packed_form(batch: &Batch, r: usize, d: usize, u: &[f64]) -> f64 {
    let mut k = 0;
    let mut sum = 0.0;
    for c in 0..d {
        for rr in 0..c {
            sum += 2.0 * batch.tp(r, k) * u[rr] * u[c];
            k += 1;
        }
        sum += batch.tp(r, k) * u[c] * u[c];
        k += 1;
    }
    sum
}
