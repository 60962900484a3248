//! Sums over the poles at many points at once with AVX-512: T − I and T' (the
//! weights formed in registers), and the scalar secular sums of `scalar.rs`.
//!
//! The portable route ([`super::secular::Secular::eval_many`]) stores the
//! weights λ/(p_g − λ) and p_g/(p_g − λ)² of every point and pole (2R × G) and
//! multiplies them with the packed S_g: the product packs them again, and the
//! weights, their packing and the product are a third of a continued solution.
//! Here eight points at a time go through the poles once: per pole one vector
//! division, then the d(d+1)/2 entries of T − I (21 at d = 6) accumulate in as
//! many registers (and those of T' in a second pass over the stored reciprocals,
//! as 42 accumulators would not fit the 32 registers). The sums run over the poles in the same order and
//! with the same fused multiply-adds as the product's kernel, so both routes
//! round alike. The scalar sums ([`sums`]) keep their three accumulators per
//! eight points in registers across the poles instead of streaming them once per
//! pole. Compiled for AVX-512 only and chosen at run time ([`available`],
//! [`avx512`]).

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Points per block: one AVX-512 register of f64.
pub(super) const LANES: usize = 8;

/// Whether this CPU has AVX-512F, unless `FLEXCRAFT_PORTABLE` is set in the
/// environment (to anything; read once), which keeps every evaluation on the
/// portable route: to check that route on a machine that has AVX-512, or to
/// rule the kernels out when chasing a difference.
pub(super) fn avx512() -> bool {
    static USE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *USE.get_or_init(|| std::env::var_os("FLEXCRAFT_PORTABLE").is_none() && detected())
}

fn detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether [`eval`] runs on this CPU for packed size `np` (d = 3 or 6: the
/// locked and the free hub without mechanisms).
pub(super) fn available(np: usize) -> bool {
    (np == 6 || np == 21) && avx512()
}

/// The poles' data the kernel reads: p_g, tr S_g and the packed S_g
/// (G × np, row-major: pole g's np entries contiguous).
pub(super) struct Poles<'a> {
    pub p: &'a [f64],
    pub tr: &'a [f64],
    pub s: &'a [f64],
}

/// Packed T − I and T' at every x_r = origin_r + τ_r into `out` (column-major,
/// 2R rows: each block of eight points' T rows, then its T' rows, as
/// `Batch` reads them), and scale_r = 1 + Σ_g |x_r/(p_g − x_r)| tr S_g. Point r
/// leaves out the term of pole `without[r]` (its scale keeps it). `inv` is
/// scratch (8 G). Only where [`available`]`(np)`.
#[allow(clippy::too_many_arguments)]
pub(super) fn eval(
    poles: &Poles<'_>,
    np: usize,
    origin: &[f64],
    tau: &[f64],
    without: Option<&[usize]>,
    out: &mut [f64],
    scale: &mut [f64],
    inv: &mut Vec<f64>,
) {
    assert!(available(np), "fused evaluation without AVX-512 or for packed size {np}");
    let r_n = origin.len();
    let stride = 2 * r_n;
    assert!(tau.len() == r_n && scale.len() == r_n && out.len() >= stride * np);
    assert!(poles.s.len() == poles.p.len() * np && poles.tr.len() == poles.p.len());
    inv.resize(LANES * poles.p.len(), 0.0);
    for r0 in (0..r_n).step_by(LANES) {
        let m = LANES.min(r_n - r0);
        // A short last block repeats its last point (its results are dropped).
        let lane = |j: usize| r0 + j.min(m - 1);
        let o: [f64; LANES] = std::array::from_fn(|j| origin[lane(j)]);
        let t: [f64; LANES] = std::array::from_fn(|j| tau[lane(j)]);
        // No pole has index −1: lanes without an exclusion keep every term.
        let skip: [i64; LANES] = std::array::from_fn(|j| match without {
            Some(w) if j < m => w[r0 + j] as i64,
            _ => -1,
        });
        let mut sc = [0.0; LANES];
        let column = |k: usize| k * stride + 2 * r0;
        #[cfg(target_arch = "x86_64")]
        match np {
            6 => {
                let (mut tv, mut tpv) = ([[0.0; LANES]; 6], [[0.0; LANES]; 6]);
                // SAFETY: `available` checked AVX-512F above.
                unsafe { block::<6>(poles, &o, &t, &skip, inv, &mut tv, &mut tpv, &mut sc) };
                for k in 0..6 {
                    out[column(k)..][..m].copy_from_slice(&tv[k][..m]);
                    out[column(k) + m..][..m].copy_from_slice(&tpv[k][..m]);
                }
            }
            _ => {
                let (mut tv, mut tpv) = ([[0.0; LANES]; 21], [[0.0; LANES]; 21]);
                // SAFETY: `available` checked AVX-512F above.
                unsafe { block::<21>(poles, &o, &t, &skip, inv, &mut tv, &mut tpv, &mut sc) };
                for k in 0..21 {
                    out[column(k)..][..m].copy_from_slice(&tv[k][..m]);
                    out[column(k) + m..][..m].copy_from_slice(&tpv[k][..m]);
                }
            }
        }
        scale[r0..r0 + m].copy_from_slice(&sc[..m]);
    }
}

