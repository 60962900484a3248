//! Every lane of the lane kernels against the scalar kernels on its own point,
//! bit for bit, compiled portable and (where the CPU has it) for AVX2.

use super::super::kernels;
use nalgebra::DMatrix;
use proptest::prelude::*;

/// A deterministic stream of uniforms in [0, 1) (splitmix64).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / 2f64.powi(64)
    }

    fn matrix(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| 2.0 * self.next() - 1.0)
    }
}

const KINDS: usize = 9;
const NAN: usize = 7;
const SUBNORMAL: usize = 8;

/// A symmetric n × n matrix of kind `kind`: 0 a graded spectrum, 1
/// clustered eigenvalues, 2 diagonal (every reflection skipped), 3 a zero
/// first column below the subdiagonal and two decoupled blocks (skipped
/// reflections, a split tridiagonal), 4 entries spread over 12 decades, 5
/// tiny and 6 huge (`pythag` takes `hypot`), 7 a NaN (QL does not
/// converge), 8 near underflow (squares lost, QL may not converge).
fn symmetric(kind: usize, n: usize, seed: u64) -> DMatrix<f64> {
    let mut rng = Stream(seed.wrapping_mul(31).wrapping_add(kind as u64));
    let b = rng.matrix(n, n);
    let spd = &b * b.transpose() + DMatrix::identity(n, n);
    match kind {
        0 => {
            let g = DMatrix::from_fn(n, n, |i, j| if i == j { 10f64.powf(-(i as f64) / 2.0) } else { 0.0 });
            &g * spd * &g
        }
        1 => {
            let q = rng.matrix(n, n).qr().q();
            let lam =
                DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 + (i / 3) as f64 + 1e-13 * (i % 3) as f64 } else { 0.0 });
            let a = &q * lam * q.transpose();
            (&a + a.transpose()) * 0.5
        }
        2 => DMatrix::from_fn(n, n, |i, j| if i == j { spd[(i, i)] } else { 0.0 }),
        3 => DMatrix::from_fn(n, n, |i, j| {
            let (lo, hi) = (i.min(j), i.max(j));
            if (lo == 0 && hi >= 2) || (lo < n / 2 && hi >= n / 2) {
                0.0
            } else {
                spd[(i, j)]
            }
        }),
        4 => {
            let b = DMatrix::from_fn(n, n, |i, j| b[(i, j)] * 10f64.powf(12.0 * rng.next() - 6.0));
            &b * b.transpose()
        }
        5 => spd * 1e-152,
        6 => spd * 3e151,
        SUBNORMAL => spd * 1e-305,
        _ => {
            let mut a = spd;
            if n > 0 {
                a[(n / 2, n / 3)] = f64::NAN;
                a[(n / 3, n / 2)] = f64::NAN;
            }
            a
        }
    }
}

/// Everything the eigen stage computes: d, e, τ and the reflectors after
/// the reduction, Q, W Q, and QL's (converged, d, e, vectors) on W Q and
/// on Q, per point.
#[derive(Debug, Clone)]
struct Stage {
    reduced: Vec<Vec<f64>>,
    q: Vec<f64>,
    wq: Vec<f64>,
    ql_w: (bool, Vec<Vec<f64>>),
    ql_q: (bool, Vec<Vec<f64>>),
}

const W_ROWS: usize = 3;

fn ql_scalar(mut v: Vec<f64>, rows: usize, mut d: Vec<f64>, mut e: Vec<f64>) -> (bool, Vec<Vec<f64>>) {
    let n = d.len();
    let ok = crate::linalg::ql_implicit(&mut v, rows, &mut d, &mut e, n).is_ok();
    (ok, vec![d, e, v])
}

/// The scalar kernels on one point.
fn scalar(a: &DMatrix<f64>, w: &DMatrix<f64>) -> Stage {
    let n = a.nrows();
    let mut z = a.as_slice().to_vec();
    let (mut d, mut e, mut tau, mut p) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    kernels::tridiagonalize(&mut z, n, &mut d, &mut e, &mut tau, &mut p);
    let mut q = vec![0.0; n * n];
    kernels::tridiagonal_factor(&z, &tau, n, &mut q);
    let mut wq = w.as_slice().to_vec();
    kernels::times_tridiagonal_factor(&z, &tau, n, &mut wq, W_ROWS);
    let ql_w = ql_scalar(wq.clone(), W_ROWS, d.clone(), e.clone());
    let ql_q = ql_scalar(q.clone(), n, d.clone(), e.clone());
    Stage { reduced: vec![d, e, tau, z], q, wq, ql_w, ql_q }
}

fn interleave<const L: usize>(m: &[DMatrix<f64>]) -> Vec<[f64; L]> {
    (0..m[0].len()).map(|i| std::array::from_fn(|l| m[l].as_slice()[i])).collect()
}

