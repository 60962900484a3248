//! Criterion benches of the exact propagation and the relay closed loop.

use criterion::{criterion_group, criterion_main, Criterion};
use flexcraft_core::control::{run, AxisLaw, RunOptions};
use flexcraft_core::phase::{propagate, Plant};

fn plant(n: usize) -> Plant {
    let omega: Vec<f64> = (0..n).map(|i| 0.2 + 20.0 * (i as f64 + 0.5) / n as f64).collect();
    let c: Vec<f64> = (0..n).map(|i| 0.01 + 0.04 * ((i * 7919) % 97) as f64 / 97.0).collect();
    Plant::new(1, vec![1.0 / 500.0], omega, vec![0.0; n], c.clone(), c).expect("valid plant")
}

fn benches(cr: &mut Criterion) {
    let p = plant(1000);
    let n = 10_000;
    let torques: Vec<f64> = (0..n).map(|k| [1.0, 0.0, -1.0][k % 3]).collect();
    let dt = vec![0.05; n];
    let x0 = vec![0.0; p.state_len()];
    cr.bench_function("propagate 1000 modes x 10000 intervals", |b| {
        b.iter(|| propagate(&p, &x0, &torques, &dt).expect("propagates"))
    });
    let p10 = plant(10);
    let law = AxisLaw::Relay { torque: 5.0, deadband: 2e-3, hysteresis: 5e-4, lead: 2.0, min_on: 0.0 };
    let mut x10 = vec![0.0; p10.state_len()];
    x10[0] = 0.02;
    cr.bench_function("relay 10 modes 100 s", |b| {
        b.iter(|| run(&p10, &[law], &x10, 100.0, &RunOptions::default()).expect("runs"))
    });
    // The model of benches/bench_phase.py (numpy seed 2, ω and k quartered; 416 switches),
    // so that the core's share of that comparison is measured alone.
    let omega = vec![
        0.3229758052986875,
        0.5049839135687297,
        0.9801103131646871,
        1.3449800645341163,
        1.4110983711348888,
        1.5275311598999104,
        3.020497603529987,
        3.304293423634183,
        3.656374607718383,
        4.080417415941688,
    ];
    let k = [
        0.14166075153815594,
        0.03964041016807069,
        0.10957612072418482,
        0.16815108139719376,
        0.10713920663435664,
        0.15921313882034382,
        0.24194039824218497,
        0.17155854352163225,
        0.09942714618730647,
        0.04884501100572428,
    ];
    let c: Vec<f64> = k.iter().map(|k| (k / 500.0f64).sqrt()).collect();
    let pb = Plant::new(1, vec![1.0 / 500.0], omega, vec![0.0; 10], c.clone(), c).expect("valid plant");
    let mut xb = vec![0.0; pb.state_len()];
    xb[0] = 0.02;
    cr.bench_function("relay 10 modes 100 s (bench_phase.py model)", |b| {
        b.iter(|| run(&pb, &[law], &xb, 100.0, &RunOptions::default()).expect("runs"))
    });
}

criterion_group! { name = phase; config = Criterion::default().sample_size(20); targets = benches }
criterion_main!(phase);
