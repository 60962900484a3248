//! One modal physical model of each bundled example (criterion).
//! Run: `cargo bench --bench modal`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use flexcraft_core::modal::{ModalOptions, ModalSolution};

#[path = "flat.rs"]
mod flat;

fn modal(c: &mut Criterion) {
    let opts = ModalOptions::default();
    for name in flat::EXAMPLES {
        let desc = flat::load(name);
        c.bench_function(&format!("modal/{name}"), |b| {
            b.iter(|| ModalSolution::compute(black_box(&desc), &opts).expect("modal"))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = modal
}
criterion_main!(benches);
