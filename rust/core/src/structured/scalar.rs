//! Predicted roots refined on the scalar secular function of their predicted
//! null vectors u, φ_u(λ) = uᵀT(λ)u = 1 + λ Σ_g q_g / (p_g − λ) with
//! q_g = ‖V_gᵀu‖², which rises from −∞ to +∞ between consecutive poles (φ_u' = Σ_g p_g q_g /
//! (p_g − λ)² > 0), so it has one zero there, and that zero is the root whose
//! null vector u is, to O(‖δu‖²): T(μ)u* = 0 and u = u* + δu give φ_u(μ) =
//! δuᵀT(μ)δu. A Halley step (cubic convergence: a prediction 1e-5 off lands
//! within rounding in one step) costs one division and four multiply-adds per
//! pole and root, against a full evaluation's 42 multiply-adds, d × d factorisations and
//! inverse iteration: a sweep's well-predicted roots converge here, and the one
//! full evaluation that must prove each of them (and give u, T' and k to full
//! precision) finds it converged.

use super::fused;
use super::secular::Secular;
use nalgebra::{DMatrixView, DMatrixViewMut};

/// Halley steps on φ_u at most.
const SCALAR_STEPS: usize = 4;
/// A step this small (relative to the offset) ends the refinement: Halley's
/// method converges cubically, so the offset after it is exact to ~1e-15.
const FINAL_STEP: f64 = 1e-5;
/// Roots per step of the vectorised sums.
const LANES: usize = 4;

/// Scratch of [`Secular::refine_on_vectors`], reused across solutions.
#[derive(Debug, Default)]
pub struct ScalarScratch {
    /// The predicted null vectors, R × d column-major.
    pub u: Vec<f64>,
    pub q: Vec<f64>,
    sum: Vec<f64>,
    slope: Vec<f64>,
    bend: Vec<f64>,
    done: Vec<bool>,
}

impl Secular {
    /// The offsets `tau` (from the poles `origin`) of R predicted roots with
    /// unit null vectors `w.u` (R × d, column-major), each moved by Halley steps
    /// on its φ_u while they stay inside its (lo, hi), at most [`SCALAR_STEPS`].
    pub(super) fn refine_on_vectors(
        &self,
        origin: &[f64],
        tau: &mut [f64],
        lo: &[f64],
        hi: &[f64],
        w: &mut ScalarScratch,
    ) {
        let r_n = origin.len();
        if r_n == 0 || self.poles.is_empty() {
            return;
        }
        let kernels = fused::kernels();
        let fused = fused::fused(kernels, self.d);
        if !fused {
            self.pole_forms(&w.u[..r_n * self.d], r_n, &mut w.q);
        }
        w.done.clear();
        w.done.resize(r_n, false);
        for _ in 0..SCALAR_STEPS {
            w.sum.clear();
            w.sum.resize(r_n, 0.0);
            w.slope.clear();
            w.slope.resize(r_n, 0.0);
            w.bend.clear();
            w.bend.resize(r_n, 0.0);
            if fused {
                let c = fused::Couplings { p: &self.poles, cum: &self.cum, basis: &self.basis };
                let out = (&mut w.sum[..], &mut w.slope[..], &mut w.bend[..]);
                fused::sums(kernels, &c, self.d, origin, tau, &w.u[..r_n * self.d], out);
            } else {
                for (&p, q) in self.poles.iter().zip(w.q.chunks_exact(r_n)) {
                    sums(p, origin, tau, q, (&mut w.sum, &mut w.slope, &mut w.bend));
                }
            }
            let mut moving = false;
            for r in 0..r_n {
                if w.done[r] {
                    continue;
                }
                let (phi, d1, d2) = (1.0 + (origin[r] + tau[r]) * w.sum[r], w.slope[r], 2.0 * w.bend[r]);
                // Halley: x − 2φφ'/(2φ'² − φφ''), Newton where the correction
                // would not shorten the step.
                let denom = 2.0 * d1 * d1 - phi * d2;
                let next = tau[r] - if denom > d1 * d1 { 2.0 * phi * d1 / denom } else { phi / d1 };
                if !(d1 > 0.0 && next > lo[r] && next < hi[r]) {
                    w.done[r] = true;
                    continue;
                }
                w.done[r] = (next - tau[r]).abs() <= FINAL_STEP * tau[r].abs();
                tau[r] = next;
                moving |= !w.done[r];
            }
            if !moving {
                break;
            }
        }
    }
}

/// Sums over the poles at each point, accumulated pole by pole.
type Sums<'a> = (&'a mut [f64], &'a mut [f64], &'a mut [f64]);

