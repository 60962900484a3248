//! Cost per solution of the structured solver against the dense route at
//! n = 50, 100, 200, 400 elastic coordinates (criterion).
//! Run: `cargo bench --bench structured`.
//!
//! The craft: a hub with n/4 solar panels (four condensed coordinates each, so
//! n elastic), all different (lengths, masses and drive angles vary), spread
//! around the hub: no pole deflates, the secular equation has n roots.
//!
//! `structured_continued` is one point of a fine portrait line over the hub
//! mass (1000 points over ±5 %, elements cached, roots started from the line's
//! previous points): the per-point cost of a high-resolution sweep.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::structured::{self, Continuation, ElementCache, StructuredOptions};
use flexcraft_core::{Description, ElementKind, Translation};

/// A hub with `n_panels` distinct solar panels.
fn craft(n_panels: usize) -> Description {
    let mut kinds = vec![ElementKind::Hub];
    let mut parts: Vec<Vec<f64>> = vec![vec![2000.0, 3000.0, 0.0, 0.0, 0.0, 2500.0, 0.0, 0.0, 0.0, 2000.0]];
    for i in 0..n_panels {
        let a = 2.0 * std::f64::consts::PI * (i as f64 + 0.37 * (i % 3) as f64) / n_panels as f64;
        let (c, s) = (a.cos(), a.sin());
        let f = 1.0 + 0.3 * ((i * 7919) % 101) as f64 / 101.0;
        let mut p = vec![c, s, 0.1 * (i % 5) as f64, c, s, 0.0, 0.0, 0.0, 1.0, 10.0 * (i % 7) as f64];
        p.extend([20.0 * f, 18.0, 9.0 / f, 8.0]);
        p.extend([2.5 * f, 2.4, 1.0, -0.9 * f]);
        p.extend([2000.0, 1800.0 * f, 500.0, 450.0, 300.0 / f]);
        kinds.push(ElementKind::SolarPanel);
        parts.push(p);
    }
    let slices: Vec<&[f64]> = parts.iter().map(|p| p.as_slice()).collect();
    Description::from_parts(Translation::Free, kinds, &slices).expect("valid bench craft")
}

fn per_point(c: &mut Criterion) {
    let mut group = c.benchmark_group("per_point");
    let omega_k = StructuredOptions { shapes: false, ..Default::default() };
    for n in [50, 100, 200, 400] {
        let desc = craft(n / 4);
        let mut cache = ElementCache::new();
        group.bench_with_input(BenchmarkId::new("structured_cached", n), &desc, |b, d| {
            b.iter(|| structured::compute(black_box(d), &omega_k, &mut cache).expect("structured"))
        });
        let (mut line, mut cont, mut at) = (desc.clone(), Continuation::new(), 0usize);
        group.bench_function(BenchmarkId::new("structured_continued", n), |b| {
            b.iter(|| {
                // The hub mass is the description's first parameter.
                let mass = 1900.0 + 0.2 * at as f64;
                line.set(0, mass).expect("hub mass");
                let sol = structured::compute_continued(&line, &omega_k, &mut cache, &mut cont, &[mass]);
                at = (at + 1) % 1000;
                if at == 0 {
                    cont.clear();
                }
                sol.expect("structured")
            })
        });
        group.bench_with_input(BenchmarkId::new("structured_cold", n), &desc, |b, d| {
            b.iter(|| structured::compute(black_box(d), &omega_k, &mut ElementCache::new()).expect("structured"))
        });
        group.bench_with_input(BenchmarkId::new("dense", n), &desc, |b, d| {
            b.iter(|| ModalSolution::compute(black_box(d), &ModalOptions::default()).expect("dense"))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = per_point
}
criterion_main!(benches);
