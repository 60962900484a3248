//! The paper's type-1 appendage (Fig. 2): a solar panel lumped into four point
//! masses with bending links and a torsion spring at the root.
//!
//! Coordinates (q1, q2, q3, q4, γ̃). With n the panel normal at drive angle γ̄ and
//! w = a × n, m1 sits at root + r1 a, m2 at the tip root + (r1 + r2) a, m3 and m4
//! at tip + r3 w and tip + r4 w; all deflections are along n:
//! δ = [r1 q1, l q1 + r2 q2, l q1 + r2 q2 + r3 (q3 + γ̃), l q1 + r2 q2 + r4 (q4 + γ̃)],
//! l = r1 + r2. Four masses on five coordinates leave one massless combination,
//! (0, 0, −1, −1, 1), which the static condensation removes.

use super::params::Reader;
use super::{Body, ElementBlocks};
use crate::error::Result;
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// Lumped four-mass solar panel.
#[derive(Debug, Clone, PartialEq)]
pub struct SolarPanel {
    pub root: Vector3<f64>,
    /// Unit span axis a.
    pub axis: Vector3<f64>,
    /// Unit panel normal n at the drive angle (the deflection direction).
    pub normal: Vector3<f64>,
    /// m1..m4 (kg).
    pub masses: [f64; 4],
    /// r1, r2 (> 0, along the span), r3, r4 (signed, across the span) (m).
    pub lengths: [f64; 4],
    /// Reduced bending constants b_i = B_i / |r_i| (N·m).
    pub b: [f64; 4],
    /// Root torsion constant C_γ (N·m/rad).
    pub torsion: f64,
}

impl SolarPanel {
    /// Decode `[root, axis, normal, drive_angle_deg, masses (4), lengths (4),
    /// bending (4), torsion]`; the normal is rotated about the axis by the drive
    /// angle.
    pub fn from_params(p: &[f64], path: &str) -> Result<Self> {
        Self::read(Reader::new(p, path))
    }

    /// [`SolarPanel::from_params`] from a reader (checked or not).
    pub(crate) fn read(mut r: Reader<'_>) -> Result<Self> {
        let root = r.vec3();
        let axis = r.unit("axis")?;
        let n0 = r.normal_to("normal", &axis)?;
        let gamma = r.scalar().to_radians();
        let normal = n0 * gamma.cos() + axis.cross(&n0) * gamma.sin();
        let masses = r.array::<4>();
        if let Some(i) = masses.iter().position(|m| !(*m > 0.0)).filter(|_| r.checked()) {
            return Err(r.error(&format!("masses[{i}]"), format!("must be > 0, got {}", masses[i])));
        }
        let lengths = r.array::<4>();
        for (i, &len) in lengths.iter().enumerate() {
            let ok = if i < 2 { len > 0.0 } else { len != 0.0 };
            if !ok && r.checked() {
                let need = if i < 2 { "> 0" } else { "nonzero" };
                return Err(r.error(&format!("lengths[{i}]"), format!("must be {need}, got {len}")));
            }
        }
        let bending = r.array::<4>();
        if let Some(i) = bending.iter().position(|b| !(*b >= 0.0)).filter(|_| r.checked()) {
            return Err(r.error(&format!("bending[{i}]"), format!("must be >= 0, got {}", bending[i])));
        }
        let torsion = r.non_negative("torsion")?;
        let b = std::array::from_fn(|i| bending[i] / lengths[i].abs());
        Ok(SolarPanel { root, axis, normal, masses, lengths, b, torsion })
    }

    /// The blocks as a function of the drive angle γ, for `self` at γ = 0
    /// (normal n₀): the masses' positions are affine and their deflection
    /// direction linear in the normal n, so every block is a quadratic
    /// polynomial in n, and n = n₀ c + (a × n₀) s (c = cos γ, s = sin γ) makes
    /// blocks(γ) = K + c L₁ + s L₂ + c² Q₁₁ + cs Q₁₂ + s² Q₂₂. The six
    /// coefficients [K, L₁, L₂, Q₁₁, Q₁₂, Q₂₂], by polarisation from the blocks
    /// at n = 0, ±n₀, ±(a × n₀) and n₀ + a × n₀.
    pub fn drive_terms(&self) -> [ElementBlocks; 6] {
        let n0 = self.normal;
        let m0 = self.axis.cross(&n0);
        let at = |normal: Vector3<f64>| SolarPanel { normal, ..self.clone() }.blocks();
        let k = at(Vector3::zeros());
        let (pn, mn, pm, mm, both) = (at(n0), at(-n0), at(m0), at(-m0), at(n0 + m0));
        let mix = ElementBlocks::combination;
        let l1 = mix(&[(0.5, &pn), (-0.5, &mn)]);
        let l2 = mix(&[(0.5, &pm), (-0.5, &mm)]);
        let q11 = mix(&[(0.5, &pn), (0.5, &mn), (-1.0, &k)]);
        let q22 = mix(&[(0.5, &pm), (0.5, &mm), (-1.0, &k)]);
        let q12 = mix(&[(1.0, &both), (-1.0, &k), (-1.0, &l1), (-1.0, &l2), (-1.0, &q11), (-1.0, &q22)]);
        [k, l1, l2, q11, q12, q22]
    }

    /// Four point masses and the paper's P_S Hessian.
    pub fn blocks(&self) -> ElementBlocks {
        let [r1, r2, r3, r4] = self.lengths;
        let l = r1 + r2;
        let w = self.axis.cross(&self.normal);
        let tip = self.root + self.axis * l;
        let positions = [self.root + self.axis * r1, tip, tip + w * r3, tip + w * r4];
        let rows: [[f64; 5]; 4] =
            [[r1, 0.0, 0.0, 0.0, 0.0], [l, r2, 0.0, 0.0, 0.0], [l, r2, r3, 0.0, r3], [l, r2, 0.0, r4, r4]];
        let bodies: Vec<Body> = (0..4)
            .map(|i| Body {
                rho: positions[i],
                mass: self.masses[i],
                inertia: Matrix3::zeros(),
                s: Matrix3xX::from_fn(5, |a, c| self.normal[a] * rows[i][c]),
                r: Matrix3xX::zeros(5),
            })
            .collect();
        ElementBlocks::from_bodies(&bodies, self.stiffness())
    }

    /// Hessian of P_S = 6b1b2/(4b1+21b2)[(b1/b2+1)q1² + q2² − q1q2]
    /// + 3/2(b3q3² + b4q4²) + 1/2 C_γ γ̃², written without dividing by b2.
    pub fn stiffness(&self) -> DMatrix<f64> {
        let [b1, b2, b3, b4] = self.b;
        let mut k = DMatrix::zeros(5, 5);
        let d = 4.0 * b1 + 21.0 * b2;
        if d > 0.0 {
            k[(0, 0)] = 12.0 * b1 * (b1 + b2) / d;
            k[(0, 1)] = -6.0 * b1 * b2 / d;
            k[(1, 0)] = k[(0, 1)];
            k[(1, 1)] = 12.0 * b1 * b2 / d;
        }
        k[(2, 2)] = 3.0 * b3;
        k[(3, 3)] = 3.0 * b4;
        k[(4, 4)] = self.torsion;
        k
    }
}