impl Secular {
    /// q_{r,g} = ‖V_gᵀu_r‖² of R vectors `u` (R × d, column-major) for every
    /// pole, pole-major in `q` (R × G, column-major): the R × Σr product U B
    /// squared, the columns of a group of rank > 1 summed.
    fn pole_forms(&self, u: &[f64], r_n: usize, q: &mut Vec<f64>) {
        let (g_n, nb) = (self.poles.len(), self.cum[self.poles.len()]);
        q.resize(r_n * nb, 0.0);
        let u = DMatrixView::from_slice(u, r_n, self.d);
        let basis = DMatrixView::from_slice(&self.basis, self.d, nb);
        DMatrixViewMut::from_slice(q, r_n, nb).gemm(1.0, &u, &basis, 0.0);
        q.iter_mut().for_each(|x| *x *= *x);
        if nb != g_n {
            // Column g is the sum of the group's columns (cum[g] ≥ g, so
            // ascending g never overwrites a column still needed).
            for g in 0..g_n {
                for r in 0..r_n {
                    q[g * r_n + r] = (self.cum[g]..self.cum[g + 1]).map(|j| q[j * r_n + r]).sum();
                }
            }
            q.truncate(r_n * g_n);
        }
    }
}

/// One pole's terms of φ_u/λ, φ_u' and φ_u''/2 at every x_r = o_r + t_r:
/// q_r/(p − x_r), p q_r/(p − x_r)², p q_r/(p − x_r)³, [`LANES`] roots at a time
/// in fixed-size arrays so the divisions vectorise.
fn sums(p: f64, o: &[f64], t: &[f64], q: &[f64], (sum, slope, bend): Sums<'_>) {
    #[inline(always)]
    fn lanes<const L: usize>(p: f64, o: &[f64], t: &[f64], q: &[f64], (sum, slope, bend): Sums<'_>) {
        for j in 0..L {
            let inv = 1.0 / ((p - o[j]) - t[j]);
            let d = p * q[j] * inv * inv;
            sum[j] += q[j] * inv;
            slope[j] += d;
            bend[j] += d * inv;
        }
    }
    let n = o.len();
    let body = n - n % LANES;
    for i in (0..body).step_by(LANES) {
        let r = i..i + LANES;
        let out = (&mut sum[r.clone()], &mut slope[r.clone()], &mut bend[r.clone()]);
        lanes::<LANES>(p, &o[r.clone()], &t[r.clone()], &q[r], out);
    }
    for i in body..n {
        let r = i..i + 1;
        let out = (&mut sum[r.clone()], &mut slope[r.clone()], &mut bend[r.clone()]);
        lanes::<1>(p, &o[r.clone()], &t[r.clone()], &q[r], out);
    }
}

#[cfg(test)]
mod tests {
    use super::super::hybrid::Groups;
    use super::*;

    #[test]
    fn fused_and_portable_sums_agree_to_rounding() {
        // Whole and partial blocks of eight points, some next to a pole (τ = 1e-9),
        // poles of rank 1 and 2, d = 3 and 6.
        let routes = [fused::Kernels::Avx2, fused::Kernels::Avx512];
        for (k, d) in routes.into_iter().filter(|&k| k <= fused::best()).flat_map(|k| [(k, 3), (k, 6)]) {
            let mut groups = Groups::new(d);
            for g in 0..30 {
                let rank = 1 + usize::from(g % 4 == 1);
                let v: Vec<f64> = (0..d * rank).map(|i| ((i * 11 + g * 5) as f64 * 0.43).sin() * 0.2).collect();
                groups.push(1.0 + 0.37 * g as f64, &v);
            }
            let sec = Secular::new(groups, 0.5);
            for r_n in [1, 5, 8, 19] {
                let origin: Vec<f64> = (0..r_n).map(|r| sec.poles[(r * 7) % 30]).collect();
                let tau: Vec<f64> = (0..r_n).map(|r| [1e-9, -0.2, 0.1][r % 3]).collect();
                let u: Vec<f64> = (0..r_n * d).map(|i| (i as f64 * 0.9).cos()).collect();
                let mut fused_out = vec![vec![0.0; r_n]; 3];
                let mut portable = vec![vec![0.0; r_n]; 3];
                if let [a, b, c] = &mut fused_out[..] {
                    let cp = fused::Couplings { p: &sec.poles, cum: &sec.cum, basis: &sec.basis };
                    fused::sums(k, &cp, d, &origin, &tau, &u, (a, b, c));
                }
                let mut q = Vec::new();
                sec.pole_forms(&u, r_n, &mut q);
                if let [a, b, c] = &mut portable[..] {
                    for (&pg, qg) in sec.poles.iter().zip(q.chunks_exact(r_n)) {
                        sums(pg, &origin, &tau, qg, (&mut a[..], &mut b[..], &mut c[..]));
                    }
                }
                for r in 0..r_n {
                    // Relative to the sums of the terms' magnitudes (the sums of
                    // q/(p − x) and of p q/(p − x)³ mix signs across the point).
                    let x = origin[r] + tau[r];
                    let bound = |e: i32| -> f64 {
                        (0..30)
                            .map(|g| {
                                q[g * r_n + r] * sec.poles[g].powi(e.min(2) - 1) / (sec.poles[g] - x).abs().powi(e)
                            })
                            .sum()
                    };
                    for (e, power) in [1, 2, 3].into_iter().enumerate() {
                        let (a, b) = (fused_out[e][r], portable[e][r]);
                        assert!(
                            (a - b).abs() <= 1e-14 * bound(power),
                            "{k:?} d {d}, {r_n} points, sum {e}: {a} vs {b}"
                        );
                    }
                }
            }
        }
    }
}
