//! The portrait engine: closed-form frequencies along a sweep, tracking through a
//! crossing, independence of thread count and chunking, errors at grid points.
mod common;

use approx::assert_relative_eq;
use common::*;
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::portrait::{Carry, Chunk, Grid, PortraitOptions, Sweep, Target, Workers};
use flexcraft_core::{CoreError, Description, Translation};

/// Locked hub (J_x = J_z = 40) with point-mass hinged panels: panel 0 turns about
/// x (arm along y), panel 1 about z (arm along x), both 3 kg on 1 m arms 1 m out.
fn two_hinges(c1: f64) -> Description {
    build(
        Translation::Locked,
        vec![
            hub(500.0, [40.0, 45.0, 40.0]),
            hinged([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 3.0, diag(0.0, 0.0, 0.0), 100.0),
            hinged([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 3.0, diag(0.0, 0.0, 0.0), c1),
        ],
    )
}

/// Flat index of hinged panel 1's stiffness (hub 10 + panel 20, last slot).
const C1: usize = 10 + 20 + 19;

fn run_all(sweep: &Sweep, workers: &Workers, chunk: usize) -> Chunk {
    run_chunks(sweep, workers, chunk).expect("chunk")
}

fn stiffness_sweep(values: Vec<f64>, track: Option<usize>, axes: Vec<usize>) -> Sweep {
    let target = Target { name: "hinged_panel[1].stiffness".into(), indices: vec![C1], scales: vec![1.0] };
    let opts = PortraitOptions { axes, track, ..Default::default() };
    Sweep::new(two_hinges(50.0), vec![target], Grid::Product(vec![values]), opts).expect("sweep")
}

#[test]
fn tracked_crossing_follows_the_closed_form_frequencies() {
    // ω² = c/(m d²) (J0 + m R²)/J0 with R = 2, d = 1; about z the other panel adds
    // 3·2² to J0 (its hinge turns about x, so it moves rigidly with θz).
    let omega2 = |c: f64, j0: f64| c / 3.0 * (j0 + 12.0) / j0;
    let values: Vec<f64> = (0..41).map(|i| 50.0 + 150.0 * i as f64 / 40.0).collect();
    let sweep = stiffness_sweep(values.clone(), Some(0), vec![0, 2]);
    let out = run_all(&sweep, &Workers::new(Some(1)).unwrap(), 7);
    assert_eq!(sweep.n_modes(), 2);
    for (p, &c) in values.iter().enumerate() {
        assert_eq!(out.index[p], p);
        assert_relative_eq!(out.omega[2 * p].powi(2), omega2(c, 52.0), max_relative = 1e-10);
        assert_relative_eq!(out.omega[2 * p + 1].powi(2), omega2(100.0, 40.0), max_relative = 1e-10);
        // k per (mode, axis [x, z]): tracked mode 0 is panel 1, about z only.
        let k = &out.k[4 * p..4 * p + 4];
        assert!(k[0] < 1e-14 && k[1] > 0.1 && k[2] > 0.1 && k[3] < 1e-14, "{k:?}");
        assert_relative_eq!(k[1], 12.0 / 52.0, max_relative = 1e-10);
        if p > 0 {
            assert!(out.mac[2 * p] > 1.0 - 1e-12 && out.mac[2 * p + 1] > 1.0 - 1e-12);
        }
    }
    assert!(out.mac[0].is_nan() && out.mac[1].is_nan());
    // Frequency order instead swaps the modes past the crossing (c = 76.9).
    let sorted = run_all(&stiffness_sweep(values, None, vec![0, 2]), &Workers::new(None).unwrap(), 1000);
    assert!(sorted.mac.is_empty());
    let last = sorted.k.len() - 4;
    assert!(sorted.k[last] > 0.1 && sorted.k[last + 1] < 1e-14);
}

#[test]
fn every_point_is_the_standalone_solution_whatever_threads_and_chunks() {
    let desc = mixed(Translation::Free);
    // Both panels' drive angles (slots 9), the first with the opposite sign, and
    // the hinged panel's stiffness (the last parameter): a 5 × 4 grid.
    let angle = Target { name: "drive".into(), indices: vec![10 + 9, 10 + 23 + 9], scales: vec![1.0, -1.0] };
    let n = desc.params().len();
    let stiff = Target { name: "stiffness".into(), indices: vec![n - 1], scales: vec![1.0] };
    let grid = Grid::Product(vec![vec![-30.0, 0.0, 10.0, 45.0, 80.0], vec![150.0, 300.0, 450.0, 600.0]]);
    let opts = PortraitOptions { track: Some(0), ..Default::default() };
    let sweep = Sweep::new(desc.clone(), vec![angle, stiff], grid, opts).unwrap();
    let one = run_all(&sweep, &Workers::new(Some(1)).unwrap(), 1000);
    let two = run_all(&sweep, &Workers::new(Some(2)).unwrap(), 3);
    // Bit for bit (NaN MACs at line starts included).
    let bits =
        |c: &Chunk| [&c.omega, &c.k, &c.alpha_c, &c.mac].map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    assert_eq!(bits(&one), bits(&two));
    assert_eq!((&one.index, &one.lfs, &one.dominant), (&two.index, &two.lfs, &two.dominant));
    assert_eq!(one.mac.iter().filter(|m| m.is_nan()).count(), 4 * sweep.n_modes());
    // Tracking runs along axis 0: points are visited with the angle innermost.
    assert_eq!(&one.index[..6], &[0, 4, 8, 12, 16, 1]);
    let plain = PortraitOptions { axes: vec![1], ..Default::default() };
    let sweep = Sweep::new(desc.clone(), sweep_targets(&desc), Grid::Points(vec![vec![20.0, -5.0]]), plain).unwrap();
    let out = run_all(&sweep, &Workers::new(None).unwrap(), 1);
    for (p, v) in [20.0, -5.0].into_iter().enumerate() {
        let mut d = desc.clone();
        d.set(10 + 9, v).unwrap();
        d.set(10 + 23 + 9, v).unwrap();
        let expect = ModalSolution::compute(&d, &ModalOptions::default()).unwrap();
        let m = sweep.n_modes();
        // Turned panels keep their condensation (m_ee moves by the rounding of
        // |n|² = 1 only): equal to rounding, amplified by the conditioning.
        let k = expect.axis(1).k;
        let k_max = k.iter().copied().fold(0.0, f64::max);
        for (i, (w, ki)) in expect.omega.iter().zip(&k).enumerate() {
            assert_relative_eq!(out.omega[p * m + i], *w, max_relative = 1e-10);
            assert!((out.k[p * m + i] - ki).abs() <= 1e-9 * k_max, "k[{i}]");
        }
    }
}

fn sweep_targets(desc: &Description) -> Vec<Target> {
    assert_eq!(desc.slot_path(1, 9), "solar_panel[0].drive_angle_deg");
    vec![Target {
        name: "solar_panel[*].drive_angle_deg".into(),
        indices: vec![10 + 9, 10 + 23 + 9],
        scales: vec![1.0; 2],
    }]
}

#[test]
fn rows_written_in_place_equal_the_chunks_and_wrong_sizes_are_errors() {
    // Untracked (and tracked along the last axis) sweeps visit in grid order, so
    // a caller can hand run_into views of its final arrays chunk by chunk.
    let values: Vec<f64> = (0..23).map(|i| 40.0 + 9.0 * i as f64).collect();
    for track in [None, Some(0)] {
        let sweep = stiffness_sweep(values.clone(), track, vec![0, 1, 2]);
        assert!(sweep.visits_in_grid_order());
        let workers = Workers::new(Some(2)).unwrap();
        let reference = run_all(&sweep, &workers, 5);
        assert_eq!(reference.index, (0..23).collect::<Vec<_>>());
        let mut whole = Chunk::with_points(23, sweep.n_modes(), 3, track.is_some());
        let mut carry = Carry::default();
        for start in (0..23).step_by(4) {
            let r = start..(start + 4).min(23);
            let mut all = whole.rows();
            let rows = all.points(r.clone(), sweep.n_modes(), 3);
            workers.install(|| sweep.run_into(r, &mut carry, rows)).unwrap();
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&whole.omega), bits(&reference.omega));
        assert_eq!(bits(&whole.k), bits(&reference.k));
        assert_eq!(bits(&whole.alpha_c), bits(&reference.alpha_c));
        assert_eq!(bits(&whole.mac), bits(&reference.mac));
        assert_eq!((&whole.lfs, &whole.dominant), (&reference.lfs, &reference.dominant));
        // Rows for 22 points handed a 23-point range: an error, not a panic.
        let mut short = Chunk::with_points(22, sweep.n_modes(), 3, track.is_some());
        assert!(sweep.run_into(0..23, &mut Carry::default(), short.rows()).is_err());
    }
    let grid = Grid::Product(vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
    let t = |i| Target { name: "c".into(), indices: vec![i], scales: vec![1.0] };
    let opts = PortraitOptions { track: Some(0), ..Default::default() };
    let across = Sweep::new(two_hinges(50.0), vec![t(C1), t(C1 - 20)], grid, opts).unwrap();
    assert!(!across.visits_in_grid_order());
}

#[test]
fn alpha_c_lfs_and_dominant_follow_their_definitions() {
    let sweep = stiffness_sweep(vec![1.0, 80.0], None, vec![2]);
    let opts_f = 1.0;
    let out = run_all(&sweep, &Workers::new(None).unwrap(), 10);
    for p in 0..2 {
        let mut best = (0.0, 0);
        for i in 0..2 {
            let (w, k) = (out.omega[2 * p + i], out.k[2 * p + i]);
            assert_relative_eq!(out.alpha_c[2 * p + i], opts_f * k / (w * w), max_relative = 1e-14);
            let lfs = k >= std::f64::consts::PI.powi(2) / 4.0 && w * w <= 2.0 * k;
            assert_eq!(out.lfs[2 * p + i], lfs);
            if out.alpha_c[2 * p + i] > best.0 {
                best = (out.alpha_c[2 * p + i], i);
            }
        }
        assert_eq!(out.dominant[p], best.1 as i64);
    }
}

#[test]
fn bad_grid_values_are_errors_naming_the_point() {
    let sweep = stiffness_sweep(vec![50.0, -1.0], None, vec![2]);
    let err = sweep.run(0..2, &mut Carry::default()).unwrap_err();
    assert!(err.to_string().ends_with("at grid point 1 (hinged_panel[1].stiffness = -1)"), "{err}");
    match err {
        CoreError::AtPoint { source, index, values } => {
            assert_eq!((index, values), (1, vec![("hinged_panel[1].stiffness".to_string(), -1.0)]));
            match *source {
                CoreError::InvalidParameter { path, .. } => assert_eq!(path, "hinged_panel[1].stiffness"),
                other => panic!("unexpected {other:?}"),
            }
        }
        other => panic!("unexpected {other:?}"),
    }
    let err = stiffness_sweep(vec![0.0], None, vec![2]).run(0..1, &mut Carry::default()).unwrap_err();
    assert!(err.to_string().contains("number of flexure modes changes from 2 to 1"), "{err}");
    let dup = Target { name: "again".into(), indices: vec![C1], scales: vec![1.0] };
    let first = Target { name: "first".into(), indices: vec![C1], scales: vec![1.0] };
    let err = Sweep::new(
        two_hinges(1.0),
        vec![first, dup],
        Grid::Product(vec![vec![1.0], vec![2.0]]),
        PortraitOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("sets the same parameter as first"), "{err}");
    let opts = PortraitOptions { track: Some(3), ..Default::default() };
    let t = Target { name: "c".into(), indices: vec![C1], scales: vec![1.0] };
    assert!(Sweep::new(two_hinges(1.0), vec![t], Grid::Product(vec![vec![1.0]]), opts).is_err());
    assert!(Workers::new(Some(0)).is_err());
    let sweep = stiffness_sweep(vec![50.0], None, vec![2]);
    assert!(sweep.run(0..5, &mut Carry::default()).is_err());
}
