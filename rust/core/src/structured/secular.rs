//! The d × d secular matrix T(λ) = I + λ Σ_g S_g / (p_g − λ) and its roots.
//!
//! p_g are the distinct coupled constrained eigenvalues ω_c², S_g = C_g C_gᵀ
//! (rank r_g ≤ d) the outer products of their normalised participations, d the
//! size of the extended rigid set. With P(σ) = Σ_{p_g < σ} r_g, the number of
//! unconstrained eigenvalues below σ is N(σ) = P(σ) − #{eigenvalues of T(σ) ≤ 0}
//! (Haynsworth inertia additivity on [[Λ − σI, Cᵀ], [C, −I/σ]]), and
//! dT/dλ = Σ_g p_g S_g / (p_g − λ)² ⪰ 0, so each eigenvalue branch of T rises
//! between poles. Root i is bracketed by the interlacing bounds
//! q_i ≤ μ_i ≤ min(q_{i+d}, q_i / (1 − ‖C‖²)) over the poles q counted with rank;
//! each evaluation narrows the bracket by the count and names the branch whose
//! zero is root i; a rational step osculating that branch (value and slope, with
//! the pole on the side it moves to, as LAPACK's dlaed4) or a bisection moves on.

use crate::error::{CoreError, Result};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, DVector};

const EPS: f64 = f64::EPSILON;
/// Iterations allowed per root (a bisection halves the bracket each time, so
/// 200 is far beyond any bracket of finite floats).
pub const MAX_ITER: usize = 200;
/// Roots within this fraction of λ from a pole are refined in their offset from
/// it (below, the offset's relative error from λ's rounding is < 1e-13).
pub const POLISH_FRACTION: f64 = 1e-2;
/// Newton steps of the refinement (from a few ulp of λ, each squares the
/// offset's relative error).
pub const POLISH_STEPS: usize = 3;

/// The secular matrix of one spacecraft.
#[derive(Debug, Clone)]
pub struct Secular {
    d: usize,
    /// Distinct coupled poles, ascending.
    poles: Vec<f64>,
    /// cum[g] = Σ_{h<g} r_h (length G + 1).
    cum: Vec<usize>,
    /// Packed upper triangles of S_g, structure of arrays: s[k * G + g].
    s: Vec<f64>,
    /// tr S_g, for the rounding bound of T.
    tr: Vec<f64>,
    /// Poles repeated by rank (the interlacing sequence q).
    q: Vec<f64>,
    /// ‖C‖², which is < 1 exactly when the hub-free mass is positive definite.
    c2max: f64,
}

/// T(λ) and T'(λ) at one point, with the rounding scale of T.
pub struct Eval {
    pub t: DMatrix<f64>,
    pub tp: DMatrix<f64>,
    scale: f64,
}

/// A converged root with the null vector u of T(μ) (unit) and uᵀT'(μ)u.
#[derive(Debug, Clone)]
pub struct Root {
    pub lambda: f64,
    pub u: DVector<f64>,
    pub curvature: f64,
}

impl Secular {
    /// `groups`: (pole, S_g, rank) in ascending pole order; `c2max` = ‖C‖².
    pub fn new(d: usize, groups: &[(f64, DMatrix<f64>, usize)], c2max: f64) -> Self {
        let g_n = groups.len();
        let np = d * (d + 1) / 2;
        let mut s = vec![0.0; np * g_n];
        let mut cum = vec![0; g_n + 1];
        let mut q = Vec::new();
        for (g, (p, sg, r)) in groups.iter().enumerate() {
            let mut k = 0;
            for c in 0..d {
                for rr in 0..=c {
                    s[k * g_n + g] = sg[(rr, c)];
                    k += 1;
                }
            }
            cum[g + 1] = cum[g] + r;
            q.extend(std::iter::repeat(*p).take(*r));
        }
        Secular {
            d,
            poles: groups.iter().map(|g| g.0).collect(),
            cum,
            tr: groups.iter().map(|g| g.1.trace()).collect(),
            s,
            q,
            c2max,
        }
    }

