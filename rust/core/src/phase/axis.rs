//! The single-axis flexure path of [`propagate`](super::propagate): modes in
//! fixed chunks of structure-of-arrays, so the per-step loop over modes
//! vectorises and no allocation happens per interval.

use super::{Mode, Plant};
use rayon::prelude::*;

/// Modes per work item of the single-axis path: fixed (thread-count independent)
/// and long enough that the per-step loop over modes vectorises well.
const AXIS_CHUNK: usize = 256;

/// The per-mode transition over a step h as a 2×2 map of (η − s, η̇):
/// η − s ← a·(η − s) + b·η̇, η̇ ← c·(η − s) + d·η̇ (damped closed form).
fn transition_into(md: &[Mode], h: f64, a: &mut [f64], b: &mut [f64], c: &mut [f64], d: &mut [f64]) {
    for (j, m) in md.iter().enumerate() {
        let tr = m.transition(h);
        let sn = tr.sin * m.inv_wd;
        a[j] = tr.decay * (tr.cos + m.sigma * sn);
        b[j] = tr.decay * sn;
        c[j] = -tr.decay * m.w2 * sn;
        d[j] = tr.decay * (tr.cos - m.sigma * sn);
    }
}

/// Σ_j w_j x_j with four independent accumulators (vectorises; fixed order).
#[inline]
fn dot4(w: &[f64], x: &[f64]) -> f64 {
    let n = w.len().min(x.len());
    let (w, x) = (&w[..n], &x[..n]);
    let mut acc = [0.0f64; 4];
    let split = n - n % 4;
    for (wc, xc) in w[..split].chunks_exact(4).zip(x[..split].chunks_exact(4)) {
        for l in 0..4 {
            acc[l] += wc[l] * xc[l];
        }
    }
    let tail: f64 = w[split..].iter().zip(&x[split..]).map(|(a, b)| a * b).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// The flexure part of [`propagate`] for one axis: modes in fixed chunks of
/// structure-of-arrays, the step a 2×2 map per mode (recomputed only when the
/// step length changes), sensor sums added in chunk order.
pub(super) fn single_axis_modes(
    plant: &Plant,
    x0: &[f64],
    torques: &[f64],
    dt: &[f64],
    attitude: &mut [f64],
    rate: &mut [f64],
    state: &mut [f64],
) {
    let n = plant.n_modes();
    let rows = dt.len() + 1;
    let starts: Vec<usize> = (0..n).step_by(AXIS_CHUNK).collect();
    let parts: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = starts
        .par_iter()
        .map(|&lo| {
            let hi = (lo + AXIS_CHUNK).min(n);
            let len = hi - lo;
            let modes: Vec<Mode> = (lo..hi).map(|i| plant.mode(i)).collect();
            let out = &plant.output[lo..hi];
            // Static deflection per unit torque, b_i/ω_i².
            let unit: Vec<f64> = modes.iter().zip(&plant.input[lo..hi]).map(|(md, b)| b / md.w2).collect();
            let mut x: Vec<f64> = (lo..hi).map(|i| x0[2 + 2 * i]).collect();
            let mut v: Vec<f64> = (lo..hi).map(|i| x0[3 + 2 * i]).collect();
            let (mut a, mut b, mut c, mut d) = (vec![0.0; len], vec![0.0; len], vec![0.0; len], vec![0.0; len]);
            let mut h_prev = f64::NAN;
            let mut att = vec![0.0; rows];
            let mut rat = vec![0.0; rows];
            for k in 0..rows {
                att[k] = dot4(out, &x);
                rat[k] = dot4(out, &v);
                if k == dt.len() {
                    break;
                }
                if dt[k].to_bits() != h_prev.to_bits() {
                    h_prev = dt[k];
                    transition_into(&modes, h_prev, &mut a, &mut b, &mut c, &mut d);
                }
                let tq = torques[k];
                let (x, v, u) = (&mut x[..len], &mut v[..len], &unit[..len]);
                let (a, b, c, d) = (&a[..len], &b[..len], &c[..len], &d[..len]);
                for j in 0..len {
                    let s = u[j] * tq;
                    let y = x[j] - s;
                    let vj = v[j];
                    x[j] = s + a[j] * y + b[j] * vj;
                    v[j] = c[j] * y + d[j] * vj;
                }
            }
            let ends: Vec<f64> = x.iter().zip(&v).flat_map(|(p, q)| [*p, *q]).collect();
            (att, rat, ends)
        })
        .collect();
    for (lo, (att, rat, ends)) in starts.iter().zip(parts) {
        for (dst, src) in attitude.iter_mut().zip(&att) {
            *dst += src;
        }
        for (dst, src) in rate.iter_mut().zip(&rat) {
            *dst += src;
        }
        state[2 + 2 * lo..2 + 2 * lo + ends.len()].copy_from_slice(&ends);
    }
}
