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
}

criterion_group! { name = phase; config = Criterion::default().sample_size(20); targets = benches }
criterion_main!(phase);