    /// Number of coupled roots (Σ r_g).
    pub fn n_roots(&self) -> usize {
        self.q.len()
    }

    /// T(x), T'(x); `w` is scratch.
    pub fn eval(&self, x: f64, w: &mut Vec<f64>) -> Eval {
        self.eval_masked(0.0, x, None, w)
    }

    /// T and T' at x = origin + τ, the term of pole `skip` left out. The
    /// distances p_g − x are formed as (p_g − origin) − τ: with the origin at the
    /// pole nearest to x they keep relative precision however close x is to it
    /// (as LAPACK's dlaed4 shifts its origin), and so do T' and the k from it.
    fn eval_masked(&self, origin: f64, tau: f64, skip: Option<usize>, w: &mut Vec<f64>) -> Eval {
        let g_n = self.poles.len();
        let x = origin + tau;
        w.clear();
        w.resize(2 * g_n, 0.0);
        let mut scale = 1.0;
        for (g, &p) in self.poles.iter().enumerate() {
            if skip == Some(g) {
                continue;
            }
            let inv = 1.0 / ((p - origin) - tau);
            w[g] = x * inv;
            w[g_n + g] = p * inv * inv;
            scale += (x * inv).abs() * self.tr[g];
        }
        let (wv, wd) = w.split_at(g_n);
        let mut t = DMatrix::zeros(self.d, self.d);
        let mut tp = DMatrix::zeros(self.d, self.d);
        let mut k = 0;
        for c in 0..self.d {
            for r in 0..=c {
                let row = &self.s[k * g_n..(k + 1) * g_n];
                let (a, b) = dot2(row, wv, wd);
                t[(r, c)] = a;
                t[(c, r)] = a;
                tp[(r, c)] = b;
                tp[(c, r)] = b;
                k += 1;
            }
            t[(c, c)] += 1.0;
        }
        Eval { t, tp, scale }
    }

    /// S_g unpacked.
    fn pole_matrix(&self, g: usize) -> DMatrix<f64> {
        let g_n = self.poles.len();
        let mut sg = DMatrix::zeros(self.d, self.d);
        let mut k = 0;
        for c in 0..self.d {
            for r in 0..=c {
                sg[(r, c)] = self.s[k * g_n + g];
                sg[(c, r)] = self.s[k * g_n + g];
                k += 1;
            }
        }
        sg
    }

    /// Distance from x to the nearest pole.
    pub fn pole_distance(&self, x: f64) -> f64 {
        let g = self.poles.partition_point(|&p| p < x);
        let right = self.poles.get(g).map_or(f64::INFINITY, |p| p - x);
        let left = g.checked_sub(1).map_or(f64::INFINITY, |h| x - self.poles[h]);
        right.min(left)
    }

    /// Every coupled root, ascending, with its null vector.
    pub fn roots(&self) -> Result<Vec<Root>> {
        let mut w = Vec::new();
        let at_poles = self.counts_at_poles(&mut w)?;
        (0..self.n_roots())
            .map(|i| {
                // Root i lies between the last pole with N(p) ≤ i and the next one
                // (N(p_0) = 0 by interlacing, so there is always a last one).
                let b = at_poles.partition_point(|&c| c <= i);
                self.root(i, b.saturating_sub(1), &at_poles, &mut w)
            })
            .collect()
    }

    /// N(p_g) for every pole: as σ → p_g⁻ the r_g eigenvalues of T along S_g go
    /// to +∞ and the others tend to those of ZᵀR(p_g)Z, with Z spanning the
    /// null space of S_g and R the rest of T at the pole.
    fn counts_at_poles(&self, w: &mut Vec<f64>) -> Result<Vec<usize>> {
        let mut out = Vec::with_capacity(self.poles.len());
        for (g, &p) in self.poles.iter().enumerate() {
            let free = self.d - (self.cum[g + 1] - self.cum[g]);
            let nonpositive = if free == 0 {
                0
            } else {
                let r = self.eval_masked(p, 0.0, Some(g), w).t;
                let (_, v) = sym_eigen(&self.pole_matrix(g), "pole participation S_g")?;
                let z = v.columns(0, free);
                let (tau, _) = sym_eigen(&(z.transpose() * r * z), "secular matrix at a pole")?;
                tau.iter().filter(|&&t| t <= 0.0).count()
            };
            out.push(self.cum[g] - nonpositive);
        }
        Ok(out)
    }

