//! The transfer-function route against closed forms and the eigen route.

mod common;

use common::*;
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::transfer::{from_transfer_function, in_s, partial_fractions, polynomials, structure, Options};
use flexcraft_core::{CoreError, Translation};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn one_mode_by_hand() {
    // 1/s² + k/(s² + ω²): C = u + ω², D = (1 + k) u + ω².
    let (w, k) = (2.0, 0.25);
    let p = polynomials(&[w], &[k], 1.0).unwrap();
    assert_eq!(p.c, vec![4.0, 1.0]);
    assert_eq!(p.d, vec![4.0, 1.25]);
    let (num, den) = in_s(&p);
    assert_eq!(num, vec![1.25, 0.0, 4.0]);
    assert_eq!(den, vec![1.0, 0.0, 4.0, 0.0, 0.0]);
    let pf = from_transfer_function(&num, &den, 1e-9, &Options::default()).unwrap();
    assert!(rel(pf.omega[0], w) < 1e-15 && rel(pf.k[0], k) < 1e-15 && pf.rigid_gain == 1.0);
}

#[test]
fn two_modes_by_hand_and_relations_12() {
    // ω² = 1, 9; k = 0.3, 0.1: D − C = u (0.3 (u + 9) + 0.1 (u + 1)) = 0.4 u² + 2.8 u (eq. 12a),
    // C = u² + 10 u + 9 (eq. 12b: Σω² = 10, Πω² = 9).
    let p = polynomials(&[1.0, 3.0], &[0.3, 0.1], 1.0).unwrap();
    assert_eq!(p.c, vec![9.0, 10.0, 1.0]);
    let dmc: Vec<f64> = p.d.iter().zip(&p.c).map(|(d, c)| d - c).collect();
    assert!(dmc[0] == 0.0 && (dmc[1] - 2.8).abs() < 1e-15 && (dmc[2] - 0.4).abs() < 1e-15);
    let pf = partial_fractions(&p.c, &p.d, &Options::default()).unwrap();
    assert!(rel(pf.k[0], 0.3) < 1e-15 && rel(pf.k[1], 0.1) < 1e-14 && rel(pf.omega[1], 3.0) < 1e-15);
}

#[test]
fn wide_spread_is_well_conditioned_componentwise() {
    let omega = [1e-3, 0.02, 0.7, 5.0, 40.0, 300.0, 2e3];
    let k = [0.8, 0.05, 0.3, 1e-3, 0.02, 1e-4, 0.5];
    let p = polynomials(&omega, &k, 1.0).unwrap();
    let pf = partial_fractions(&p.c, &p.d, &Options::default()).unwrap();
    for i in 0..omega.len() {
        assert!(rel(pf.omega[i], omega[i]) < 1e-13, "ω {i}: {} vs {}", pf.omega[i], omega[i]);
        assert!(rel(pf.k[i], k[i]) < 1e-11, "k {i}: {} vs {}", pf.k[i], k[i]);
        assert!(pf.omega_error[i] < 1e-13 && pf.condition[i] < 10.0);
    }
}

#[test]
fn repeated_pair_merges_with_the_combined_residue() {
    // Two modes at ω² = 1 (k 0.2 and 0.3) and one at 4: W has one pole at u = −1.
    let p = polynomials(&[1.0, 1.0, 2.0], &[0.2, 0.3, 0.1], 1.0).unwrap();
    let pf = partial_fractions(&p.c, &p.d, &Options::default()).unwrap();
    assert_eq!(pf.multiplicity, vec![2, 1]);
    assert!(rel(pf.omega[0], 1.0) < 1e-12, "{}", pf.omega[0]);
    assert!(rel(pf.k[0], 0.5) < 1e-12 && rel(pf.k[1], 0.1) < 1e-12, "{:?}", pf.k);
}

#[test]
fn near_repeated_pair_is_resolved_when_the_data_determine_it() {
    let w2 = 1.0f64 + 1e-4;
    let p = polynomials(&[1.0, w2.sqrt()], &[0.2, 0.3], 1.0).unwrap();
    let pf = partial_fractions(&p.c, &p.d, &Options { rtol: 1e-4, ..Options::default() }).unwrap();
    assert_eq!(pf.multiplicity, vec![1, 1]);
    for (i, want) in [0.2, 0.3].into_iter().enumerate() {
        let err = (pf.k[i] - want).abs();
        assert!(err < 1e-8 && err <= pf.k_error[i], "{:?} ± {:?}", pf.k, pf.k_error);
    }
    assert!(pf.k_error[0] > 1e-12, "the bound must reflect the 1e-4 gap: {:?}", pf.k_error);
    // With coefficients known to only 1e-8 the pair is indistinguishable: merged.
    let coarse = Options { precision: 1e-8, rtol: 1e-2, ..Options::default() };
    let merged = partial_fractions(&p.c, &p.d, &coarse).unwrap();
    assert_eq!(merged.multiplicity, vec![2]);
    assert!(rel(merged.k[0], 0.5) < 1e-6);
}