/// One block of eight points: T − I into `tv`, T' into `tpv` (entry k, lane j),
/// the scale into `sc`.
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn block<const NP: usize>(
    poles: &Poles<'_>,
    o: &[f64; LANES],
    t: &[f64; LANES],
    skip: &[i64; LANES],
    inv: &mut [f64],
    tv: &mut [[f64; LANES]; NP],
    tpv: &mut [[f64; LANES]; NP],
    sc: &mut [f64; LANES],
) {
    // SAFETY (every load and store below): each pointer is that of an array or
    // chunk of exactly LANES f64, and loadu/storeu need no alignment.
    let ov = _mm512_loadu_pd(o.as_ptr());
    let tauv = _mm512_loadu_pd(t.as_ptr());
    let skipv = _mm512_loadu_epi64(skip.as_ptr());
    let x = _mm512_add_pd(ov, tauv);
    let one = _mm512_set1_pd(1.0);
    let mut scale = one;
    let mut acc = [_mm512_setzero_pd(); NP];
    let rows = poles.s.chunks_exact(NP);
    for (g, (((&p, &tr), row), keep_inv)) in
        poles.p.iter().zip(poles.tr).zip(rows).zip(inv.chunks_exact_mut(LANES)).enumerate()
    {
        // (p − origin) − τ keeps relative precision next to the origin's pole.
        let r = _mm512_div_pd(one, _mm512_sub_pd(_mm512_sub_pd(_mm512_set1_pd(p), ov), tauv));
        let wv = _mm512_mul_pd(x, r);
        scale = _mm512_fmadd_pd(_mm512_abs_pd(wv), _mm512_set1_pd(tr), scale);
        let keep = _mm512_cmpneq_epi64_mask(_mm512_set1_epi64(g as i64), skipv);
        _mm512_storeu_pd(keep_inv.as_mut_ptr(), _mm512_maskz_mov_pd(keep, r));
        let wv = _mm512_maskz_mov_pd(keep, wv);
        for (a, &s) in acc.iter_mut().zip(row) {
            *a = _mm512_fmadd_pd(wv, _mm512_set1_pd(s), *a);
        }
    }
    for (dst, a) in tv.iter_mut().zip(&acc) {
        _mm512_storeu_pd(dst.as_mut_ptr(), *a);
    }
    _mm512_storeu_pd(sc.as_mut_ptr(), scale);
    let mut acc = [_mm512_setzero_pd(); NP];
    for ((&p, row), r) in poles.p.iter().zip(poles.s.chunks_exact(NP)).zip(inv.chunks_exact(LANES)) {
        let r = _mm512_loadu_pd(r.as_ptr());
        let wd = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(p), r), r);
        for (a, &s) in acc.iter_mut().zip(row) {
            *a = _mm512_fmadd_pd(wd, _mm512_set1_pd(s), *a);
        }
    }
    for (dst, a) in tpv.iter_mut().zip(&acc) {
        _mm512_storeu_pd(dst.as_mut_ptr(), *a);
    }
}

/// The couplings the scalar sums read: poles p_g, cum[g] (pole g owns basis
/// columns cum[g]..cum[g + 1]) and the bases V_g (d × Σ r_g, column-major).
pub(super) struct Couplings<'a> {
    pub p: &'a [f64],
    pub cum: &'a [usize],
    pub basis: &'a [f64],
}

/// Whether [`sums`] runs on this CPU for rigid-set size `d`.
pub(super) fn sums_available(d: usize) -> bool {
    (d == 3 || d == 6) && avx512()
}