    /// Interlacing bounds q_i ≤ μ_i ≤ min(q_{i+d}, q_i / (1 − ‖C‖²)).
    fn bracket(&self, i: usize) -> (f64, f64) {
        let lo = self.q[i];
        let mut hi = lo / (1.0 - self.c2max);
        if let Some(&q) = self.q.get(i + self.d) {
            hi = hi.min(q);
        }
        (lo, hi.max(lo))
    }

    /// Root i (0-based, ascending), which lies between poles `a` and `a + 1`
    /// (beyond the last pole when there is no `a + 1`).
    fn root(&self, i: usize, a: usize, at_poles: &[usize], w: &mut Vec<f64>) -> Result<Root> {
        let b = a + 1;
        let r_a = (self.cum[a + 1] - self.cum[a]) as isize;
        let r_b = self.cum.get(b + 1).map_or(0, |c| c - self.cum[b]) as isize;
        let (lo0, mut hi) = self.bracket(i);
        let mut lo = lo0.max(self.poles[a]);
        if let Some(&p) = self.poles.get(b) {
            hi = hi.min(p);
        }
        // The j-th of the m roots of this interval starts at its share of it.
        let m = at_poles.get(b).copied().unwrap_or(self.n_roots()) - at_poles[a];
        let j = i - at_poles[a];
        let mut x = lo + (hi - lo) * (j + 1) as f64 / (m + 1) as f64;
        let d = self.d as isize;
        let below_poles = self.cum[a + 1] as isize;
        let target = i as isize;
        let mut eig = WarmEigen::new(self.d);
        for _ in 0..MAX_ITER {
            let ev = self.eval(x, w);
            let (tau, vecs) = eig.decompose(&ev.t)?;
            let nu = tau.iter().filter(|&&t| t <= 0.0).count() as isize;
            let below = below_poles - nu;
            let moving_right = below <= target;
            // Between poles the branches rise monotonically: going right, root i is
            // where the (i − N(x))-th nonpositive eigenvalue from the top crosses 0.
            let k = if moving_right {
                lo = x;
                nu - (target - below)
            } else {
                hi = x;
                nu + (below - target)
            };
            let mut step = None;
            if (1..=d).contains(&k) {
                let kk = (k - 1) as usize;
                let u = vecs.column(kk).into_owned();
                let slope = (u.transpose() * &ev.tp * &u)[0];
                let t = tau[kk];
                // Converged: τ at rounding level, a Newton step below 4 ulp, or no room left.
                if t.abs() <= 8.0 * EPS * ev.scale
                    || (slope > 0.0 && t.abs() <= 4.0 * EPS * x * slope)
                    || hi - lo <= 4.0 * EPS * hi
                {
                    return self.polish(Root { lambda: x, u, curvature: slope }, lo, hi, w);
                }
                if slope > 0.0 {
                    // The top r_b branches run to +∞ at p_b, the bottom r_a to −∞ at p_a.
                    let pole = if moving_right {
                        self.poles.get(b).copied().filter(|_| k > d - r_b)
                    } else {
                        Some(self.poles[a]).filter(|_| k <= r_a)
                    };
                    let xn = rational_step(x, t, slope, pole, moving_right);
                    if xn > lo && xn < hi {
                        if (xn - x).abs() <= 2.0 * EPS * x {
                            return self.polish(Root { lambda: xn, u, curvature: slope }, lo, hi, w);
                        }
                        step = Some(xn);
                    }
                }
            }
            x = match step {
                Some(xn) => xn,
                None if hi - lo <= 4.0 * EPS * hi => {
                    let r = self.settle(0.5 * (lo + hi), w)?;
                    return self.polish(r, lo, hi, w);
                }
                None => 0.5 * (lo + hi),
            };
        }
        Err(CoreError::NoConvergence { what: format!("secular equation, root {i}"), iterations: MAX_ITER })
    }