fn lane<const L: usize>(x: &[[f64; L]], l: usize) -> Vec<f64> {
    x.iter().map(|v| v[l]).collect()
}

/// The lane kernels on L points.
#[inline(always)]
fn lanes<const L: usize>(a: &[DMatrix<f64>], w: &[DMatrix<f64>]) -> Vec<Stage> {
    let n = a[0].nrows();
    let mut z = interleave::<L>(a);
    let (mut d, mut e, mut tau, mut p) = (vec![[0.0; L]; n], vec![[0.0; L]; n], vec![[0.0; L]; n], vec![[0.0; L]; n]);
    super::tridiagonalize(&mut z, n, &mut d, &mut e, &mut tau, &mut p);
    let mut q = vec![[0.0; L]; n * n];
    super::tridiagonal_factor(&z, &tau, n, &mut q);
    let mut wq = interleave::<L>(w);
    super::times_tridiagonal_factor(&z, &tau, n, &mut wq, W_ROWS);
    let (mut vw, mut dw, mut ew) = (wq.clone(), d.clone(), e.clone());
    let ok_w = super::ql_implicit(&mut vw, W_ROWS, &mut dw, &mut ew, n);
    let (mut vq, mut dq, mut eq) = (q.clone(), d.clone(), e.clone());
    let ok_q = super::ql_implicit(&mut vq, n, &mut dq, &mut eq, n);
    (0..L)
        .map(|l| Stage {
            reduced: vec![lane(&d, l), lane(&e, l), lane(&tau, l), lane(&z, l)],
            q: lane(&q, l),
            wq: lane(&wq, l),
            ql_w: (ok_w[l], vec![lane(&dw, l), lane(&ew, l), lane(&vw, l)]),
            ql_q: (ok_q[l], vec![lane(&dq, l), lane(&eq, l), lane(&vq, l)]),
        })
        .collect()
}

/// [`lanes`] compiled for AVX2, as the sweep's AVX2 lane groups are.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn lanes_avx2<const L: usize>(a: &[DMatrix<f64>], w: &[DMatrix<f64>]) -> Vec<Stage> {
    lanes::<L>(a, w)
}

/// Every compilation of [`lanes`] this CPU runs.
fn every_route<const L: usize>(a: &[DMatrix<f64>], w: &[DMatrix<f64>]) -> Vec<Vec<Stage>> {
    let mut out = vec![lanes::<L>(a, w)];
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        out.push(unsafe { lanes_avx2::<L>(a, w) });
    }
    out
}

/// Bit for bit; a NaN equals any NaN (its payload is the CPU's choice of
/// operand, which a compiler may swap).
fn same(x: &[f64], y: &[f64]) -> bool {
    x.len() == y.len() && x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()))
}

fn assert_same(got: &Stage, want: &Stage, what: &str) {
    for (g, w) in got.reduced.iter().zip(&want.reduced) {
        assert!(same(g, w), "{what}: reduction {g:?} != {w:?}");
    }
    assert!(same(&got.q, &want.q), "{what}: Q");
    assert!(same(&got.wq, &want.wq), "{what}: W Q");
    for (name, g, w) in [("W Q", &got.ql_w, &want.ql_w), ("Q", &got.ql_q, &want.ql_q)] {
        assert_eq!(g.0, w.0, "{what}: QL on {name} converged");
        for (x, y) in g.1.iter().zip(&w.1) {
            assert!(same(x, y), "{what}: QL on {name}: {x:?} != {y:?}");
        }
    }
}

/// The points of `kinds` at size n, and their W (3 × n).
fn points(kinds: &[usize], n: usize, seed: u64) -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) {
    let a = kinds.iter().enumerate().map(|(l, &k)| symmetric(k, n, seed + l as u64)).collect();
    let w = (0..kinds.len()).map(|l| Stream(seed ^ (l as u64) << 32).matrix(W_ROWS, n)).collect();
    (a, w)
}

/// Every lane of every route equals the scalar kernels on its point.
fn check<const L: usize>(kinds: &[usize; L], n: usize, seed: u64) -> Vec<Stage> {
    let (a, w) = points(kinds, n, seed);
    let want: Vec<Stage> = a.iter().zip(&w).map(|(a, w)| scalar(a, w)).collect();
    for (r, got) in every_route::<L>(&a, &w).iter().enumerate() {
        for l in 0..L {
            assert_same(&got[l], &want[l], &format!("n = {n}, kinds {kinds:?}, route {r}, lane {l}"));
        }
    }
    want
}

