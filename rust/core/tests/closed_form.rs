//! Closed-form and invariant checks of the modal physical model.
mod common;

use approx::assert_relative_eq;
use common::*;
use flexcraft_core::assembly::condensed_model;
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::{CoreError, Translation};

fn solve(d: &flexcraft_core::Description) -> ModalSolution {
    ModalSolution::compute(d, &ModalOptions::default()).expect("modal solution")
}

#[test]
fn hinged_point_mass_matches_closed_form() {
    let (desc, omega2, k, j) = hinged_point_mass();
    let z = solve(&desc).axis(2);
    assert_relative_eq!(z.omega[0].powi(2), omega2, max_relative = 1e-12);
    assert_relative_eq!(z.k[0], k, max_relative = 1e-12);
    assert_relative_eq!(z.inertia, j, max_relative = 1e-14);
    // The hinge about z cannot be excited about x.
    assert!(solve(&desc).axis(0).k[0].abs() < 1e-15);
}

#[test]
fn rigid_hinged_panel_with_own_inertia_matches_one_coordinate_formula() {
    // M = [[J, δ], [δ, μ]], K = diag(0, c): ω² = cJ/(Jμ − δ²), k = δ²/(Jμ − δ²).
    let (j0, m, a, d, i_zz, c) = (40.0, 3.0, 1.2, 0.8, 0.9, 70.0);
    let desc = build(
        Translation::Locked,
        vec![
            hub(500.0, [50.0, 45.0, j0]),
            hinged([a, 0.0, 0.0], [0.0, 0.0, 1.0], [d, 0.0, 0.0], m, diag(0.2, 0.7, i_zz), c),
        ],
    );
    let r = a + d;
    let (jj, mu, delta) = (j0 + m * r * r + i_zz, m * d * d + i_zz, m * r * d + i_zz);
    let z = solve(&desc).axis(2);
    let det = jj * mu - delta * delta;
    assert_relative_eq!(z.omega[0].powi(2), c * jj / det, max_relative = 1e-12);
    assert_relative_eq!(z.k[0], delta * delta / det, max_relative = 1e-12);
}

/// 1 + Σ k_i + Σ k_mech = J_α [M_c⁻¹]_αα: the inertia moving with the hub at
/// infinite frequency (docs/theory.rst section 5).
fn check_identity(desc: &flexcraft_core::Description) {
    let sol = solve(desc);
    let mc = condensed_model(desc).unwrap().mass;
    let mc_inv = mc.cholesky().unwrap().inverse();
    for ax in 0..3 {
        let m = sol.axis(ax);
        let total = 1.0 + m.k.iter().sum::<f64>() + m.mechanism_k.iter().sum::<f64>();
        assert_relative_eq!(total, m.inertia * mc_inv[(ax, ax)], max_relative = 1e-10);
    }
}

#[test]
fn excitability_identity_holds_for_every_element_kind() {
    check_identity(&mixed(Translation::Free));
    check_identity(&mixed(Translation::Locked));
}

#[test]
fn point_masses_at_hub_centre_satisfy_the_papers_sum() {
    // Panel rooted at the hub centre along y, deflecting along x: about z every
    // mass can stay put while the hub turns, so J_hf = J0 and Σk = (J − J0)/J0.
    let j0 = 300.0;
    let desc = build(
        Translation::Locked,
        vec![
            hub(900.0, [350.0, 320.0, j0]),
            panel(
                [0.0; 3],
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
                0.0,
                [20.0, 20.0, 10.0, 10.0],
                [2.5, 2.5, 1.0, -1.0],
                [2000.0, 2000.0, 500.0, 500.0],
                300.0,
            ),
        ],
    );
    let z = solve(&desc).axis(2);
    assert_relative_eq!(z.k.iter().sum::<f64>(), (z.inertia - j0) / j0, max_relative = 1e-11);
    assert_eq!(z.k.len(), 4, "five panel coordinates minus one massless combination");
}