/// Σ_g q_{r,g}/(p_g − x_r), Σ_g p_g q_{r,g}/(p_g − x_r)² and Σ_g p_g q_{r,g}/(p_g − x_r)³
/// at every x_r = origin_r + τ_r into `sum`, `slope` and `bend`, with
/// q_{r,g} = ‖V_gᵀu_r‖² of the unit vectors `u` (R × d, column-major) formed in
/// registers too (its d multiply-adds per pole hide under the division).
/// Only where [`sums_available`]`(d)`.
pub(super) fn sums(
    c: &Couplings<'_>,
    d: usize,
    origin: &[f64],
    tau: &[f64],
    u: &[f64],
    (sum, slope, bend): (&mut [f64], &mut [f64], &mut [f64]),
) {
    assert!(sums_available(d), "fused sums without AVX-512 or for d = {d}");
    let r_n = origin.len();
    assert!(tau.len() == r_n && u.len() == r_n * d);
    assert!(sum.len() == r_n && slope.len() == r_n && bend.len() == r_n);
    assert!(c.cum.len() == c.p.len() + 1 && c.basis.len() == c.cum[c.p.len()] * d);
    for r0 in (0..r_n).step_by(LANES) {
        let m = LANES.min(r_n - r0);
        // A short last block repeats its last point (its results are dropped).
        let lane = |j: usize| r0 + j.min(m - 1);
        let o: [f64; LANES] = std::array::from_fn(|j| origin[lane(j)]);
        let t: [f64; LANES] = std::array::from_fn(|j| tau[lane(j)]);
        let mut out = [[0.0; LANES]; 3];
        #[cfg(target_arch = "x86_64")]
        match d {
            3 => {
                let uv: [[f64; LANES]; 3] = std::array::from_fn(|k| std::array::from_fn(|j| u[k * r_n + lane(j)]));
                // SAFETY: `sums_available` checked AVX-512F above.
                unsafe { sums_block::<3>(c, &o, &t, &uv, &mut out) };
            }
            _ => {
                let uv: [[f64; LANES]; 6] = std::array::from_fn(|k| std::array::from_fn(|j| u[k * r_n + lane(j)]));
                // SAFETY: `sums_available` checked AVX-512F above.
                unsafe { sums_block::<6>(c, &o, &t, &uv, &mut out) };
            }
        }
        sum[r0..r0 + m].copy_from_slice(&out[0][..m]);
        slope[r0..r0 + m].copy_from_slice(&out[1][..m]);
        bend[r0..r0 + m].copy_from_slice(&out[2][..m]);
    }
}

/// The three sums of one block of eight points with vectors `u` (entry k, lane j).
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn sums_block<const D: usize>(
    c: &Couplings<'_>,
    o: &[f64; LANES],
    t: &[f64; LANES],
    u: &[[f64; LANES]; D],
    out: &mut [[f64; LANES]; 3],
) {
    // SAFETY (loads and stores): each pointer is that of an array of exactly
    // LANES f64.
    let ov = _mm512_loadu_pd(o.as_ptr());
    let tv = _mm512_loadu_pd(t.as_ptr());
    let uv: [__m512d; D] = std::array::from_fn(|k| _mm512_loadu_pd(u[k].as_ptr()));
    let one = _mm512_set1_pd(1.0);
    let (mut sum, mut slope, mut bend) = (_mm512_setzero_pd(), _mm512_setzero_pd(), _mm512_setzero_pd());
    for (g, &pg) in c.p.iter().enumerate() {
        let mut q = _mm512_setzero_pd();
        for v in c.basis[c.cum[g] * D..c.cum[g + 1] * D].chunks_exact(D) {
            let mut dot = _mm512_mul_pd(uv[0], _mm512_set1_pd(v[0]));
            for k in 1..D {
                dot = _mm512_fmadd_pd(uv[k], _mm512_set1_pd(v[k]), dot);
            }
            q = _mm512_fmadd_pd(dot, dot, q);
        }
        let pv = _mm512_set1_pd(pg);
        let inv = _mm512_div_pd(one, _mm512_sub_pd(_mm512_sub_pd(pv, ov), tv));
        let d = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(pv, q), inv), inv);
        sum = _mm512_fmadd_pd(q, inv, sum);
        slope = _mm512_add_pd(slope, d);
        bend = _mm512_fmadd_pd(d, inv, bend);
    }
    _mm512_storeu_pd(out[0].as_mut_ptr(), sum);
    _mm512_storeu_pd(out[1].as_mut_ptr(), slope);
    _mm512_storeu_pd(out[2].as_mut_ptr(), bend);
}