#[test]
fn every_lane_is_its_scalar_point() {
    for n in 0..=16 {
        for kinds in [[0, 1, 2, 3], [4, 5, 6, NAN], [3, 0, NAN, 4], [2, SUBNORMAL, 5, 1]] {
            let want = check::<4>(&kinds, n, 7);
            for (l, &k) in kinds.iter().enumerate() {
                // The NaN spreads through the reduction: that lane fails, and
                // none of ordinary scale.
                if k != SUBNORMAL {
                    let fails = k == NAN && n > 1;
                    assert_eq!(!want[l].ql_w.0, fails, "n = {n}, kind {k}");
                    assert_eq!(!want[l].ql_q.0, fails, "n = {n}, kind {k}");
                }
            }
        }
        check::<1>(&[4], n, 3);
        check::<1>(&[NAN], n, 3);
        check::<2>(&[1, 3], n, 5);
        check::<8>(&[0, 1, 2, 3, 4, 5, 6, NAN], n, 11);
        check::<3>(&[SUBNORMAL, NAN, 0], n, 13);
    }
}

#[test]
fn a_lane_does_not_see_its_companions() {
    let n = 14;
    let (a, w) = points(&[4, 0, 1, 2], n, 19);
    let (b, v) = points(&[4, NAN, 3, 6], n, 19);
    let (first, second) = (lanes::<4>(&a, &w), lanes::<4>(&b, &v));
    assert_eq!(a[0], b[0]);
    assert_same(&first[0], &second[0], "lane 0 beside other companions");
    assert!(first[0].ql_q.0 && !second[1].ql_q.0);
}

/// QL alone on L tridiagonals of random signs and magnitudes from 1e-320
/// up (zeros of either sign on the diagonal among them): in about a
/// quarter of them a rotation's √(f² + g²) underflows to 0 and the chase
/// stops there.
fn tridiagonals<const L: usize>(rng: &mut Stream, n: usize) -> (Vec<[f64; L]>, Vec<[f64; L]>) {
    let mut scattered = |lo: f64, span: f64, zeros: f64| -> [f64; L] {
        std::array::from_fn(|_| {
            let x = (2.0 * rng.next() - 1.0) * 10f64.powf(lo + span * rng.next());
            if rng.next() < zeros {
                0f64.copysign(x)
            } else {
                x
            }
        })
    };
    let d = (0..n).map(|_| scattered(-320.0, 40.0, 0.5)).collect();
    let e = (0..n).map(|_| scattered(-320.0, 340.0, 0.0)).collect();
    (d, e)
}

#[inline(always)]
fn ql_lanes<const L: usize>(v: &mut [[f64; L]], d: &mut [[f64; L]], e: &mut [[f64; L]], n: usize) -> [bool; L] {
    super::ql_implicit(v, W_ROWS, d, e, n)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn ql_lanes_avx2<const L: usize>(v: &mut [[f64; L]], d: &mut [[f64; L]], e: &mut [[f64; L]], n: usize) -> [bool; L] {
    ql_lanes(v, d, e, n)
}

#[test]
fn ql_through_underflow_is_its_scalar_points() {
    let mut rng = Stream(5);
    for trial in 0..400 {
        let n = 2 + trial % 12;
        let (d, e) = tridiagonals::<4>(&mut rng, n);
        let v: Vec<[f64; 4]> = (0..W_ROWS * n).map(|_| std::array::from_fn(|_| rng.next())).collect();
        let mut routes = vec![];
        let (mut v1, mut d1, mut e1) = (v.clone(), d.clone(), e.clone());
        routes.push((ql_lanes(&mut v1, &mut d1, &mut e1, n), v1, d1, e1));
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            let (mut v2, mut d2, mut e2) = (v.clone(), d.clone(), e.clone());
            // SAFETY: the CPU has AVX2 (checked just above).
            let ok = unsafe { ql_lanes_avx2(&mut v2, &mut d2, &mut e2, n) };
            routes.push((ok, v2, d2, e2));
        }
        for l in 0..4 {
            let want = ql_scalar(lane(&v, l), W_ROWS, lane(&d, l), lane(&e, l));
            for (ok, v, d, e) in &routes {
                assert_eq!(ok[l], want.0, "trial {trial}, lane {l}");
                for (x, y) in [lane(d, l), lane(e, l), lane(v, l)].iter().zip(&want.1) {
                    assert!(same(x, y), "trial {trial}, lane {l}: {x:?} != {y:?}");
                }
            }
        }
    }
}

#[test]
fn lane_sums_start_where_std_does() {
    assert_eq!(std::iter::empty::<f64>().sum::<f64>().to_bits(), super::SUM_START.to_bits());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Random sizes and kinds in every lane.
    #[test]
    fn random_lanes_are_their_scalar_points(
        n in 0usize..=16,
        kinds in proptest::array::uniform4(0..KINDS),
        seed in any::<u64>(),
    ) {
        check::<4>(&kinds, n, seed);
    }
}
