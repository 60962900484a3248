//! Sums over the poles at many points at once with AVX-512 or AVX2: T − I and
//! T' (the weights formed in registers), and the scalar secular sums of
//! `scalar.rs`.
//!
//! The portable route (`Secular::eval_many`, which calls this module) stores the
//! weights λ/(p_g − λ) and p_g/(p_g − λ)² of every point and pole (2R × G) and
//! multiplies them with the packed S_g: the product packs them again, and the
//! weights, their packing and the product are a third of a continued solution.
//! Here a block of points (eight with AVX-512, four with AVX2) goes through the
//! poles once: per pole one vector division, then the d(d+1)/2 entries of T − I
//! (21 at d = 6) accumulate in as many registers, and those of T' in a second
//! pass over the stored reciprocals (AVX-512's 32 registers do not hold 42
//! accumulators; AVX2's 16 take the entries in passes of at most 11). The sums
//! run over the poles in the same order and with the same fused multiply-adds as
//! the product's kernel, so the routes round alike. The scalar sums ([`sums`])
//! keep their three accumulators per block in registers across the poles
//! instead of streaming them once per pole. Chosen at run time ([`kernels`]).

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Points per block at most (one AVX-512 register of f64).
pub(super) const LANES: usize = 8;

/// The kernels the secular sums run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kernels {
    /// Matrix products and portable loops (any CPU, any d).
    Portable,
    /// Four points per block in 256-bit registers (AVX2 and FMA; d = 3 or 6).
    Avx2,
    /// Eight points per block in 512-bit registers (AVX-512F; d = 3 or 6).
    Avx512,
}

impl Kernels {
    /// The name `STRUCTURED_KERNELS` reports: "avx512", "avx2" or "portable".
    pub fn name(self) -> &'static str {
        match self {
            Kernels::Portable => "portable",
            Kernels::Avx2 => "avx2",
            Kernels::Avx512 => "avx512",
        }
    }

    /// Points per block.
    pub(super) fn lanes(self) -> usize {
        match self {
            Kernels::Avx512 => 8,
            _ => 4,
        }
    }
}

/// The best kernels this CPU runs, capped by `FLEXCRAFT_KERNELS` in the
/// environment (`avx512`, `avx2` or `portable`; read once): to check the
/// slower routes on a machine that has the faster ones, or to rule the
/// kernels out when chasing a difference.
pub fn kernels() -> Kernels {
    static USE: std::sync::OnceLock<Kernels> = std::sync::OnceLock::new();
    *USE.get_or_init(|| {
        let cap = match std::env::var("FLEXCRAFT_KERNELS").as_deref() {
            Ok("portable") => Kernels::Portable,
            Ok("avx2") => Kernels::Avx2,
            _ => Kernels::Avx512,
        };
        best().min(cap)
    })
}

/// The fastest kernels this CPU supports (a CPU with AVX-512F has AVX2 and FMA).
pub(super) fn best() -> Kernels {
    static BEST: std::sync::OnceLock<Kernels> = std::sync::OnceLock::new();
    *BEST.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Kernels::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                return Kernels::Avx2;
            }
        }
        Kernels::Portable
    })
}

/// Whether `k` runs the fused sums on this CPU for rigid-set size `d` (d = 3
/// and 6: the locked and the free hub without mechanisms).
pub(super) fn fused(k: Kernels, d: usize) -> bool {
    k != Kernels::Portable && (d == 3 || d == 6) && k <= best()
}

/// The poles' data the kernel reads: p_g, tr S_g and the packed S_g
/// (G × np, row-major: pole g's np entries contiguous).
pub(super) struct Poles<'a> {
    pub p: &'a [f64],
    pub tr: &'a [f64],
    pub s: &'a [f64],
}

