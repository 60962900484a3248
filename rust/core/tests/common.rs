//! Builders for test spacecraft (parameter layouts of `ElementKind::layout`).
#![allow(dead_code)]

use flexcraft_core::elements::{element_blocks, ElementBlocks};
use flexcraft_core::linalg::{cholesky, sym_eigen};
use flexcraft_core::portrait::{Carry, Chunk, Sweep, Target, Workers};
use flexcraft_core::{Description, ElementKind, Translation};
use nalgebra::DMatrix;

pub fn hub(mass: f64, j: [f64; 3]) -> (ElementKind, Vec<f64>) {
    let mut p = vec![mass];
    p.extend([j[0], 0.0, 0.0, 0.0, j[1], 0.0, 0.0, 0.0, j[2]]);
    (ElementKind::Hub, p)
}

pub fn hub_full(mass: f64, j: [[f64; 3]; 3]) -> (ElementKind, Vec<f64>) {
    let mut p = vec![mass];
    p.extend(j.iter().flatten());
    (ElementKind::Hub, p)
}

pub fn hinged(
    hinge: [f64; 3],
    axis: [f64; 3],
    arm: [f64; 3],
    mass: f64,
    inertia: [[f64; 3]; 3],
    c: f64,
) -> (ElementKind, Vec<f64>) {
    let mut p = Vec::new();
    p.extend(hinge);
    p.extend(axis);
    p.extend(arm);
    p.push(mass);
    p.extend(inertia.iter().flatten());
    p.push(c);
    (ElementKind::HingedPanel, p)
}

#[allow(clippy::too_many_arguments)]
pub fn panel(
    root: [f64; 3],
    axis: [f64; 3],
    normal: [f64; 3],
    drive_deg: f64,
    masses: [f64; 4],
    lengths: [f64; 4],
    bending: [f64; 4],
    torsion: f64,
) -> (ElementKind, Vec<f64>) {
    let mut p = Vec::new();
    p.extend(root);
    p.extend(axis);
    p.extend(normal);
    p.push(drive_deg);
    p.extend(masses);
    p.extend(lengths);
    p.extend(bending);
    p.push(torsion);
    (ElementKind::SolarPanel, p)
}

#[allow(clippy::too_many_arguments)]
pub fn platform(
    attach: [f64; 3],
    axis: [f64; 3],
    length: f64,
    ei: f64,
    gj: f64,
    mass: f64,
    inertia: [[f64; 3]; 3],
    offset: [f64; 3],
) -> (ElementKind, Vec<f64>) {
    let mut p = Vec::new();
    p.extend(attach);
    p.extend(axis);
    p.extend([length, ei, gj, mass]);
    p.extend(inertia.iter().flatten());
    p.extend(offset);
    (ElementKind::Platform, p)
}

pub fn diag(a: f64, b: f64, c: f64) -> [[f64; 3]; 3] {
    [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]]
}

pub fn build(t: Translation, parts: Vec<(ElementKind, Vec<f64>)>) -> Description {
    let kinds = parts.iter().map(|p| p.0).collect();
    let slices: Vec<&[f64]> = parts.iter().map(|p| p.1.as_slice()).collect();
    Description::from_parts(t, kinds, &slices).expect("valid test description")
}

/// A lopsided craft using every element kind, with cross products of inertia.
pub fn mixed(t: Translation) -> Description {
    mixed_with_link(t, 5000.0, 3000.0)
}

