//! Soft modes next to elements 1e12 … 1e100 times stiffer (docs/robustness.md,
//! "Spreads beyond Rayleigh–Ritz"): both routes against the welded closed form.
mod common;

#[path = "../../../benches/flat.rs"]
mod flat;

use common::*;
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::structured::{self, ElementCache, StructuredOptions};
use flexcraft_core::{CoreError, Description, Translation};

const POINT: [[f64; 3]; 3] = [[0.0; 3]; 3];

fn dense(desc: &Description) -> flexcraft_core::Result<ModalSolution> {
    ModalSolution::compute(desc, &ModalOptions::default())
}

fn structured(desc: &Description) -> flexcraft_core::Result<ModalSolution> {
    structured::compute(desc, &StructuredOptions::default(), &mut ElementCache::new())
}

/// Locked hub; point panels hinged about z in the xy plane: a soft one (c = 1)
/// on +x and two of stiffness `s` and 1.7 `s` on +y and −y.
fn planar(s: f64) -> Description {
    build(
        Translation::Locked,
        vec![
            hub(500.0, [50.0, 45.0, 40.0]),
            hinged([1.2, 0.0, 0.0], [0.0, 0.0, 1.0], [0.8, 0.0, 0.0], 3.0, POINT, 1.0),
            hinged([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.5, 0.0], 7.0, POINT, s),
            hinged([0.0, -0.9, 0.0], [0.0, 0.0, 1.0], [0.0, -0.6, 0.0], 4.0, POINT, 1.7 * s),
        ],
    )
}

/// The soft mode with the stiff panels welded on: one coordinate,
/// ω² = c J/(J μ − δ²), k = δ²/(J μ − δ²), J = J0 + Σ m (R + d)².
fn welded() -> (f64, f64) {
    let (m, r, d) = (3.0, 2.0, 0.8);
    let j = 40.0 + m * r * r + 7.0 * 1.5f64.powi(2) + 4.0 * 1.5f64.powi(2);
    let (mu, delta) = (m * d * d, m * d * r);
    let det = j * mu - delta * delta;
    (j / det, delta * delta / det)
}

#[test]
fn a_soft_hinge_next_to_stiff_ones_matches_the_welded_closed_form_on_both_routes() {
    let (omega2, k) = welded();
    for s in [1e12, 1e16, 1e20, 1e40, 1e100, 1e200] {
        // The stiff panels' finite stiffness shifts the soft mode by O(1/s).
        let tol = 1e-13 + 100.0 / s;
        for (name, sol) in [("dense", dense(&planar(s))), ("structured", structured(&planar(s)))] {
            let z = sol.unwrap_or_else(|e| panic!("{name} at {s:e}: {e}")).axis(2);
            assert_eq!(z.omega.len(), 3);
            assert!(z.omega.iter().all(|w| w.is_finite() && *w > 0.0), "{name} at {s:e}: {:?}", z.omega);
            let rel = (z.omega[0].powi(2) - omega2).abs() / omega2;
            assert!(rel < tol, "{name} at {s:e}: ω² {} vs {omega2} ({rel:e})", z.omega[0].powi(2));
            let rel = (z.k[0] - k).abs() / k;
            assert!(rel < tol, "{name} at {s:e}: k {} vs {k} ({rel:e})", z.k[0]);
        }
    }
}

#[test]
fn a_rigid_platform_link_gives_the_limit_of_stiffening_links_on_both_routes() {
    // Bending and torsion both b: the whole link stiffens.
    // Reference: the dense route where Rayleigh–Ritz still resolves everything
    // (link 1e10 and 1e12, ω² spread ~1e12), extrapolated in 1/b to b → ∞.
    let at = |b: f64| dense(&mixed_with_link(Translation::Free, b, b)).unwrap();
    let (s10, s12) = (at(1e10), at(1e12));
    let n_soft = 9; // the panels' modes; the platform's five are ≥ 1e54 rad/s at 2e108
    for b in [1e20, 1e40, 2.1256172587704526e108] {
        for (name, sol) in [
            ("dense", dense(&mixed_with_link(Translation::Free, b, b))),
            ("structured", structured(&mixed_with_link(Translation::Free, b, b))),
        ] {
            let sol = sol.unwrap_or_else(|e| panic!("{name} at {b:e}: {e}"));
            assert_eq!(sol.omega.len(), s12.omega.len());
            for ax in 0..3 {
                let (z, z10, z12) = (sol.axis(ax), s10.axis(ax), s12.axis(ax));
                let k_max = z12.k.iter().fold(0.0f64, |m, k| m.max(*k));
                for i in 0..n_soft {
                    let w = z12.omega[i] + (z12.omega[i] - z10.omega[i]) / 99.0;
                    let k = z12.k[i] + (z12.k[i] - z10.k[i]) / 99.0;
                    let (ew, ek) = ((z.omega[i] - w).abs() / w, (z.k[i] - k).abs() / k_max);
                    assert!(ew < 1e-11 && ek < 1e-11, "{name} b = {b:e} axis {ax} mode {i}: ω {ew:e}, k {ek:e}");
                }
            }
        }
    }
}

#[test]
fn a_mode_resolved_from_neither_end_is_an_error_on_the_dense_route_and_right_on_the_structured() {
    // Stiffnesses 1, 1e50, 1e100: the middle mode is ~1e50 away from both ends.
    let desc = build(
        Translation::Locked,
        vec![
            hub(500.0, [50.0, 45.0, 40.0]),
            hinged([1.2, 0.0, 0.0], [0.0, 0.0, 1.0], [0.8, 0.0, 0.0], 3.0, POINT, 1.0),
            hinged([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.5, 0.0], 7.0, POINT, 1e50),
            hinged([0.0, -0.9, 0.0], [0.0, 0.0, 1.0], [0.0, -0.6, 0.0], 4.0, POINT, 1e100),
        ],
    );
    match dense(&desc) {
        Err(CoreError::IllConditioned { reason, .. }) => assert!(reason.contains("structured"), "{reason}"),
        other => panic!("expected IllConditioned, got {other:?}"),
    }
    // The welded limit of the 1e100 panel, then of the 1e50 one: the soft mode
    // is the closed form above to O(1e-50).
    let (omega2, k) = welded();
    let z = structured(&desc).unwrap().axis(2);
    assert!((z.omega[0].powi(2) - omega2).abs() < 1e-13 * omega2);
    assert!((z.k[0] - k).abs() < 1e-13 * k);
}

#[test]
fn no_bundled_example_reaches_the_flexibility_route() {
    // The route runs only when the refined ω² spread over more than 1e18.
    for name in flat::EXAMPLES {
        let sol = dense(&flat::load(name)).unwrap();
        let (lo, hi) = (sol.omega[0].powi(2), sol.omega.last().unwrap().powi(2));
        assert!(hi / lo < 1e12, "{name}: ω² spread {:e}", hi / lo);
    }
}