/// Packed T − I and T' at every x_r = origin_r + τ_r into `out` (column-major,
/// 2R rows: each block of `k.lanes()` points' T rows, then its T' rows, as
/// `Batch` reads them), and scale_r = 1 + Σ_g |x_r/(p_g − x_r)| tr S_g. Point r
/// leaves out the term of pole `without[r]` (its scale keeps it). `inv` is
/// scratch (8 G). Only where [`fused`]`(k, d)`.
#[allow(clippy::too_many_arguments)]
pub(super) fn eval(
    k: Kernels,
    poles: &Poles<'_>,
    d: usize,
    origin: &[f64],
    tau: &[f64],
    without: Option<&[usize]>,
    out: &mut [f64],
    scale: &mut [f64],
    inv: &mut Vec<f64>,
) {
    assert!(fused(k, d), "no fused evaluation by {k:?} here for d = {d}");
    let (r_n, np, lanes) = (origin.len(), d * (d + 1) / 2, k.lanes());
    let stride = 2 * r_n;
    assert!(tau.len() == r_n && scale.len() == r_n && out.len() >= stride * np);
    assert!(poles.s.len() == poles.p.len() * np && poles.tr.len() == poles.p.len());
    inv.resize(LANES * poles.p.len(), 0.0);
    for r0 in (0..r_n).step_by(lanes) {
        let m = lanes.min(r_n - r0);
        // A short last block repeats its last point (its results are dropped).
        let lane = |j: usize| r0 + j.min(m - 1);
        let inp = BlockIn {
            o: std::array::from_fn(|j| origin[lane(j)]),
            t: std::array::from_fn(|j| tau[lane(j)]),
            // No pole has index −1: lanes without an exclusion keep every term.
            skip: std::array::from_fn(|j| match without {
                Some(w) if j < m => w[r0 + j] as i64,
                _ => -1,
            }),
        };
        let mut res = BlockOut { tv: [[0.0; LANES]; 21], tpv: [[0.0; LANES]; 21], sc: [0.0; LANES] };
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `fused` checked that the CPU has the kernels' features.
        unsafe {
            match (k, np) {
                (Kernels::Avx512, 6) => block::<6>(poles, &inp, inv, &mut res),
                (Kernels::Avx512, _) => block::<21>(poles, &inp, inv, &mut res),
                (_, 6) => block_avx2::<6>(poles, &inp, inv, &mut res),
                _ => block_avx2::<21>(poles, &inp, inv, &mut res),
            }
        }
        let column = |k: usize| k * stride + 2 * r0;
        for k in 0..np {
            out[column(k)..][..m].copy_from_slice(&res.tv[k][..m]);
            out[column(k) + m..][..m].copy_from_slice(&res.tpv[k][..m]);
        }
        scale[r0..r0 + m].copy_from_slice(&res.sc[..m]);
    }
}

/// One block's points, lane by lane: origins, offsets from them, and the pole
/// whose term each leaves out (−1: none). A kernel of fewer lanes reads the first ones.
struct BlockIn {
    o: [f64; LANES],
    t: [f64; LANES],
    skip: [i64; LANES],
}

/// One block's sums: entry k of T − I and of T' at lane j (the first
/// d(d+1)/2 entries written), and the scale.
struct BlockOut {
    tv: [[f64; LANES]; 21],
    tpv: [[f64; LANES]; 21],
    sc: [f64; LANES],
}

/// One block of eight points: T − I into `res.tv`, T' into `res.tpv`, the scale
/// into `res.sc`.
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn block<const NP: usize>(poles: &Poles<'_>, inp: &BlockIn, inv: &mut [f64], res: &mut BlockOut) {
    // SAFETY (every load and store below): each pointer is that of an array or
    // chunk of exactly LANES f64, and loadu/storeu need no alignment.
    let ov = _mm512_loadu_pd(inp.o.as_ptr());
    let tauv = _mm512_loadu_pd(inp.t.as_ptr());
    let skipv = _mm512_loadu_epi64(inp.skip.as_ptr());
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
    for (dst, a) in res.tv.iter_mut().zip(&acc) {
        _mm512_storeu_pd(dst.as_mut_ptr(), *a);
    }
    _mm512_storeu_pd(res.sc.as_mut_ptr(), scale);
    let mut acc = [_mm512_setzero_pd(); NP];
    for ((&p, row), r) in poles.p.iter().zip(poles.s.chunks_exact(NP)).zip(inv.chunks_exact(LANES)) {
        let r = _mm512_loadu_pd(r.as_ptr());
        let wd = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(p), r), r);
        for (a, &s) in acc.iter_mut().zip(row) {
            *a = _mm512_fmadd_pd(wd, _mm512_set1_pd(s), *a);
        }
    }
    for (dst, a) in res.tpv.iter_mut().zip(&acc) {
        _mm512_storeu_pd(dst.as_mut_ptr(), *a);
    }
}

