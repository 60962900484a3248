//! The FE-derived modal appendage against the beam element it is derived from.
//!
//! A beam in its own frame (root at the origin) yields cantilever modes φ
//! (K φ = ω² M_ee φ, φᵀ M_ee φ = 1) and participation factors about the root,
//! Γ_T = m_re,x φ and Γ_R = m_re,θ φ: exactly what an FE tool exports. Placing
//! those at the beam's root with its orientation must give the beam's
//! unconstrained modes when every mode is kept (a change of coordinates), and
//! with m modes the inertia left out, J_b (1 − Σ_{n≤m} 12/(β_nL)⁴) about the
//! root, stays on the hub: 1 + Σk = J/(J0 + residual).

mod common;

use common::{build, clamped_beam_modes, hub};
use flexcraft_core::modal::ModalSolution;
use flexcraft_core::{Description, ElementKind, Translation};
use nalgebra::{DMatrix, Matrix3, Vector3};

const L: f64 = 2.0;
const MU: f64 = 3.0;
const EI: f64 = 5.0;

fn beam(root: Vector3<f64>, axis: Vector3<f64>, normal: Vector3<f64>, tip: f64, elements: usize) -> Vec<f64> {
    let mut p: Vec<f64> = root.iter().chain(axis.iter()).chain(normal.iter()).copied().collect();
    p.extend([L, MU, EI, 2.0 * EI, 0.0, 0.0, tip]);
    p.extend([0.0; 9]);
    p.push(elements as f64);
    p
}

/// The appendage frame: x along the beam, y its bending normal.
const AXIS: [f64; 3] = [1.0, 0.0, 0.0];
const NORMAL: [f64; 3] = [0.0, 1.0, 0.0];

/// The "FE export" of the beam in its own frame: (frequencies in Hz, Γ 6 × n,
/// mass, CoM, inertia about the CoM).
fn fe_export(tip: f64, elements: usize) -> (Vec<f64>, DMatrix<f64>, f64, Vector3<f64>, Matrix3<f64>) {
    let p = beam(Vector3::zeros(), Vector3::from(AXIS), Vector3::from(NORMAL), tip, elements);
    let (blocks, lam, phi) = clamped_beam_modes(&p);
    let coupling = &blocks.m_re * &phi;
    let mut gamma = DMatrix::zeros(6, lam.len());
    gamma.rows_mut(0, 3).copy_from(&coupling.rows(3, 3));
    gamma.rows_mut(3, 3).copy_from(&coupling.rows(0, 3));
    let freqs = lam.iter().map(|l| l.sqrt() / std::f64::consts::TAU).collect();
    let mass = MU * L + tip;
    let com = Vector3::new((MU * L * L / 2.0 + tip * L) / mass, 0.0, 0.0);
    // Rod about its own midpoint, shifted to the CoM with the tip mass.
    let rod = MU * L.powi(3) / 12.0 + MU * L * (L / 2.0 - com.x).powi(2) + tip * (L - com.x).powi(2);
    (freqs, gamma, mass, com, Matrix3::from_diagonal(&Vector3::new(0.0, rod, rod)))
}

/// Parameters of a modal appendage keeping the first `m` exported modes.
fn appendage(attach: Vector3<f64>, c: &Matrix3<f64>, tip: f64, elements: usize, m: usize) -> Vec<f64> {
    let (freqs, gamma, mass, com, inertia) = fe_export(tip, elements);
    let mut p: Vec<f64> = attach.iter().copied().collect();
    p.extend(c.transpose().iter()); // row-major
    p.push(mass);
    p.extend(com.iter());
    p.extend(inertia.transpose().iter());
    p.extend(&freqs[..m]);
    for r in 0..6 {
        p.extend((0..m).map(|i| gamma[(r, i)]));
    }
    p
}

/// A lopsided hub with cross products of inertia.
fn the_hub() -> (ElementKind, Vec<f64>) {
    common::hub_full(40.0, [[30.0, 1.0, -2.0], [1.0, 25.0, 0.5], [-2.0, 0.5, 20.0]])
}

/// An attachment point and orientation (rows: appendage axes in the body frame).
fn placement() -> (Vector3<f64>, Matrix3<f64>) {
    let (s, c) = (0.6_f64.sin(), 0.6_f64.cos());
    let rz = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let (s2, c2) = (0.3_f64.sin(), 0.3_f64.cos());
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, c2, s2, 0.0, -s2, c2);
    (Vector3::new(0.4, 0.3, -0.2), rx * rz)
}

fn reference(t: Translation, tip: f64, elements: usize) -> Description {
    let (attach, c) = placement();
    // Body-frame directions of the appendage's x and y axes: the rows of C.
    let axis = c.row(0).transpose();
    let normal = c.row(1).transpose();
    build(t, vec![the_hub(), (ElementKind::Beam, beam(attach, axis, normal, tip, elements))])
}

