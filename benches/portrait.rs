//! The portrait engine (criterion), one thread unless the name says otherwise.
//!
//! Small craft on the dense route, the workloads of fine portraits: a 1-D line
//! of 10,000 points and a 200 × 200 grid, modes in frequency order and tracked
//! along the last grid axis, for `geo_comsat` (every wing's drive angle, × the
//! hub's yaw inertia) and `panels_platforms` (a free-floating hub with four
//! hinged panels and two platforms, 14 coordinates: every hinge stiffness, ×
//! the first platform's mass). Cold single points (scattered points, each run
//! as a sweep of its own), and the bundled station (≥ 100 coordinates,
//! structured route). Per-point cost is the time divided by the point count.
//! After the timings the per-stage breakdown of each dense workload (its first
//! 2000 points, each chunk of 20 timed three times and its fastest run kept; a
//! group's reduction and eigen stage shared by its points; cold points one at
//! a time) and
//! how many of all its points took the pipeline or fell back to the general
//! solution are printed.
//! Run: `cargo bench --bench portrait`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use flexcraft_core::portrait::{Carry, Grid, PortraitOptions, Sweep, Target, Workers};
use flexcraft_core::structured::Solver;
use flexcraft_core::{Description, ElementKind};
use std::time::Duration;

#[path = "flat.rs"]
mod flat;

/// Slot `slot` of every element of kind `kind`, scaled to move together from
/// their base values (the first element's value is the swept one); `mirror`
/// negates the scale of an element whose third parameter points against the
/// first one's (mirror-image wings' drive angles).
fn every(desc: &Description, kind: ElementKind, slot: usize, name: &str, mirror: bool) -> (Target, f64) {
    let mut at = 0;
    let (mut indices, mut scales, mut first) = (Vec::new(), Vec::new(), None::<(f64, [f64; 3])>);
    for (j, k) in desc.kinds().iter().enumerate() {
        let p = desc.element_params(j);
        if *k == kind {
            let axis = [p[3], p[4], p[5]];
            let (v0, a0) = *first.get_or_insert((p[slot], axis));
            let dot: f64 = (0..3).map(|i| a0[i] * axis[i]).sum();
            indices.push(at + slot);
            scales.push(if mirror { dot.signum() } else { p[slot] / v0 });
        }
        at += p.len();
    }
    let (v0, _) = first.expect("an element of the swept kind");
    (Target { name: name.into(), indices, scales }, v0)
}

/// Flat index of slot `slot` of the first element of kind `kind`, and its value.
fn first(desc: &Description, kind: ElementKind, slot: usize, name: &str) -> (Target, f64) {
    let j = desc.kinds().iter().position(|k| *k == kind).expect("an element of that kind");
    let at: usize = (0..j).map(|i| desc.element_params(i).len()).sum();
    (Target { name: name.into(), indices: vec![at + slot], scales: vec![1.0] }, desc.element_params(j)[slot])
}

/// `n` values from `lo` to `hi` (inclusive).
fn span(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1).max(1) as f64).collect()
}

/// The two swept parameters of a craft with their base values.
fn parameters(name: &str, desc: &Description) -> [(Target, f64); 2] {
    match name {
        "geo_comsat" => [
            every(desc, ElementKind::SolarPanel, 9, "drive angles", true),
            first(desc, ElementKind::Hub, 9, "hub.inertia[2][2]"),
        ],
        _ => [
            every(desc, ElementKind::HingedPanel, 19, "hinge stiffness", false),
            first(desc, ElementKind::Platform, 9, "platform[0].mass"),
        ],
    }
}

/// A line of `n` points of the first parameter, or an `n × n` grid of both
/// (the first parameter fastest); tracked along the last grid axis.
fn sweep(name: &str, n: usize, two_d: bool, track: bool, solver: Solver) -> Sweep {
    let desc = flat::load(name);
    let [(a, a0), (b, b0)] = parameters(name, &desc);
    let range = |v0: f64| if name == "geo_comsat" && v0.abs() < 90.0 { (0.0, 180.0) } else { (0.5 * v0, 1.5 * v0) };
    let ((alo, ahi), (blo, bhi)) = (range(a0), (0.8 * b0, 1.2 * b0));
    let (targets, grid) = if two_d {
        (vec![b, a], vec![span(blo, bhi, n), span(alo, ahi, n)])
    } else {
        (vec![a], vec![span(alo, ahi, n)])
    };
    let opts = PortraitOptions { track: track.then_some(grid.len() - 1), solver, ..Default::default() };
    Sweep::new(desc, targets, Grid::Product(grid), opts).expect("sweep")
}