/// [`block`] on four points (lanes 0..4 of each array) with AVX2 and FMA: the
/// reciprocals and the scale in a first pass, then the entries in passes of at
/// most 11 accumulators (AVX2 has 16 registers).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn block_avx2<const NP: usize>(poles: &Poles<'_>, inp: &BlockIn, inv: &mut [f64], res: &mut BlockOut) {
    // SAFETY (every load and store below): each pointer is that of an array or
    // chunk of at least four f64 (or i64), and loadu/storeu need no alignment.
    let ov = _mm256_loadu_pd(inp.o.as_ptr());
    let tauv = _mm256_loadu_pd(inp.t.as_ptr());
    let skipv = _mm256_loadu_si256(inp.skip.as_ptr().cast());
    let x = _mm256_add_pd(ov, tauv);
    let one = _mm256_set1_pd(1.0);
    let sign = _mm256_set1_pd(-0.0);
    let mut scale = one;
    for (g, ((&p, &tr), r_out)) in poles.p.iter().zip(poles.tr).zip(inv.chunks_exact_mut(4)).enumerate() {
        let r = _mm256_div_pd(one, _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(p), ov), tauv));
        let wv = _mm256_mul_pd(x, r);
        scale = _mm256_fmadd_pd(_mm256_andnot_pd(sign, wv), _mm256_set1_pd(tr), scale);
        let dropped = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_set1_epi64x(g as i64), skipv));
        _mm256_storeu_pd(r_out.as_mut_ptr(), _mm256_andnot_pd(dropped, r));
    }
    _mm256_storeu_pd(res.sc.as_mut_ptr(), scale);
    if NP == 6 {
        accumulate_avx2::<NP, 0, 6, false>(poles, x, inv, &mut res.tv);
        accumulate_avx2::<NP, 0, 6, true>(poles, x, inv, &mut res.tpv);
    } else {
        accumulate_avx2::<NP, 0, 11, false>(poles, x, inv, &mut res.tv);
        accumulate_avx2::<NP, 11, 10, false>(poles, x, inv, &mut res.tv);
        accumulate_avx2::<NP, 0, 11, true>(poles, x, inv, &mut res.tpv);
        accumulate_avx2::<NP, 11, 10, true>(poles, x, inv, &mut res.tpv);
    }
}

/// Entries K0..K0 + KN of T − I (or of T' with `SLOPE`) at four points x from
/// the stored reciprocals 1/(p_g − x) (zero for a left-out term).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn accumulate_avx2<const NP: usize, const K0: usize, const KN: usize, const SLOPE: bool>(
    poles: &Poles<'_>,
    x: __m256d,
    inv: &[f64],
    out: &mut [[f64; LANES]; 21],
) {
    // SAFETY: chunks of four f64 and arrays of LANES ≥ 4 f64.
    let mut acc = [_mm256_setzero_pd(); KN];
    for ((&p, row), r) in poles.p.iter().zip(poles.s.chunks_exact(NP)).zip(inv.chunks_exact(4)) {
        let r = _mm256_loadu_pd(r.as_ptr());
        let w = if SLOPE { _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(p), r), r) } else { _mm256_mul_pd(x, r) };
        for (a, &s) in acc.iter_mut().zip(&row[K0..K0 + KN]) {
            *a = _mm256_fmadd_pd(w, _mm256_set1_pd(s), *a);
        }
    }
    for (dst, a) in out[K0..K0 + KN].iter_mut().zip(&acc) {
        _mm256_storeu_pd(dst.as_mut_ptr(), *a);
    }
}

/// The couplings the scalar sums read: poles p_g, cum[g] (pole g owns basis
/// columns cum[g]..cum[g + 1]) and the bases V_g (d × Σ r_g, column-major).
pub(super) struct Couplings<'a> {
    pub p: &'a [f64],
    pub cum: &'a [usize],
    pub basis: &'a [f64],
}

