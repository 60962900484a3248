//! The dense route's eigen stage on L points at once (criterion): Householder
//! tridiagonalisation and implicit QL, rotating the 3-row W Q (frequency
//! order) or the full Q (tracked order), at n = 13 and 14, one point per lane
//! (L = 1: one point at a time, the scalar kernels' work), compiled portable
//! and for AVX2 as the sweep's lane groups are.
//!
//! The points: 16 consecutive points of a grid line, C(t) = C₀ + t C₁ with
//! C₀ symmetric positive definite of eigenvalues spread over four decades (a
//! small craft's ω²), so that neighbouring lanes need similar QL sweeps, as a
//! sweep's lane groups do. The time is the thread's CPU time (so that the
//! shared machine's preemptions drop out) and the throughput is in points:
//! per-point time is its inverse.
//! Run: `cargo bench --bench lanes_eigen`.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use flexcraft_core::portrait::lanes_eigen;
use nalgebra::DMatrix;
use std::time::Duration;

/// Points per timed iteration.
const POINTS: usize = 16;
const W_ROWS: usize = 3;

/// This thread's CPU time, s.
fn cpu_time() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime only writes the timespec it is given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

/// Criterion's timing of `iters` runs of `run` on the thread's CPU clock.
fn cpu_timed(iters: u64, mut run: impl FnMut() -> usize) -> Duration {
    let start = cpu_time();
    for _ in 0..iters {
        assert_eq!(black_box(run()), POINTS, "every point converges");
    }
    Duration::from_secs_f64(cpu_time() - start)
}

/// A deterministic uniform in [−1, 1) per (i, j, salt).
fn noise(i: usize, j: usize, salt: usize) -> f64 {
    let x = ((i * 7919 + j * 104_729 + salt * 1_299_709) as f64 * 0.618_033_988_749_895).fract();
    2.0 * x - 1.0
}

/// The line's points C(t) (n × n column-major each) and W (3 × n).
fn line(n: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let q = DMatrix::from_fn(n, n, |i, j| noise(i, j, 1)).qr().q();
    let lam = DMatrix::from_fn(n, n, |i, j| if i == j { 10f64.powf(4.0 * i as f64 / n as f64) } else { 0.0 });
    let c0 = &q * lam * q.transpose();
    let b = DMatrix::from_fn(n, n, |i, j| noise(i, j, 2));
    let c1 = &b * b.transpose();
    let points = (0..POINTS)
        .map(|p| {
            let c = &c0 + &c1 * (0.01 * p as f64);
            ((&c + c.transpose()) * 0.5).as_slice().to_vec()
        })
        .collect();
    (points, DMatrix::from_fn(W_ROWS, n, |i, j| noise(i, j, 3)).as_slice().to_vec())
}

/// Lane-interleaved groups of L points.
fn groups<const L: usize>(points: &[Vec<f64>]) -> Vec<Vec<[f64; L]>> {
    points.chunks_exact(L).map(|g| (0..g[0].len()).map(|i| std::array::from_fn(|l| g[l][i])).collect()).collect()
}

/// Buffers of one lane group, allocated once.
struct Work<const L: usize> {
    z: Vec<[f64; L]>,
    d: Vec<[f64; L]>,
    e: Vec<[f64; L]>,
    tau: Vec<[f64; L]>,
    p: Vec<[f64; L]>,
    v: Vec<[f64; L]>,
}

/// The eigen stage of every group: W Q rotated (`vectors` false) or Q.
#[inline(always)]
fn stage<const L: usize>(groups: &[Vec<[f64; L]>], w: &[f64], n: usize, vectors: bool, k: &mut Work<L>) -> usize {
    let mut converged = 0;
    for c in groups {
        k.z.copy_from_slice(c);
        lanes_eigen::tridiagonalize(&mut k.z, n, &mut k.d, &mut k.e, &mut k.tau, &mut k.p);
        let rows = if vectors {
            lanes_eigen::tridiagonal_factor(&k.z, &k.tau, n, &mut k.v);
            n
        } else {
            for (v, &x) in k.v.iter_mut().zip(w) {
                *v = [x; L];
            }
            lanes_eigen::times_tridiagonal_factor(&k.z, &k.tau, n, &mut k.v[..W_ROWS * n], W_ROWS);
            W_ROWS
        };
        let ok = lanes_eigen::ql_implicit(&mut k.v[..rows * n], rows, &mut k.d, &mut k.e, n);
        converged += ok.iter().filter(|&&o| o).count();
    }
    converged
}

#[target_feature(enable = "avx2")]
fn stage_avx2<const L: usize>(groups: &[Vec<[f64; L]>], w: &[f64], n: usize, vectors: bool, k: &mut Work<L>) -> usize {
    stage(groups, w, n, vectors, k)
}

fn bench_lanes<const L: usize>(c: &mut Criterion, n: usize) {
    let (points, w) = line(n);
    let groups = groups::<L>(&points);
    let mut k = Work::<L> {
        z: vec![[0.0; L]; n * n],
        d: vec![[0.0; L]; n],
        e: vec![[0.0; L]; n],
        tau: vec![[0.0; L]; n],
        p: vec![[0.0; L]; n],
        v: vec![[0.0; L]; n * n],
    };
    let avx2 = std::arch::is_x86_feature_detected!("avx2");
    let mut group = c.benchmark_group(format!("lanes_eigen/n{n}"));
    group.throughput(Throughput::Elements(POINTS as u64));
    for (order, vectors) in [("frequency", false), ("tracked", true)] {
        group.bench_function(format!("{order}/L{L}/portable"), |b| {
            b.iter_custom(|iters| cpu_timed(iters, || stage(black_box(&groups), &w, n, vectors, &mut k)))
        });
        if avx2 {
            group.bench_function(format!("{order}/L{L}/avx2"), |b| {
                // SAFETY: the CPU has AVX2 (checked above).
                b.iter_custom(|iters| {
                    cpu_timed(iters, || unsafe { stage_avx2(black_box(&groups), &w, n, vectors, &mut k) })
                })
            });
        }
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    for n in [13, 14] {
        bench_lanes::<1>(c, n);
        bench_lanes::<4>(c, n);
        bench_lanes::<8>(c, n);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
