//! Roots beside a strongly coupled pole, refined on the complement of that pole.
//!
//! Next to a pole p whose term λ S/(p − λ) dominates T (S = V Vᵀ, rank r), T's
//! entries carry that term's rounding, ε λ ‖S‖/|p − λ|, and so do its null vector
//! and anything taken from it: a root 3.6e-7 λ below a pole of ‖c‖² ≈ 0.36 ended
//! 5e-12 λ off (ω 2.5e-12), its own null vector being off by ~5e-9 along c.
//! Without that term, R(λ) = T(λ) − λS/(p − λ) is moderate, and T(λ)u = 0 reads,
//! with y = Vᵀu and τ = λ − p,
//!
//! u = −(λ/(p − λ)) R⁻¹V y,  G y = (τ/λ) y,  G = VᵀR⁻¹V (r × r):
//!
//! the root is where an eigenvalue μ of G equals τ/λ, whose offset τ comes out of
//! it with the relative precision of R, and u ∝ Z y with Z = R⁻¹V. With
//! G' = −ZᵀR'Z ⪯ 0, μ falls between the poles of R while τ/λ rises, so Newton
//! on h(λ) = μ(λ) − τ/λ converges from T's rounding in one step (and is held
//! there, [`Pending::new`]). The slope along u is uᵀR'u + p ‖Vᵀu‖²/τ² =
//! uᵀR'u + p/(λ² ‖Zy‖²), free of the pole term's cancellation too. All such
//! roots of a solution are refined together: one batched evaluation gives R and
//! R' at every one of them.

use super::secular::{packed_form, unpack, Batch, Root, Secular, EPS};
use super::small::{ldl, ldl_solve, Pivot};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, DVector};

/// Evaluations of R at most (one moves a root at T's rounding to R's, the next
/// confirms it).
const BESIDE_ROUNDS: usize = 3;
/// A Newton step below this fraction of the offset ends the refinement: the
/// offset after it is exact to its square, and u and the slope, evaluated
/// before it, are off by its size times ‖R⁻¹R'‖.
const SETTLED_STEP: f64 = 1e-12;

/// A converged root to refine: root `i` at offset `tau` from pole `g`, to stay
/// within (lo, hi).
#[derive(Debug, Clone, Copy)]
pub(super) struct Pending {
    pub i: usize,
    pub g: usize,
    pub tau: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Pending {
    /// Root `i`, converged in T to an offset `tau` from pole `g`: it may move
    /// by T's rounding in λ, `reach` (its bracket, from counts of T, is no
    /// surer than that: the true root had lain 1.4e-5 of its offset outside),
    /// and stays on its side of the pole. No further: μ has poles where R is
    /// singular, and an interval between two poles of T may hold up to d roots,
    /// so Newton from afar may land on a neighbour (it did, 2.7 % away).
    pub fn new(i: usize, g: usize, tau: f64, reach: f64) -> Self {
        let reach = reach.min(0.5 * tau.abs());
        Pending { i, g, tau, lo: tau - reach, hi: tau + reach }
    }
}

/// The roots to refine and the buffers of their refinement, reused across solutions.
#[derive(Debug, Default)]
pub(super) struct BesideScratch {
    pub pending: Vec<Pending>,
    origin: Vec<f64>,
    tau: Vec<f64>,
    without: Vec<usize>,
    /// LDLᵀ factors of R (d × d) and its pivots.
    f: Vec<f64>,
    piv: Vec<Pivot>,
    /// Z = R⁻¹V (d × r).
    z: Vec<f64>,
}

/// One refinement step's outcome.
enum Step {
    /// Converged: the root, final.
    Settled(Root),
    /// Moved to a new offset; the root there (u and slope from before the step).
    Moved(f64, Root),
    /// R singular or the step out of range: the root stays as it is.
    Stop,
}

impl Secular {
    /// Refine every root in `sc.pending` (whose unrefined value is in `done`)
    /// on the complement of its pole, all at once per round.
    pub(super) fn refine_beside_poles(&self, done: &mut [Option<Root>], batch: &mut Batch, sc: &mut BesideScratch) {
        for _ in 0..BESIDE_ROUNDS {
            if sc.pending.is_empty() {
                return;
            }
            sc.origin.clear();
            sc.origin.extend(sc.pending.iter().map(|b| self.poles[b.g]));
            sc.tau.clear();
            sc.tau.extend(sc.pending.iter().map(|b| b.tau));
            sc.without.clear();
            sc.without.extend(sc.pending.iter().map(|b| b.g));
            self.eval_many(&sc.origin, &sc.tau, Some(&sc.without), batch);
            let mut kept = 0;
            for row in 0..sc.pending.len() {
                let b = sc.pending[row];
                match self.beside_step(&b, batch, row, sc) {
                    Step::Settled(root) => done[b.i] = Some(root),
                    Step::Moved(tau, root) => {
                        done[b.i] = Some(root);
                        sc.pending[kept] = Pending { tau, ..b };
                        kept += 1;
                    }
                    Step::Stop => {}
                }
            }
            sc.pending.truncate(kept);
        }
        sc.pending.clear();
    }

    /// One Newton step on h(λ) = μ(λ) − τ/λ of root `b`, R and R' at its offset
    /// in row `row` of `batch`.
    fn beside_step(&self, b: &Pending, batch: &Batch, row: usize, sc: &mut BesideScratch) -> Step {
        let (d, p) = (self.d, self.poles[b.g]);
        let (c0, c1) = (self.cum[b.g], self.cum[b.g + 1]);
        let (rank, v) = (c1 - c0, &self.basis[c0 * d..c1 * d]);
        sc.f.resize(d * d, 0.0);
        unpack(batch, row, d, &mut sc.f);
        if !ldl(&mut sc.f, d, &mut sc.piv).1 {
            return Step::Stop;
        }
        sc.z.clear();
        sc.z.extend_from_slice(v);
        if !sc.z.chunks_exact_mut(d).all(|col| ldl_solve(&sc.f, d, &sc.piv, col)) {
            return Step::Stop;
        }
        let lambda = p + b.tau;
        let target = b.tau / lambda;
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
        // The eigenpair of G nearest the crossing (G = γ for a rank-one pole).
        let (mu, zy) = if rank == 1 {
            (dot(v, &sc.z), sc.z.clone())
        } else {
            let g = DMatrix::from_fn(rank, rank, |a, c| dot(&v[a * d..(a + 1) * d], &sc.z[c * d..(c + 1) * d]));
            let Ok((mu, y)) = sym_eigen(&g, "complement G = VᵀR⁻¹V") else { return Step::Stop };
            let Some(j) = (0..rank).min_by(|&a, &c| (mu[a] - target).abs().total_cmp(&(mu[c] - target).abs())) else {
                return Step::Stop;
            };
            let zy = (0..d).map(|k| (0..rank).map(|c| sc.z[c * d + k] * y[(c, j)]).sum()).collect();
            (mu[j], zy)
        };
        let norm2 = dot(&zy, &zy);
        let u = DVector::from_vec(zy) / norm2.sqrt();
        let form = packed_form(batch, row, d, u.as_slice());
        let step = (mu - target) / (p / (lambda * lambda) + norm2 * form);
        let slope = form + p / (lambda * lambda * norm2);
        let next = b.tau + step;
        if !(step.is_finite() && slope > 0.0 && next > b.lo && next < b.hi) {
            return Step::Stop;
        }
        let root = Root { lambda: p + next, u, curvature: slope };
        if step.abs() <= SETTLED_STEP * b.tau.abs().max(EPS * lambda) {
            Step::Settled(root)
        } else {
            Step::Moved(next, root)
        }
    }
}
