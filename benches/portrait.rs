//! The portrait engine on the bundled examples (criterion): the sun-tracking drive
//! angle of every wing swept over 1,000 points (geo_comsat; 1 and 2 threads) and
//! over 100 points (station, >= 100 coordinates). Per-point cost is the time
//! divided by the point count. Run: `cargo bench --bench portrait`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use flexcraft_core::portrait::{Carry, Grid, PortraitOptions, Sweep, Target, Workers};
use flexcraft_core::{Description, ElementKind};
use std::time::Duration;

#[path = "flat.rs"]
mod flat;

/// Every solar panel's drive angle (slot 9), negated for a wing whose span axis
/// points against the first one's, so that all wings turn alike about it.
fn drive_angles(desc: &Description) -> Target {
    let mut at = 0;
    let (mut indices, mut scales, mut first) = (Vec::new(), Vec::new(), None::<[f64; 3]>);
    for (j, kind) in desc.kinds().iter().enumerate() {
        let p = desc.element_params(j);
        if *kind == ElementKind::SolarPanel {
            let axis = [p[3], p[4], p[5]];
            let a0 = *first.get_or_insert(axis);
            let dot: f64 = (0..3).map(|i| a0[i] * axis[i]).sum();
            indices.push(at + 9);
            scales.push(if dot < 0.0 { -1.0 } else { 1.0 });
        }
        at += p.len();
    }
    Target { name: "drive angles".into(), indices, scales }
}

fn sweep(name: &str, n: usize, track: bool) -> Sweep {
    let desc = flat::load(name);
    let target = drive_angles(&desc);
    let values = (0..n).map(|i| 180.0 * i as f64 / n as f64).collect();
    let opts = PortraitOptions { track: track.then_some(0), ..Default::default() };
    Sweep::new(desc, vec![target], Grid::Product(vec![values]), opts).expect("sweep")
}

fn portrait(c: &mut Criterion) {
    let geo = sweep("geo_comsat", 1000, false);
    let geo_tracked = sweep("geo_comsat", 1000, true);
    let station = sweep("station", 100, false);
    for threads in [1, 2] {
        let workers = Workers::new(Some(threads)).expect("threads");
        for (label, s) in
            [("geo_comsat_1000", &geo), ("geo_comsat_1000_tracked", &geo_tracked), ("station_100", &station)]
        {
            c.bench_function(&format!("portrait/{label}/threads_{threads}"), |b| {
                b.iter(|| {
                    let n = s.n_points();
                    workers.install(|| black_box(s.run(0..n, &mut Carry::default()).expect("run")))
                })
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = portrait
}
criterion_main!(benches);