/// Σ_g q_{r,g}/(p_g − x_r), Σ_g p_g q_{r,g}/(p_g − x_r)² and Σ_g p_g q_{r,g}/(p_g − x_r)³
/// at every x_r = origin_r + τ_r into `sum`, `slope` and `bend`, with
/// q_{r,g} = ‖V_gᵀu_r‖² of the unit vectors `u` (R × d, column-major) formed in
/// registers too (its d multiply-adds per pole hide under the division).
/// Only where [`fused`]`(k, d)`.
pub(super) fn sums(
    k: Kernels,
    c: &Couplings<'_>,
    d: usize,
    origin: &[f64],
    tau: &[f64],
    u: &[f64],
    (sum, slope, bend): (&mut [f64], &mut [f64], &mut [f64]),
) {
    assert!(fused(k, d), "no fused sums by {k:?} here for d = {d}");
    let (r_n, lanes) = (origin.len(), k.lanes());
    assert!(tau.len() == r_n && u.len() == r_n * d);
    assert!(sum.len() == r_n && slope.len() == r_n && bend.len() == r_n);
    assert!(c.cum.len() == c.p.len() + 1 && c.basis.len() == c.cum[c.p.len()] * d);
    for r0 in (0..r_n).step_by(lanes) {
        let m = lanes.min(r_n - r0);
        // A short last block repeats its last point (its results are dropped).
        let lane = |j: usize| r0 + j.min(m - 1);
        let o: [f64; LANES] = std::array::from_fn(|j| origin[lane(j)]);
        let t: [f64; LANES] = std::array::from_fn(|j| tau[lane(j)]);
        let uv: [[f64; LANES]; 6] =
            std::array::from_fn(|c| std::array::from_fn(|j| if c < d { u[c * r_n + lane(j)] } else { 0.0 }));
        let mut out = [[0.0; LANES]; 3];
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `fused` checked that the CPU has the kernels' features.
        unsafe {
            let u3: &[[f64; LANES]; 3] = uv[..3].try_into().unwrap();
            match (k, d) {
                (Kernels::Avx512, 3) => sums_block::<3>(c, &o, &t, u3, &mut out),
                (Kernels::Avx512, _) => sums_block::<6>(c, &o, &t, &uv, &mut out),
                (_, 3) => sums_block_avx2::<3>(c, &o, &t, u3, &mut out),
                _ => sums_block_avx2::<6>(c, &o, &t, &uv, &mut out),
            }
        }
        sum[r0..r0 + m].copy_from_slice(&out[0][..m]);
        slope[r0..r0 + m].copy_from_slice(&out[1][..m]);
        bend[r0..r0 + m].copy_from_slice(&out[2][..m]);
    }
}

/// The three sums of one block of points with vectors `u` (entry k, lane j), for
/// one vector width: one body for `sums_block` (AVX-512F, eight points) and
/// `sums_block_avx2` (AVX2 and FMA, four; lanes beyond four are ignored).
macro_rules! sums_kernel {
    ($name:ident, $feature:literal, $v:ty, $load:ident, $store:ident, $set1:ident, $zero:ident, $add:ident,
     $sub:ident, $mul:ident, $div:ident, $fmadd:ident) => {
        /// One block of the scalar sums (`sums_kernel!`).
        ///
        /// # Safety
        /// The CPU must support the kernel's target features.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        unsafe fn $name<const D: usize>(
            c: &Couplings<'_>,
            o: &[f64; LANES],
            t: &[f64; LANES],
            u: &[[f64; LANES]; D],
            out: &mut [[f64; LANES]; 3],
        ) {
            // SAFETY (loads and stores): arrays of LANES f64, at least a vector's.
            let ov = $load(o.as_ptr());
            let tv = $load(t.as_ptr());
            let uv: [$v; D] = std::array::from_fn(|k| $load(u[k].as_ptr()));
            let one = $set1(1.0);
            let (mut sum, mut slope, mut bend) = ($zero(), $zero(), $zero());
            for (g, &pg) in c.p.iter().enumerate() {
                let mut q = $zero();
                for v in c.basis[c.cum[g] * D..c.cum[g + 1] * D].chunks_exact(D) {
                    let mut dot = $mul(uv[0], $set1(v[0]));
                    for k in 1..D {
                        dot = $fmadd(uv[k], $set1(v[k]), dot);
                    }
                    q = $fmadd(dot, dot, q);
                }
                let pv = $set1(pg);
                let inv = $div(one, $sub($sub(pv, ov), tv));
                let d = $mul($mul($mul(pv, q), inv), inv);
                sum = $fmadd(q, inv, sum);
                slope = $add(slope, d);
                bend = $fmadd(d, inv, bend);
            }
            $store(out[0].as_mut_ptr(), sum);
            $store(out[1].as_mut_ptr(), slope);
            $store(out[2].as_mut_ptr(), bend);
        }
    };
}

sums_kernel!(
    sums_block,
    "avx512f",
    __m512d,
    _mm512_loadu_pd,
    _mm512_storeu_pd,
    _mm512_set1_pd,
    _mm512_setzero_pd,
    _mm512_add_pd,
    _mm512_sub_pd,
    _mm512_mul_pd,
    _mm512_div_pd,
    _mm512_fmadd_pd
);
sums_kernel!(
    sums_block_avx2,
    "avx2,fma",
    __m256d,
    _mm256_loadu_pd,
    _mm256_storeu_pd,
    _mm256_set1_pd,
    _mm256_setzero_pd,
    _mm256_add_pd,
    _mm256_sub_pd,
    _mm256_mul_pd,
    _mm256_div_pd,
    _mm256_fmadd_pd
);
