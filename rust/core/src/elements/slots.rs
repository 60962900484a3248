//! How each element kind's blocks depend on its parameter slots, and the
//! builder's checks of a slot proved over a box of swept values once instead
//! of at every point: what a sweep needs to update a swept element from
//! precomputed terms instead of rebuilding it (`portrait/dense_update.rs`).

use super::params::INERTIA_RTOL;
use crate::description::ElementKind;
use nalgebra::{Matrix3, SymmetricEigen};

/// A set of an element's blocks (m_rr, m_re, m_ee, k_ee).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Blocks(u8);

impl Blocks {
    pub const M_RR: Blocks = Blocks(1);
    pub const M_RE: Blocks = Blocks(2);
    pub const M_EE: Blocks = Blocks(4);
    pub const K_EE: Blocks = Blocks(8);
    /// The three mass blocks.
    pub const MASS: Blocks = Blocks(7);
    /// The rigid couplings m_rr and m_re.
    pub const RIGID: Blocks = Blocks(3);

    pub fn union(self, other: Blocks) -> Blocks {
        Blocks(self.0 | other.0)
    }

    /// Whether any block of `other` is in the set.
    pub fn meets(self, other: Blocks) -> bool {
        self.0 & other.0 != 0
    }
}

/// The range check a slot's value passes in the element's builder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// `> 0`.
    Positive,
    /// `>= 0`.
    NonNegative,
    /// Entry of the 3 × 3 inertia tensor starting at slot `first`
    /// ([`super::params::check_inertia`]).
    Inertia { first: usize, definite: bool },
}

/// How an element's blocks depend on one of its slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dependence {
    /// The blocks `touches` are affine in the value, jointly with the kind's
    /// other `Linear` slots (no block has a product of two of them), and
    /// the others do not depend on it. A stiffness slot (touching k_ee) adds
    /// a positive semidefinite term: its diagonal is ≥ 0.
    Linear { touches: Blocks, check: Check },
    /// A drive angle in degrees: m_rr and m_re are a quadratic polynomial in
    /// its cosine and sine ([`super::solar_panel::SolarPanel::drive_terms`]),
    /// m_ee and k_ee do not depend on it; no check.
    Turn,
}

/// The dependence of an element of `kind` on its slot `slot`, where the
/// element's code declares one (other slots: positions, directions, lengths,
/// beams and modal appendages, rebuilt per point).
pub fn dependence(kind: ElementKind, slot: usize) -> Option<Dependence> {
    use Dependence::{Linear, Turn};
    let stiffness = Linear { touches: Blocks::K_EE, check: Check::NonNegative };
    let mass = |touches| Linear { touches, check: Check::Positive };
    let inertia = |touches, first, definite| Linear { touches, check: Check::Inertia { first, definite } };
    match (kind, slot) {
        (ElementKind::Hub, 0) => Some(mass(Blocks::M_RR)),
        (ElementKind::Hub, 1..=9) => Some(inertia(Blocks::M_RR, 1, true)),
        (ElementKind::SolarPanel, 9) => Some(Turn),
        (ElementKind::SolarPanel, 10..=13) => Some(mass(Blocks::MASS)),
        // bending[2], bending[3] and torsion (bending[0] and [1] enter the
        // root's stiffness nonlinearly).
        (ElementKind::SolarPanel, 20..=22) => Some(stiffness),
        (ElementKind::Platform, 7 | 8) => Some(stiffness),
        (ElementKind::Platform, 9) => Some(mass(Blocks::MASS)),
        (ElementKind::Platform, 10..=18) => Some(inertia(Blocks::MASS, 10, false)),
        (ElementKind::HingedPanel, 9) => Some(mass(Blocks::MASS)),
        (ElementKind::HingedPanel, 10..=18) => Some(inertia(Blocks::MASS, 10, false)),
        (ElementKind::HingedPanel, 19) => Some(stiffness),
        _ => None,
    }
}

/// Whether the builder's checks of the swept `slots` of an element of `kind`
/// pass at every point of a box of swept values, given the element's
/// parameters at each of the box's `corners` (its other slots as at a base
/// whose checks passed). Each check is a convex condition on values affine
/// in the swept ones, so holding at the corners (by a margin above the
/// rounding of the eigenvalues) it holds inside: a bound (`> 0`, `>= 0`) on
/// an interval; for an inertia tensor, exact symmetry (affine entries equal
/// at the corners are equal inside) and λ_min − tol·max|I| > 0 (definite) or
/// λ_min ≥ 0 and λ₁ + λ₂ − λ₃ = tr − 2λ_max ≥ 0, concave in the tensor. False
/// when a check cannot be proved; the builder then checks every point.
pub fn proved(kind: ElementKind, slots: &[usize], corners: &[Vec<f64>]) -> bool {
    slots.iter().all(|&s| match dependence(kind, s) {
        Some(Dependence::Turn) => true,
        Some(Dependence::Linear { check: Check::Positive, .. }) => corners.iter().all(|p| p[s] > 0.0),
        Some(Dependence::Linear { check: Check::NonNegative, .. }) => corners.iter().all(|p| p[s] >= 0.0),
        Some(Dependence::Linear { check: Check::Inertia { first, definite }, .. }) => {
            corners.iter().all(|p| physical_with_margin(&Matrix3::from_row_slice(&p[first..first + 9]), definite))
        }
        None => false,
    })
}

/// [`super::params::check_inertia`]'s conditions with a margin of rounding,
/// and exact symmetry.
fn physical_with_margin(m: &Matrix3<f64>, definite: bool) -> bool {
    if (0..3).any(|i| (0..i).any(|j| m[(i, j)] != m[(j, i)])) {
        return false;
    }
    let scale = m.amax();
    let margin = 16.0 * f64::EPSILON * scale;
    let mut p: Vec<f64> = SymmetricEigen::new(*m).eigenvalues.iter().copied().collect();
    p.sort_by(f64::total_cmp);
    let lowest = if definite { p[0] - INERTIA_RTOL * scale > margin } else { p[0] >= margin };
    lowest && p[0] + p[1] - p[2] >= margin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_checks_hold_inside_the_corners_only_with_a_margin() {
        let diag = |a: f64, b: f64, c: f64| {
            let mut p = vec![0.0; 9];
            (p[0], p[4], p[8]) = (a, b, c);
            p
        };
        let hub = |i: Vec<f64>| [vec![1.0], i].concat();
        // Ends of I_zz in 720..1080 with I_xx = I_yy = 800: the triangle holds at both.
        let ok = [hub(diag(800.0, 800.0, 720.0)), hub(diag(800.0, 800.0, 1080.0))];
        assert!(proved(ElementKind::Hub, &[9], &ok));
        // Up to 1600 exactly: the triangle is an equality, unproved (the builder checks).
        let edge = [hub(diag(800.0, 800.0, 720.0)), hub(diag(800.0, 800.0, 1600.0))];
        assert!(!proved(ElementKind::Hub, &[9], &edge));
        // A zero mass at an end fails; a position has no declared dependence.
        assert!(!proved(
            ElementKind::Hub,
            &[0],
            &[hub(diag(1.0, 1.0, 1.0)), [vec![0.0], diag(1.0, 1.0, 1.0)].concat()]
        ));
        assert!(!proved(ElementKind::HingedPanel, &[0], &[vec![0.0; 20]]));
    }
}