#[test]
fn identical_appendages_give_uncontrollable_clusters() {
    // Three identical hinged panels at 120° about z, hinges about z, hub pinned.
    let mut parts = vec![hub(900.0, [350.0, 320.0, 300.0])];
    for i in 0..3 {
        let t = 2.0 * std::f64::consts::PI * i as f64 / 3.0;
        let (c, s) = (t.cos(), t.sin());
        parts.push(hinged([c, s, 0.0], [0.0, 0.0, 1.0], [1.5 * c, 1.5 * s, 0.0], 30.0, diag(3.0, 3.0, 5.0), 200.0));
    }
    let desc = build(Translation::Locked, parts);
    let sol = solve(&desc);
    assert_eq!(sol.clusters.len(), 1);
    let cl = sol.clusters[0].clone();
    assert_eq!(cl.len(), 2);
    for ax in 0..3 {
        let m = sol.axis(ax);
        for i in cl.clone() {
            assert!(m.k[i].abs() < 1e-12, "axis {ax} mode {i}: k = {}", m.k[i]);
        }
    }
    // The cluster sits at the hub-fixed (cantilever) frequency of one panel.
    let mu = 30.0 * 1.5 * 1.5 + 5.0;
    assert_relative_eq!(sol.omega[cl.start], (200.0f64 / mu).sqrt(), max_relative = 1e-10);
    let z = sol.axis(2);
    assert!(z.k.iter().filter(|k| **k > 1e-6).count() == 1);
}

#[test]
fn element_order_does_not_matter() {
    let a = mixed(Translation::Free);
    let kinds = a.kinds().to_vec();
    let parts: Vec<Vec<f64>> = (0..kinds.len()).map(|j| a.element_params(j).to_vec()).collect();
    let order = [0usize, 4, 2, 3, 1];
    let desc = build(Translation::Free, order.iter().map(|&j| (kinds[j], parts[j].clone())).collect());
    let (s1, s2) = (solve(&a), solve(&desc));
    for ax in 0..3 {
        let (m1, m2) = (s1.axis(ax), s2.axis(ax));
        for i in 0..m1.omega.len() {
            assert_relative_eq!(m1.omega[i], m2.omega[i], max_relative = 1e-11);
            assert_relative_eq!(m1.k[i], m2.k[i], max_relative = 1e-8, epsilon = 1e-13);
        }
    }
}