/// `n` points scattered over the 2-D range (a golden-ratio sequence), each run
/// on its own ([`cold`]): single points, with nothing set up before them.
fn scattered(name: &str, n: usize) -> Sweep {
    let desc = flat::load(name);
    let [(a, a0), (b, b0)] = parameters(name, &desc);
    let frac = |i: usize, s: f64| (i as f64 * s).fract();
    let (ca, cb): (Vec<f64>, Vec<f64>) =
        (0..n).map(|i| (a0 * (0.5 + frac(i, 0.618_034)), b0 * (0.8 + 0.4 * frac(i, 0.754_878)))).unzip();
    let opts = PortraitOptions { solver: Solver::Dense, ..Default::default() };
    Sweep::new(desc, vec![a, b], Grid::Points(vec![ca, cb]), opts).expect("sweep")
}

/// Every point of `s` as a sweep of its own (a fresh carry each).
fn cold(s: &Sweep) {
    for i in 0..s.n_points() {
        black_box(s.run(i..i + 1, &mut Carry::default()).expect("run"));
    }
}

fn run(s: &Sweep) -> Carry {
    let mut carry = Carry::default();
    black_box(s.run(0..s.n_points(), &mut carry).expect("run"));
    carry
}

fn portrait(c: &mut Criterion) {
    let one = Workers::new(Some(1)).expect("threads");
    let mut dense = Vec::new();
    for name in ["geo_comsat", "panels_platforms"] {
        for (shape, n, two_d) in [("line_10000", 10_000, false), ("grid_200x200", 200, true)] {
            for track in [false, true] {
                let order = if track { "tracked" } else { "frequency" };
                dense.push((format!("{name}/{shape}/{order}"), sweep(name, n, two_d, track, Solver::Dense)));
            }
        }
        dense.push((format!("{name}/cold_1000"), scattered(name, 1000)));
    }
    let mut group = c.benchmark_group("portrait");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(5));
    for (label, s) in &dense {
        if label.ends_with("cold_1000") {
            group.bench_function(format!("{label}/threads_1"), |b| b.iter(|| one.install(|| cold(s))));
        } else {
            group.bench_function(format!("{label}/threads_1"), |b| b.iter(|| one.install(|| run(s))));
        }
    }
    let two = Workers::new(Some(2)).expect("threads");
    let geo = &dense[0].1;
    group.bench_function("geo_comsat/line_10000/frequency/threads_2", |b| b.iter(|| two.install(|| run(geo))));
    let station = sweep("station", 100, false, false, Solver::Auto);
    group.bench_function("station/line_100/threads_1", |b| b.iter(|| one.install(|| run(&station))));
    group.finish();
    println!(
        "per-point stages (µs, one worker: the sum over chunks of {CHUNK} points of each chunk's fastest of \
         {REPEATS} timed runs, which a loaded host's preemptions do not reach) and how every point was solved \
         (pipeline, or the general solution as fallback):"
    );
    for (label, s) in &dense {
        // Cold points one at a time (each a single point), the others in
        // chunks (their points in groups, one per lane).
        let chunk = if label.ends_with("cold_1000") { 1 } else { CHUNK };
        let n = s.n_points().min(CHUNK * 100);
        let b = s.stage_costs(0..n, chunk, REPEATS).expect("breakdown");
        let best = [b.assembly, b.reduction, b.eigen, b.extraction];
        let st = s.breakdown(0..s.n_points()).expect("breakdown").stats;
        let per = |t: f64| t * 1e6 / n as f64;
        println!(
            "  {label:42} assembly {:5.2}  reduction {:5.2}  eigen {:5.2}  extraction {:5.2}  total {:5.2}   \
             pipeline {} fallback {}",
            per(best[0]),
            per(best[1]),
            per(best[2]),
            per(best[3]),
            per(best.iter().sum()),
            st.dense,
            st.general
        );
    }
}

/// Points per timed chunk of the stage breakdown, and runs per chunk.
const CHUNK: usize = 20;
const REPEATS: usize = 3;

criterion_group!(benches, portrait);
criterion_main!(benches);
