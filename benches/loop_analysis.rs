//! The attitude loop per grid point (criterion, one thread): `geo_comsat` about
//! yaw (13 modes), both wings' drive angles swept together over 0–180°, closed
//! by a PD with second-order roll-off and one notch sampled at T = 0.1 s with a
//! 20 ms computation delay, the workload of `benches/bench_loop.py`. The whole
//! point ([`LoopGrid::run`]: modal solve and loop analysis) over a line of 1,000
//! drive angles, then the stages of one point on their own: the modal solve (the
//! sweep's per-point pipeline, as in the loop grid), the exact discretisation of
//! the plant, the closed-loop poles and the whole loop analysis (margins and mode
//! classes are what it adds to the poles). After the timings the stages'
//! medians per point over the line are printed.
//! Run: `cargo bench --bench loop_analysis`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use flexcraft_core::loop_analysis::poles::closed_loop_poles;
use flexcraft_core::loop_analysis::portrait::{LoopGrid, PointLoop};
use flexcraft_core::loop_analysis::{analyse, AxisModel, Controller, LoopOptions, Plant, Sampling, C64};
use flexcraft_core::modal::ModalOptions;
use flexcraft_core::portrait::{Grid, PointScratch, PortraitOptions, Sweep, Target, Workers};
use flexcraft_core::{Description, ElementKind};
use std::time::Duration;

#[path = "flat.rs"]
mod flat;

const T: f64 = 0.1;
const DELAY: f64 = 0.02;
const ZETA: f64 = 0.005;
const YAW: usize = 2;
/// Flat slot of a solar panel's drive angle (degrees).
const DRIVE_ANGLE: usize = 9;

/// `LinearController.from_bandwidth(J_z, 0.02, 0.7, rolloff=(2, 0.2),
/// notches=[(1.12, 0.05, 0.5)]).zpk(0.1)` for `geo_comsat`'s yaw inertia, as
/// `bench_loop.py` builds it: gain, zeros and poles in z, to the last bit (the
/// first pole pair is conjugate to one unit in the last place only).
fn controller() -> Controller {
    let c = |re: f64, im: f64| C64::new(re, im);
    let zeros = vec![
        c(0.998_572_448_251_249, 0.0),
        c(0.990_965_647_121_401_2, 0.111_419_736_385_15),
        c(0.990_965_647_121_401_2, -0.111_419_736_385_15),
        c(-1.0, 0.0),
    ];
    let poles = vec![
        c(0.985_859_258_731_238_9, 0.013_943_549_697_857_83),
        c(0.985_859_258_731_238_9, -0.013_943_549_697_857_828),
        c(0.941_140_786_700_073, 0.091_669_426_292_428_95),
        c(0.941_140_786_700_073, -0.091_669_426_292_428_95),
    ];
    Controller::new(1.118_627_200_597_303_5, zeros, poles).expect("controller")
}

/// `solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg`.
fn wings(desc: &Description) -> Target {
    let mut at = 0;
    let mut indices = Vec::new();
    for (j, k) in desc.kinds().iter().enumerate() {
        if *k == ElementKind::SolarPanel {
            indices.push(at + DRIVE_ANGLE);
        }
        at += desc.element_params(j).len();
    }
    assert_eq!(indices.len(), 2, "geo_comsat has two wings");
    Target { name: "drive angles".into(), indices, scales: vec![1.0, -1.0] }
}

/// This thread's CPU time (s): what a point costs its thread, whatever else
/// the shared machine runs.
fn cpu_time() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime only writes the timespec it is given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

fn angles(n: usize) -> Vec<f64> {
    (0..n).map(|i| 180.0 * i as f64 / (n - 1) as f64).collect()
}

fn options() -> LoopOptions {
    LoopOptions { sampling: Some(Sampling::new(T, DELAY).expect("sampling")), ..LoopOptions::default() }
}

fn line(n: usize) -> LoopGrid {
    let desc = flat::load("geo_comsat");
    let target = wings(&desc);
    let closing = PointLoop { damping: vec![ZETA], controller: controller(), opts: options() };
    LoopGrid::new(desc, vec![target], Grid::Product(vec![angles(n)]), YAW, ModalOptions::default(), closing)
        .expect("loop grid")
}