#[test]
fn free_and_locked_differ_for_a_one_sided_appendage_only() {
    let one_sided = |t| {
        build(
            t,
            vec![
                hub(500.0, [300.0, 300.0, 250.0]),
                hinged([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.5, 0.0, 0.0], 60.0, diag(3.0, 3.0, 5.0), 200.0),
            ],
        )
    };
    let (f, l) = (solve(&one_sided(Translation::Free)).axis(2), solve(&one_sided(Translation::Locked)).axis(2));
    assert!((f.omega[0] / l.omega[0] - 1.0).abs() > 1e-3);
    assert!((f.k[0] / l.k[0] - 1.0).abs() > 1e-2);

    // Mirrored pair: the attitude transfer function is the same either way.
    let pair = |t| {
        build(
            t,
            vec![
                hub(500.0, [300.0, 300.0, 250.0]),
                hinged([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.5, 0.0, 0.0], 60.0, diag(3.0, 3.0, 5.0), 200.0),
                hinged([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [-1.5, 0.0, 0.0], 60.0, diag(3.0, 3.0, 5.0), 200.0),
            ],
        )
    };
    let (f, l) = (solve(&pair(Translation::Free)).axis(2), solve(&pair(Translation::Locked)).axis(2));
    assert_relative_eq!(f.inertia, l.inertia, max_relative = 1e-13);
    for s2 in [0.01, 0.5, 3.0, 40.0] {
        let w =
            |m: &flexcraft_core::modal::AxisModel| m.k.iter().zip(&m.omega).map(|(k, w)| k / (s2 + w * w)).sum::<f64>();
        assert_relative_eq!(w(&f), w(&l), max_relative = 1e-11);
    }
}

#[test]
fn rotating_the_craft_rotates_the_model() {
    // A quarter turn about z maps the x axis onto y.
    let rot = |v: [f64; 3]| [-v[1], v[0], v[2]];
    let base = |r: &dyn Fn([f64; 3]) -> [f64; 3], j: [f64; 3], ip: [f64; 3]| {
        build(
            Translation::Free,
            vec![
                hub(800.0, j),
                panel(
                    r([0.1, 1.0, 0.0]),
                    r([0.0, 1.0, 0.0]),
                    r([1.0, 0.0, 0.0]),
                    30.0,
                    [20.0, 18.0, 9.0, 8.0],
                    [2.5, 2.4, 1.0, -0.9],
                    [2000.0, 1800.0, 500.0, 450.0],
                    300.0,
                ),
                hinged(
                    r([1.0, 0.0, -0.3]),
                    r([0.0, 1.0, 0.0]),
                    r([1.5, 0.0, 0.1]),
                    30.0,
                    diag(ip[0], ip[1], ip[2]),
                    300.0,
                ),
            ],
        )
    };
    let a = solve(&base(&|v| v, [600.0, 500.0, 450.0], [3.0, 7.0, 9.0]));
    let b = solve(&base(&rot, [500.0, 600.0, 450.0], [7.0, 3.0, 9.0]));
    let (ax, by) = (a.axis(0), b.axis(1));
    for i in 0..ax.omega.len() {
        assert_relative_eq!(ax.omega[i], by.omega[i], max_relative = 1e-11);
        assert_relative_eq!(ax.k[i], by.k[i], max_relative = 1e-8, epsilon = 1e-13);
    }
    assert_relative_eq!(ax.inertia, by.inertia, max_relative = 1e-12);
}

#[test]
fn zero_stiffness_hinge_is_a_reported_mechanism() {
    let desc = build(
        Translation::Locked,
        vec![
            hub(500.0, [300.0, 300.0, 250.0]),
            hinged([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.5, 0.0, 0.0], 60.0, diag(3.0, 3.0, 5.0), 0.0),
            hinged([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 20.0, diag(1.0, 1.0, 1.0), 80.0),
        ],
    );
    let sol = solve(&desc);
    assert_eq!(sol.mechanisms.ncols(), 1);
    assert_eq!(sol.omega.len(), 1);
    let z = sol.axis(2);
    // A free hinge about z: the hub alone (plus the panel's own spin) answers at
    // once, so the rigid gain about z exceeds 1 by the mechanism's k.
    assert!(z.mechanism_k[0] > 0.1);
    check_identity(&desc);
}

#[test]
fn massless_mechanism_is_an_error_naming_the_element() {
    let desc = build(
        Translation::Free,
        vec![
            hub(500.0, [300.0, 300.0, 250.0]),
            platform([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 1.0, 100.0, 0.0, 10.0, diag(0.0, 0.0, 0.0), [0.0; 3]),
        ],
    );
    match ModalSolution::compute(&desc, &ModalOptions::default()) {
        Err(CoreError::Degenerate { path, .. }) => assert_eq!(path, "platform[0]"),
        other => panic!("expected a Degenerate error, got {other:?}"),
    }
}

#[test]
fn invalid_parameters_are_errors_with_paths() {
    let desc = build(
        Translation::Free,
        vec![
            hub(500.0, [300.0, 300.0, 250.0]),
            panel(
                [0.0; 3],
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
                0.0,
                [20.0, 20.0, -3.0, 10.0],
                [2.5, 2.5, 1.0, -1.0],
                [2000.0, 2000.0, 500.0, 500.0],
                300.0,
            ),
        ],
    );
    let err = ModalSolution::compute(&desc, &ModalOptions::default()).unwrap_err();
    assert_eq!(err.to_string(), "solar_panel[0].masses[2]: must be > 0, got -3");
    let desc = build(Translation::Free, vec![hub(500.0, [100.0, 100.0, 250.0])]);
    let err = ModalSolution::compute(&desc, &ModalOptions::default()).unwrap_err();
    assert!(err.to_string().contains("triangle inequality"), "{err}");
}
