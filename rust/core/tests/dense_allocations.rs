//! The dense route allocates nothing per point on its success path: a sweep
//! of twice the points makes as many allocations as one of half (every
//! buffer is a worker's or a chunk's), counted by a global allocator, with
//! every swept element updated from its terms.

use flexcraft_core::portrait::{Carry, Grid, PortraitOptions, Sweep, Workers};
use flexcraft_core::structured::Solver;
use flexcraft_core::ElementKind;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

#[path = "../../../benches/flat.rs"]
mod flat;

mod common;
use common::every;

/// The system allocator, counting allocations.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as `alloc` and `dealloc`.
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations of a run of the sweep's first `points` points on one worker.
fn allocations(sweep: &Sweep, points: usize) -> usize {
    let one = Workers::new(Some(1)).expect("threads");
    one.install(|| {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let out = sweep.run(0..points, &mut Carry::default()).expect("run");
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        drop(out);
        after - before
    })
}

#[test]
fn dense_points_allocate_nothing() {
    let geo = flat::load("geo_comsat");
    let (angles, _) = every(&geo, ElementKind::SolarPanel, 9).expect("an element of the kind");
    let (yaw, j0) = every(&geo, ElementKind::Hub, 9).expect("an element of the kind");
    let (tip, m0_tip) = every(&geo, ElementKind::SolarPanel, 10).expect("an element of the kind");
    let panels = flat::load("panels_platforms");
    let (hinges, c0) = every(&panels, ElementKind::HingedPanel, 19).expect("an element of the kind");
    let (mass, m0) = every(&panels, ElementKind::Platform, 9).expect("an element of the kind");
    let span = |lo: f64, hi: f64, n: usize| (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect();
    let cases = [
        ("geo_comsat line", geo.clone(), vec![angles.clone()], vec![span(0.0, 180.0, 400)]),
        ("geo_comsat masses", geo.clone(), vec![tip], vec![span(0.6 * m0_tip, 1.4 * m0_tip, 400)]),
        ("geo_comsat grid", geo, vec![yaw, angles], vec![span(0.8 * j0, 1.2 * j0, 20), span(0.0, 180.0, 20)]),
        ("panels_platforms line", panels.clone(), vec![hinges.clone()], vec![span(0.5 * c0, 1.5 * c0, 400)]),
        (
            "panels_platforms grid",
            panels,
            vec![mass, hinges],
            vec![span(0.8 * m0, 1.2 * m0, 20), span(0.5 * c0, 1.5 * c0, 20)],
        ),
    ];
    for (name, desc, targets, values) in cases {
        for track in [None, Some(values.len() - 1)] {
            let opts = PortraitOptions { track, solver: Solver::Dense, ..PortraitOptions::default() };
            let sweep = Sweep::new(desc.clone(), targets.clone(), Grid::Product(values.clone()), opts).expect("sweep");
            assert!(sweep.rebuilt_elements().is_empty(), "{name}");
            let (half, all) = (allocations(&sweep, 200), allocations(&sweep, 400));
            // A chunk's row list, collected by doubling, may grow once more;
            // one allocation per point would add 200.
            assert!(all <= half + 2, "{name}, track {track:?}: {} allocations per point", (all - half) as f64 / 200.0);
        }
    }
}