/// The yaw models of `deg`'s drive angles by the per-point pipeline a loop grid takes.
fn models(desc: &Description, target: &Target, deg: Vec<f64>) -> (Sweep, PointScratch) {
    let opts = PortraitOptions { axes: vec![YAW], ..PortraitOptions::default() };
    let sweep = Sweep::new(desc.clone(), vec![target.clone()], Grid::Product(vec![deg]), opts).expect("sweep");
    let scratch = sweep.point_scratch();
    (sweep, scratch)
}

/// The modal model of yaw at grid point `g`: (inertia, rigid gain, ω, k).
fn yaw_model(sweep: &Sweep, scratch: &mut PointScratch, g: usize) -> (f64, f64, Vec<f64>, Vec<f64>) {
    let m = sweep.axis_model(g, YAW, scratch).expect("the pipeline serves every drive angle");
    (m.inertia, m.rigid_gain, m.omega.to_vec(), m.k.to_vec())
}

/// The stages of grid point `g` (CPU seconds): modal solve, plant, closed-loop poles, whole analysis.
fn stages(sweep: &Sweep, scratch: &mut PointScratch, ctl: &Controller, opts: &LoopOptions, g: usize) -> [f64; 4] {
    let t0 = cpu_time();
    let (inertia, rigid_gain, omega, k) = yaw_model(sweep, scratch, g);
    let t1 = cpu_time();
    let damping = vec![ZETA; omega.len()];
    let axis = AxisModel { inertia, rigid_gain, omega: &omega, k: &k, damping: &damping };
    let plant = Plant::new(&axis, &[], opts.sampling).expect("plant");
    let t2 = cpu_time();
    let mut ol = plant.poles.clone();
    ol.extend(&ctl.poles);
    let lp = |x: C64| {
        let [p, dp, lp] = plant.eval(x);
        let [c, dc, lc] = ctl.eval(x);
        [c * p, dc * p + c * dp, lp + lc]
    };
    black_box(closed_loop_poles(&ol, lp, 1.0).expect("poles"));
    let t3 = cpu_time();
    black_box(analyse(&axis, ctl, opts).expect("loop"));
    let t4 = cpu_time();
    [t1 - t0, t2 - t1, t3 - t2, t4 - t3]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(c: &mut Criterion) {
    let one = Workers::new(Some(1)).expect("threads");
    let grid = line(1000);
    let desc = flat::load("geo_comsat");
    let target = wings(&desc);
    let (ctl, opts) = (controller(), options());
    let (sweep, mut scratch) = models(&desc, &target, angles(200));
    let at_60 = angles(200).iter().position(|&d| d >= 60.0).expect("an angle past 60°");
    let (inertia, rigid_gain, omega, k) = yaw_model(&sweep, &mut scratch, at_60);
    let damping = vec![ZETA; omega.len()];
    let axis = AxisModel { inertia, rigid_gain, omega: &omega, k: &k, damping: &damping };
    let mut group = c.benchmark_group("loop");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(5));
    group.bench_function("geo_comsat_yaw/line_1000/threads_1", |b| {
        b.iter(|| one.install(|| black_box(grid.run(0..1000).expect("run"))))
    });
    group
        .bench_function("geo_comsat_yaw/modal_solve", |b| b.iter(|| black_box(yaw_model(&sweep, &mut scratch, at_60))));
    group
        .bench_function("geo_comsat_yaw/analyse", |b| b.iter(|| black_box(analyse(&axis, &ctl, &opts).expect("loop"))));
    group.finish();
    let runs: Vec<[f64; 4]> = (0..200).map(|g| stages(&sweep, &mut scratch, &ctl, &opts, g)).collect();
    let lines: Vec<f64> = (0..3)
        .map(|_| {
            one.install(|| {
                let t0 = cpu_time();
                black_box(grid.run(0..1000).expect("run"));
                (cpu_time() - t0) / 1000.0
            })
        })
        .collect();
    let per_point = 1e6 * median(lines);
    println!(
        "whole point (modal solve and loop), line of 1000 on one thread: {per_point:.1} µs CPU per point (median \
         of 3 runs); 10^6 points on two cores: {:.0} s",
        per_point / 2.0
    );
    let stage = |i: usize| 1e6 * median(runs.iter().map(|r| r[i]).collect());
    println!(
        "per-point stages (µs, medians over 200 drive angles): modal solve {:.1}, plant {:.1}, closed-loop poles \
         {:.1}, whole analysis {:.1} (margins and modes {:.1} beyond the poles and plant)",
        stage(0),
        stage(1),
        stage(2),
        stage(3),
        stage(3) - stage(2) - stage(1)
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
