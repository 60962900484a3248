//! Mode shapes over the raw coordinates from a dense point's standard-form
//! eigenvectors, for the MAC tracker.

use super::layout::{Expansion, Place};

/// The raw shapes (n_raw × n, column-major) into `shapes`: φ = L⁻ᵀ y on the
/// elastic coordinates (`linv` = L⁻¹ and `y` n × n, `phi` scratch), the
/// mechanisms following as −(A⁻¹B φ) (rows of `wy`, d × n), expanded per
/// element through `expansions`.
#[allow(clippy::too_many_arguments)]
pub(super) fn raw_shapes<'a>(
    n: usize,
    d: usize,
    n_raw: usize,
    linv: &[f64],
    y: &[f64],
    wy: &[f64],
    expansions: impl Iterator<Item = (Place, &'a Expansion)>,
    phi: &mut Vec<f64>,
    shapes: &mut Vec<f64>,
) {
    phi.resize(n * n, 0.0);
    for j in 0..n {
        for i in 0..n {
            let (l, y) = (&linv[i + i * n..(i + 1) * n], &y[i + j * n..(j + 1) * n]);
            phi[i + j * n] = l.iter().zip(y).map(|(a, b)| a * b).sum();
        }
    }
    shapes.resize(n_raw * n, 0.0);
    for (p, t) in expansions {
        for mode in 0..n {
            let mech = &wy[p.om + mode * d..p.om + p.nm + mode * d];
            let el = &phi[p.oe + mode * n..p.oe + p.ne + mode * n];
            let out = p.raw + mode * n_raw;
            t.apply(p.nm, mech, el, &mut shapes[out..out + p.n_raw]);
        }
    }
}
