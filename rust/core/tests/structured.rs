//! The structured solver against closed forms and against the dense route.
mod common;

#[path = "../../../benches/flat.rs"]
mod flat;

use approx::assert_relative_eq;
use common::*;
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::structured::{self, ElementCache, Solver, StructuredOptions};
use flexcraft_core::{Description, ElementKind, Translation};
use proptest::prelude::*;

fn structured(desc: &Description) -> ModalSolution {
    structured::compute(desc, &StructuredOptions::default(), &mut ElementCache::new()).expect("structured")
}

fn dense(desc: &Description) -> ModalSolution {
    ModalSolution::compute(desc, &ModalOptions::default()).expect("dense")
}

/// ω to `tol_w` relative; per-axis k, participation and mechanism k to 1e-9
/// (absolute near zero); same clusters, inertia; shapes of separated modes.
fn assert_agree(desc: &Description, tol_w: f64) {
    let (s, d) = (structured(desc), dense(desc));
    assert_eq!(s.omega.len(), d.omega.len(), "mode count");
    for (a, b) in s.omega.iter().zip(&d.omega) {
        assert!((a - b).abs() <= tol_w * b.abs().max(1e-300), "omega {a} vs {b}");
    }
    assert_eq!(s.clusters, d.clusters, "clusters");
    assert_relative_eq!(s.inertia, d.inertia, max_relative = 1e-12);
    for ax in 0..3 {
        let (sa, da) = (s.axis(ax), d.axis(ax));
        for (x, y) in sa.k.iter().zip(&da.k).chain(sa.mechanism_k.iter().zip(&da.mechanism_k)) {
            assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "axis {ax}: k {x} vs {y}");
        }
    }
    let scale = d.participation.amax().max(1e-300);
    for i in 0..d.omega.len() {
        if d.clusters.iter().any(|c| c.contains(&i)) {
            continue;
        }
        let diff = (s.participation.column(i) - d.participation.column(i)).amax();
        assert!(diff <= 1e-9 * scale, "participation of mode {i}: {diff:e}");
        // Shapes of nearly equal frequencies are ill-determined in any solver.
        let w2 = |j: usize| d.omega[j] * d.omega[j];
        let separated = (i == 0 || w2(i) - w2(i - 1) > 1e-6 * w2(i))
            && (i + 1 == d.omega.len() || w2(i + 1) - w2(i) > 1e-6 * w2(i));
        if separated && d.participation.fixed_view::<3, 1>(0, i).norm() > 1e-6 * scale {
            let sd = (s.shapes.column(i) - d.shapes.column(i)).amax();
            assert!(sd <= 1e-7 * d.shapes.column(i).amax(), "shape of mode {i}: {sd:e}");
        }
    }
    // Cluster participation is basis-free: compare the projectors L Lᵀ.
    for c in &d.clusters {
        let ps = s.participation.columns(c.start, c.len());
        let pd = d.participation.columns(c.start, c.len());
        let diff = (ps * ps.transpose() - pd * pd.transpose()).amax();
        assert!(diff <= 1e-9 * scale * scale, "cluster {c:?}: {diff:e}");
    }
}

#[test]
fn an_axis_coupled_by_a_tiny_component_agrees_with_the_dense_route() {
    // A hinge axis off z by 1e-100 couples the panel to hub x/y rotation by
    // about that much: the inverse-iteration solve against the nearly singular
    // T then has entries near 1e200, whose squares overflowed to ∞ and left a
    // zero null vector ("secular slope is not positive definite"; found by the
    // Python property test). Exactly 0 and 1e-60 always worked.
    for tiny in [0.0, 1e-60, 1e-100, 2.2724612753161116e-108, 1e-150] {
        let desc = build(
            Translation::Locked,
            vec![
                hub(50.0, [50.0, 50.0, 50.0]),
                hinged([1.75, 0.0, 0.0], [0.0, tiny, 1.0], [0.0, 0.0, 1.75], 0.5, diag(3.0, 7.0, 9.0), 1.0),
            ],
        );
        assert_agree(&desc, 1e-10);
    }
}

#[test]
fn hinged_point_mass_matches_closed_form() {
    let (desc, omega2, k, _) = hinged_point_mass();
    let z = structured(&desc).axis(2);
    assert_relative_eq!(z.omega[0].powi(2), omega2, max_relative = 1e-13);
    assert_relative_eq!(z.k[0], k, max_relative = 1e-13);
}

#[test]
fn every_element_kind_agrees_with_the_dense_route() {
    assert_agree(&mixed(Translation::Free), 1e-10);
    assert_agree(&mixed(Translation::Locked), 1e-10);
}

#[test]
fn bundled_examples_agree_with_the_dense_route() {
    for name in flat::EXAMPLES {
        assert_agree(&flat::load(name), 1e-10);
    }
}

fn ring_of_panels(n: usize, t: Translation) -> Description {
    let mut parts = vec![hub(900.0, [500.0, 500.0, 700.0])];
    for i in 0..n {
        let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        let (c, s) = (a.cos(), a.sin());
        parts.push(panel(
            [c, s, 0.0],
            [c, s, 0.0],
            [0.0, 0.0, 1.0],
            20.0,
            [20.0, 18.0, 9.0, 8.0],
            [2.5, 2.4, 1.0, -0.9],
            [2000.0, 1800.0, 500.0, 450.0],
            300.0,
        ));
    }
    build(t, parts)
}