    /// A root `r` converged in λ (to a few ulp of λ, in the bracket [lo, hi])
    /// refined in its offset y = λ − p from the nearest pole p when y ≤
    /// [`POLISH_FRACTION`] λ. The ulp of λ would otherwise be a relative error
    /// ε λ / y in p − λ, in T' ∝ 1/(p − λ)² and so in k (a weakly coupled
    /// appendage: y ≈ λ ‖c‖², k ≈ ‖c‖²). Newton steps on the branch of T(p + y)
    /// whose eigenvector continues r's, with T evaluated about the origin p
    /// (distances (p_g − p) − y), pin y to relative precision.
    fn polish(&self, mut r: Root, lo: f64, hi: f64, w: &mut Vec<f64>) -> Result<Root> {
        let g = self.poles.partition_point(|&p| p < r.lambda);
        let near = [g.checked_sub(1), Some(g)]
            .into_iter()
            .flatten()
            .filter_map(|h| self.poles.get(h).copied())
            .min_by(|p, q| (p - r.lambda).abs().total_cmp(&(q - r.lambda).abs()));
        let Some(p) = near else { return Ok(r) };
        let mut y = r.lambda - p;
        if y == 0.0 || y.abs() > POLISH_FRACTION * r.lambda {
            return Ok(r);
        }
        let slack = 4.0 * EPS * r.lambda;
        let (ylo, yhi) = ((lo - p) - slack, (hi - p) + slack);
        for _ in 0..POLISH_STEPS {
            let ev = self.eval_masked(p, y, None, w);
            let (vals, vecs) = sym_eigen(&ev.t, "secular matrix T(λ)")?;
            let kk = (0..vals.len())
                .max_by(|&a, &b| vecs.column(a).dot(&r.u).abs().total_cmp(&vecs.column(b).dot(&r.u).abs()))
                .unwrap_or(0);
            let u = vecs.column(kk).into_owned();
            let slope = (u.transpose() * &ev.tp * &u)[0];
            r = Root { lambda: p + y, u, curvature: slope };
            if !(slope > 0.0) {
                break;
            }
            let yn = y - vals[kk] / slope;
            if !(yn > ylo && yn < yhi) || (yn - y).abs() <= 2.0 * EPS * y.abs() {
                break;
            }
            y = yn;
        }
        Ok(r)
    }

    /// A root pinned by a collapsed bracket: the eigenvector nearest to zero at x.
    fn settle(&self, x: f64, w: &mut Vec<f64>) -> Result<Root> {
        let ev = self.eval(x, w);
        let (tau, vecs) = sym_eigen(&ev.t, "secular matrix T(λ)")?;
        let kk = (0..tau.len()).min_by(|&a, &b| tau[a].abs().total_cmp(&tau[b].abs())).unwrap_or(0);
        let u = vecs.column(kk).into_owned();
        let slope = (u.transpose() * &ev.tp * &u)[0];
        Ok(Root { lambda: x, u, curvature: slope })
    }
}

/// Symmetric eigen-decomposition of T by cyclic Jacobi sweeps, started from
/// the previous iterate's eigenvectors: T changes little between iterations, so
/// one or two sweeps suffice (a dense d × d decomposition each time would cost
/// more than the O(n) evaluation of T itself).
struct WarmEigen {
    d: usize,
    /// Current basis, column-major d × d.
    v: Vec<f64>,
    a: Vec<f64>,
}

impl WarmEigen {
    fn new(d: usize) -> Self {
        let mut v = vec![0.0; d * d];
        (0..d).for_each(|i| v[i * d + i] = 1.0);
        WarmEigen { d, v, a: vec![0.0; d * d] }
    }