/// [`mixed`] with its platform link's bending and torsion stiffness.
pub fn mixed_with_link(t: Translation, bending: f64, torsion: f64) -> Description {
    build(
        t,
        vec![
            hub_full(800.0, [[600.0, 12.0, -5.0], [12.0, 500.0, 8.0], [-5.0, 8.0, 450.0]]),
            panel(
                [0.1, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
                30.0,
                [20.0, 18.0, 9.0, 8.0],
                [2.5, 2.4, 1.0, -0.9],
                [2000.0, 1800.0, 500.0, 450.0],
                300.0,
            ),
            panel(
                [0.0, -1.1, 0.2],
                [0.0, -1.0, 0.1],
                [1.0, 0.0, 0.0],
                -15.0,
                [21.0, 17.0, 10.0, 9.0],
                [2.6, 2.3, 0.9, -1.0],
                [2100.0, 1700.0, 480.0, 520.0],
                280.0,
            ),
            platform(
                [0.2, 0.1, 1.0],
                [0.0, 0.2, 1.0],
                1.5,
                bending,
                torsion,
                50.0,
                diag(5.0, 6.0, 8.0),
                [0.1, 0.0, 0.3],
            ),
            hinged([1.0, 0.0, -0.3], [0.0, 1.0, 0.0], [1.5, 0.0, 0.1], 30.0, diag(3.0, 7.0, 9.0), 300.0),
        ],
    )
}

/// A point mass m on a torsion-spring hinge, hub pinned at its CoM: the closed
/// form ω² = (c/md²)(J0 + mR²)/J0, k = mR²/J0 with R = a + d.
/// Returns the description and the expected (ω², k, J_z).
pub fn hinged_point_mass() -> (Description, f64, f64, f64) {
    let (j0, m, a, d, c) = (40.0, 3.0, 1.2, 0.8, 70.0);
    let desc = build(
        Translation::Locked,
        vec![
            hub(500.0, [50.0, 45.0, j0]),
            hinged([a, 0.0, 0.0], [0.0, 0.0, 1.0], [d, 0.0, 0.0], m, diag(0.0, 0.0, 0.0), c),
        ],
    );
    let r = a + d;
    (desc, c / (m * d * d) * (j0 + m * r * r) / j0, m * r * r / j0, j0 + m * r * r)
}

/// Cantilever modes of one beam (parameters `beam`) clamped to a fixed hub: its
/// element blocks, ω² ascending and the modes φ (K φ = ω² M_ee φ, φᵀ M_ee φ = 1),
/// one per column.
pub fn clamped_beam_modes(beam: &[f64]) -> (ElementBlocks, Vec<f64>, DMatrix<f64>) {
    let desc = build(Translation::Locked, vec![hub(1.0, [1.0; 3]), (ElementKind::Beam, beam.to_vec())]);
    let blocks = element_blocks(&desc, 1).unwrap();
    let chol = cholesky(&blocks.m_ee, "m").unwrap();
    let l_inv = chol.l().try_inverse().unwrap();
    let a = &l_inv * &blocks.k_ee * l_inv.transpose();
    let (lam, v) = sym_eigen(&((&a + a.transpose()) * 0.5), "k").unwrap();
    let phi = l_inv.transpose() * v;
    (blocks, lam, phi)
}

/// Slot `slot` of every element of kind `kind`, each scaled by its own base
/// value over the first's (so the swept value is the first element's).
pub fn every(desc: &Description, kind: ElementKind, slot: usize) -> Option<(Target, f64)> {
    let mut at = 0;
    let (mut indices, mut scales, mut first) = (Vec::new(), Vec::new(), None);
    for (j, k) in desc.kinds().iter().enumerate() {
        let p = desc.element_params(j);
        if *k == kind {
            let v0 = *first.get_or_insert(p[slot]);
            indices.push(at + slot);
            scales.push(if v0 == 0.0 { 1.0 } else { p[slot] / v0 });
        }
        at += p.len();
    }
    Some((Target { name: format!("{}[*].{slot}", kind.name()), indices, scales }, first?))
}

/// Every point of `sweep` run in chunks of `chunk` points on `workers`, one
/// carry across them, the chunks concatenated; the first chunk's error.
pub fn run_chunks(sweep: &Sweep, workers: &Workers, chunk: usize) -> flexcraft_core::Result<Chunk> {
    let mut carry = Carry::default();
    let mut all = Chunk::default();
    let mut start = 0;
    while start < sweep.n_points() {
        let end = (start + chunk).min(sweep.n_points());
        let c = workers.install(|| sweep.run(start..end, &mut carry))?;
        all.index.extend(c.index);
        all.omega.extend(c.omega);
        all.k.extend(c.k);
        all.alpha_c.extend(c.alpha_c);
        all.lfs.extend(c.lfs);
        all.dominant.extend(c.dominant);
        all.mac.extend(c.mac);
        start = end;
    }
    Ok(all)
}