#[test]
fn identical_appendages_deflate_into_zero_k_families() {
    for t in [Translation::Free, Translation::Locked] {
        let n = 12;
        let desc = ring_of_panels(n, t);
        assert_agree(&desc, 1e-10);
        // Four constrained modes per panel; at most d of each family couple.
        let s = structured(&desc);
        let zero_k = (0..s.omega.len()).filter(|&i| s.participation.column(i).amax() < 1e-12).count();
        assert!(zero_k >= 4 * (n - t.n_rigid()), "only {zero_k} decoupled modes");
    }
}

#[test]
fn zero_stiffness_hinge_is_an_extended_rigid_coordinate() {
    for t in [Translation::Free, Translation::Locked] {
        let desc = build(
            t,
            vec![
                hub(400.0, [50.0, 45.0, 40.0]),
                hinged([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.5, 0.0, 0.0], 60.0, diag(3.0, 3.0, 5.0), 0.0),
                hinged([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 20.0, diag(1.0, 1.0, 1.0), 80.0),
                panel(
                    [0.1, -1.0, 0.0],
                    [0.0, -1.0, 0.0],
                    [1.0, 0.0, 0.0],
                    10.0,
                    [20.0, 18.0, 9.0, 8.0],
                    [2.5, 2.4, 1.0, -0.9],
                    [2000.0, 1800.0, 500.0, 450.0],
                    0.0,
                ),
            ],
        );
        let s = structured(&desc);
        assert_eq!(s.mechanisms.ncols(), 2);
        assert_agree(&desc, 1e-10);
    }
}

#[test]
fn cache_solves_each_element_once_and_changes_nothing() {
    let desc = flat::load("station");
    let mut cache = ElementCache::new();
    let opts = StructuredOptions::default();
    let a = structured::compute(&desc, &opts, &mut cache).unwrap();
    let n_el = desc.kinds().len();
    assert_eq!(cache.stats(), (0, n_el));
    let b = structured::compute(&desc, &opts, &mut cache).unwrap();
    assert_eq!(a, b);
    assert_eq!(cache.stats(), (n_el, n_el));
    // Change the hub only: no element is solved again.
    let mut swept = desc.clone();
    swept.set(0, swept.params()[0] * 1.1 + 1.0).unwrap();
    let c = structured::compute(&swept, &opts, &mut cache).unwrap();
    assert_eq!(cache.stats().1, n_el + 1);
    assert_eq!(c, structured::compute(&swept, &opts, &mut ElementCache::new()).unwrap());
}

#[test]
fn shapes_can_be_skipped_and_solver_choice_resolves_by_size() {
    let desc = mixed(Translation::Free);
    let opts = StructuredOptions { shapes: false, ..Default::default() };
    let s = structured::compute(&desc, &opts, &mut ElementCache::new()).unwrap();
    assert_eq!(s.shapes.nrows(), 0);
    assert_eq!(s.omega, structured(&desc).omega);
    assert_eq!(Solver::Auto.resolve(&desc), Solver::Dense);
    assert_eq!(Solver::Auto.resolve(&ring_of_panels(48, Translation::Free)), Solver::Structured);
    assert_eq!(Solver::Structured.resolve(&desc), Solver::Structured);
    assert!(Solver::parse("fast").is_err());
}

#[test]
fn indefinite_hub_free_mass_is_an_error_not_a_panic() {
    // A hub with no mass of its own is still fine; a non-physical hub is rejected.
    let desc = build(Translation::Free, vec![hub(-1.0, [50.0, 45.0, 40.0])]);
    assert!(structured::compute(&desc, &Default::default(), &mut ElementCache::new()).is_err());
}

fn arb_vec(r: f64) -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-r..r)
}

fn arb_element() -> impl Strategy<Value = (ElementKind, Vec<f64>)> {
    prop_oneof![
        (arb_vec(2.0), arb_vec(1.0), 1.0..50.0f64, 0.1..5.0f64, 10.0..500.0f64).prop_map(|(h, arm, m, i, c)| {
            let axis = if arm[0].abs() > 0.1 { [0.0, 0.0, 1.0] } else { [1.0, 0.0, 0.0] };
            hinged(h, axis, [arm[0] + 0.5, arm[1], arm[2]], m, diag(i, 1.2 * i, 1.5 * i), c)
        }),
        (arb_vec(1.5), -90.0..90.0f64, 5.0..30.0f64, 300.0..3000.0f64).prop_map(|(root, drive, m, b)| {
            panel(
                root,
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
                drive,
                [m, 0.9 * m, 0.5 * m, 0.4 * m],
                [2.5, 2.0, 1.0, -0.8],
                [b, 0.9 * b, 0.3 * b, 0.25 * b],
                0.2 * b,
            )
        }),
        (arb_vec(1.0), 0.5..2.0f64, 1000.0..9000.0f64, 10.0..80.0f64).prop_map(|(at, l, ei, m)| {
            platform(at, [0.1, 0.2, 1.0], l, ei, 0.6 * ei, m, diag(3.0, 4.0, 6.0), [0.1, 0.0, 0.2])
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn random_spacecraft_agree_with_the_dense_route(
        els in prop::collection::vec(arb_element(), 1..7),
        m0 in 100.0..2000.0f64,
        j in prop::array::uniform3(50.0..900.0f64),
        free in any::<bool>(),
    ) {
        let mut parts = vec![hub(m0, [j[0] + j[1], j[1] + j[2], j[0] + j[2]])];
        parts.extend(els);
        let t = if free { Translation::Free } else { Translation::Locked };
        assert_agree(&build(t, parts), 1e-10);
    }
}