    /// Eigenvalues ascending and their eigenvectors (columns).
    fn decompose(&mut self, t: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>)> {
        let d = self.d;
        let v = DMatrix::from_column_slice(d, d, &self.v);
        let a = v.transpose() * t * &v;
        self.a.copy_from_slice(a.as_slice());
        if !jacobi(&mut self.a, &mut self.v, d) {
            let (vals, vecs) = sym_eigen(t, "secular matrix T(λ)")?;
            self.v.copy_from_slice(vecs.as_slice());
            return Ok((vals, vecs));
        }
        let mut order: Vec<usize> = (0..d).collect();
        order.sort_by(|&i, &j| self.a[i * d + i].total_cmp(&self.a[j * d + j]));
        let vals = order.iter().map(|&i| self.a[i * d + i]).collect();
        let vecs = DMatrix::from_fn(d, d, |r, c| self.v[order[c] * d + r]);
        Ok((vals, vecs))
    }
}

/// Cyclic Jacobi on the symmetric column-major `a` (d × d), accumulating the
/// rotations into `v`; false when 30 sweeps do not diagonalise it (or on NaN).
fn jacobi(a: &mut [f64], v: &mut [f64], d: usize) -> bool {
    for _ in 0..30 {
        let (mut off, mut diag) = (0.0, 0.0);
        for c in 0..d {
            for r in 0..c {
                off += a[r + c * d] * a[r + c * d];
            }
            diag += a[c + c * d] * a[c + c * d];
        }
        if !(off.is_finite() && diag.is_finite()) {
            return false;
        }
        if off <= 1e-4 * EPS * EPS * diag {
            return true;
        }
        for p in 0..d {
            for q in p + 1..d {
                let apq = a[p + q * d];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q + q * d] - a[p + p * d]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..d {
                    let (x, y) = (a[k + p * d], a[k + q * d]);
                    a[k + p * d] = c * x - s * y;
                    a[k + q * d] = s * x + c * y;
                }
                for k in 0..d {
                    let (x, y) = (a[p + k * d], a[q + k * d]);
                    a[p + k * d] = c * x - s * y;
                    a[q + k * d] = s * x + c * y;
                }
                for k in 0..d {
                    let (x, y) = (v[k + p * d], v[k + q * d]);
                    v[k + p * d] = c * x - s * y;
                    v[k + q * d] = s * x + c * y;
                }
            }
        }
    }
    false
}

/// Zero of the model τ(y) = α + β/(p − y) matching τ and τ' at x, with p the
/// pole the branch runs to on the side of the root; Newton where there is none.
fn rational_step(x: f64, t: f64, slope: f64, pole: Option<f64>, right: bool) -> f64 {
    if let Some(p) = pole {
        let beta = slope * (p - x) * (p - x);
        let alpha = t - slope * (p - x);
        if alpha != 0.0 && (alpha < 0.0) == right {
            return p + beta / alpha;
        }
    }
    x - t / slope
}

/// (Σ a·b, Σ a·c) with four independent lanes so the compiler can vectorise.
fn dot2(a: &[f64], b: &[f64], c: &[f64]) -> (f64, f64) {
    let mut s = [0.0; 4];
    let mut t = [0.0; 4];
    let n4 = a.len() / 4 * 4;
    for i in (0..n4).step_by(4) {
        for l in 0..4 {
            s[l] += a[i + l] * b[i + l];
            t[l] += a[i + l] * c[i + l];
        }
    }
    let (mut x, mut y) = ((s[0] + s[1]) + (s[2] + s[3]), (t[0] + t[1]) + (t[2] + t[3]));
    for i in n4..a.len() {
        x += a[i] * b[i];
        y += a[i] * c[i];
    }
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_secular_equation_matches_the_one_coordinate_closed_form() {
        // One pole p with weight ζ: 1 + λζ/(p − λ) = 0 at λ = p/(1 − ζ).
        let (p, zeta) = (4.0, 0.3);
        let s = DMatrix::from_element(1, 1, zeta);
        let sec = Secular::new(1, &[(p, s, 1)], zeta);
        let roots = sec.roots().unwrap();
        assert_eq!(roots.len(), 1);
        assert!((roots[0].lambda - p / (1.0 - zeta)).abs() < 1e-14 * p);
    }
}