fn hybrid(t: Translation, tip: f64, elements: usize, m: usize) -> Description {
    let (attach, c) = placement();
    build(t, vec![the_hub(), (ElementKind::ModalAppendage, appendage(attach, &c, tip, elements, m))])
}

#[test]
fn all_modes_reproduce_the_beam_element_on_every_axis() {
    for t in [Translation::Free, Translation::Locked] {
        let (elements, tip) = (8, 0.8);
        let n = 4 * elements; // two bending planes
        let a = ModalSolution::compute(&reference(t, tip, elements), &Default::default()).unwrap();
        let b = ModalSolution::compute(&hybrid(t, tip, elements, n), &Default::default()).unwrap();
        assert_eq!(a.omega.len(), b.omega.len());
        for (wa, wb) in a.omega.iter().zip(&b.omega) {
            assert!((wa / wb - 1.0).abs() < 1e-9, "{t:?}: {wa} vs {wb}");
        }
        assert!((a.inertia - b.inertia).amax() < 1e-10);
        for axis in 0..3 {
            let (ka, kb) = (a.axis(axis).k, b.axis(axis).k);
            let (sa, sb): (f64, f64) = (ka.iter().sum(), kb.iter().sum());
            assert!((sa - sb).abs() < 1e-9 * sa.max(1e-12), "{t:?} axis {axis}: Σk {sa} vs {sb}");
            for (x, y) in ka.iter().zip(&kb) {
                assert!((x - y).abs() < 1e-8 * sa.max(1e-12), "{t:?} axis {axis}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn truncation_leaves_the_residual_inertia_on_the_hub() {
    // One plane matters for rotation about b = a × n through the root. With
    // the root at the hub's centre and the hub pinned, a mode set truncated at
    // m leaves J_b ε_m, ε_m = 1 − Σ_{n≤m} 12/(β_nL)⁴, with the hub:
    // 1 + Σk = J/(J0 + J_b ε_m).
    let beta = [1.875_104_07_f64, 4.694_091_13, 7.854_757_44, 10.995_540_73];
    let elements = 40;
    let (freqs, gamma, mass, com, inertia) = fe_export(0.0, elements);
    let j0 = 5.0;
    let j_b = MU * L.powi(3) / 3.0;
    let j = j0 + j_b;
    let mut previous_w1 = f64::INFINITY;
    let mut previous_sum = 0.0;
    let mut eps = 1.0;
    for m in 1..=4 {
        let mut p = vec![0.0; 3];
        p.extend(Matrix3::<f64>::identity().iter());
        p.push(mass);
        p.extend(com.iter());
        p.extend(inertia.iter());
        // Keep the first m modes of the bending plane along y (rotation about z).
        let plane: Vec<usize> = (0..freqs.len()).filter(|&i| gamma[(5, i)].abs() > 1e-9).take(m).collect();
        p.extend(plane.iter().map(|&i| freqs[i]));
        for r in 0..6 {
            p.extend(plane.iter().map(|&i| gamma[(r, i)]));
        }
        let desc = build(Translation::Locked, vec![hub(10.0, [j0, j0, j0]), (ElementKind::ModalAppendage, p)]);
        let z = ModalSolution::compute(&desc, &Default::default()).unwrap().axis(2);
        assert!((z.inertia - j).abs() < 1e-9 * j);
        eps -= 12.0 / beta[m - 1].powi(4);
        let predicted = j / (j0 + j_b * eps) - 1.0;
        let sum: f64 = z.k.iter().sum();
        assert!((sum - predicted).abs() < 1e-6 * predicted, "m = {m}: Σk {sum} vs {predicted}");
        // Rayleigh–Ritz: fewer modes, a stiffer craft; more modes, more Σk.
        let w1 = z.omega.iter().zip(&z.k).find(|(_, k)| **k > 1e-12).map(|(w, _)| *w).unwrap();
        assert!(w1 <= previous_w1 && sum > previous_sum, "m = {m}");
        previous_w1 = w1;
        previous_sum = sum;
    }
}

#[test]
fn malformed_modal_appendages_are_errors_not_panics() {
    let (attach, c) = placement();
    let mut p = appendage(attach, &c, 0.0, 4, 3);
    p.pop();
    let kinds = vec![ElementKind::Hub, ElementKind::ModalAppendage];
    let err = Description::from_parts(Translation::Free, kinds, &[&hub(1.0, [1.0; 3]).1, &p]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid spacecraft description: modal_appendage[0] needs 25 + 7 m (m >= 1 modes) parameters, got 45"
    );
}