#[test]
fn a_double_pole_not_shared_by_the_numerator_is_rejected() {
    // C = (u + 1)², D = (u + 1)² + u: W = 1/u + 1/(u + 1)²: a repeated pole.
    let c = [1.0, 2.0, 1.0];
    let d = [1.0, 3.0, 1.0];
    let err = partial_fractions(&c, &d, &Options::default()).unwrap_err();
    assert!(matches!(err, CoreError::InvalidParameter { .. }), "{err}");
    assert!(err.to_string().contains("repeated pole"), "{err}");
}

#[test]
fn close_modes_with_imprecise_coefficients_are_refused() {
    let omega: Vec<f64> = (0..12).map(|i| 1.0 + 0.01 * i as f64).collect();
    let k = vec![0.05; 12];
    let p = polynomials(&omega, &k, 1.0).unwrap();
    let err = partial_fractions(&p.c, &p.d, &Options { precision: 1e-10, ..Options::default() }).unwrap_err();
    assert!(matches!(err, CoreError::IllConditioned { .. }), "{err}");
}

#[test]
fn complex_and_positive_roots_are_rejected() {
    // u² + u + 1 has complex roots; u − 1 a positive one.
    assert!(partial_fractions(&[1.0, 1.0, 1.0], &[1.0, 1.0, 1.0], &Options::default()).is_err());
    let err = partial_fractions(&[-1.0, 1.0], &[-1.0, 2.0], &Options::default()).unwrap_err();
    assert!(err.to_string().contains(">= 0"), "{err}");
}

#[test]
fn round_trip_and_structure_route_agree_with_the_eigen_route() {
    for t in [Translation::Free, Translation::Locked] {
        let desc = mixed(t);
        let sol = ModalSolution::compute(&desc, &ModalOptions::default()).unwrap();
        for axis in 0..3 {
            let am = sol.axis(axis);
            let g = 1.0 + am.mechanism_k.iter().sum::<f64>();
            let k_scale = g + am.k.iter().sum::<f64>();
            // Model → polynomials → model.
            let p = polynomials(&am.omega, &am.k, g).unwrap();
            let pf = partial_fractions(&p.c, &p.d, &Options::default()).unwrap();
            let total: usize = pf.multiplicity.iter().sum();
            assert_eq!(total, am.omega.len());
            // Structure → polynomials → model, no eigenvectors.
            let (ps, j) = structure::structure_polynomials(&desc, axis).unwrap();
            assert!(rel(j, am.inertia) < 1e-12);
            let st = partial_fractions(&ps.c, &ps.d, &Options { rtol: 1e-3, ..Options::default() }).unwrap();
            assert!(rel(st.rigid_gain, g) < 1e-9);
            let mut at = 0;
            for (i, &m) in pf.multiplicity.iter().enumerate() {
                let k_eig: f64 = am.k[at..at + m].iter().sum();
                assert!(rel(pf.omega[i], am.omega[at]) < 1e-10, "axis {axis} mode {i}");
                // k to 1e-9 relative; negligible k (below 1e-2 (g + Σk)) to 1e-11 (g + Σk).
                let dk = (pf.k[i] - k_eig).abs();
                assert!(dk < 1e-9 * k_eig.max(1e-2 * k_scale), "axis {axis} mode {i}: {} vs {k_eig}", pf.k[i]);
                assert!(dk <= pf.k_error[i] + 1e-15, "bound: axis {axis} mode {i}: {dk:e} > {:e}", pf.k_error[i]);
                at += m;
            }
            assert_eq!(st.multiplicity.iter().sum::<usize>(), am.omega.len());
            let mut at = 0;
            for (i, &m) in st.multiplicity.iter().enumerate() {
                let k_eig: f64 = am.k[at..at + m].iter().sum();
                assert!(rel(st.omega[i], am.omega[at]) < 1e-8, "structure axis {axis} mode {i}");
                assert!(
                    (st.k[i] - k_eig).abs() < 1e-6 * k_eig.max(1e-3 * k_scale),
                    "structure axis {axis} mode {i}: {} vs {k_eig}",
                    st.k[i]
                );
                at += m;
            }
        }
    }
}

#[test]
fn coefficient_ratios_beyond_the_float_range_are_an_error_not_inf() {
    // Found by a long fuzz run: C = 1e-300, D = 1e9 made the rigid gain 1e309 = inf inside Ok.
    let err = partial_fractions(&[1e-300], &[1e9], &Options::default()).unwrap_err();
    assert!(err.to_string().contains("overflow double precision"), "{err}");
}
