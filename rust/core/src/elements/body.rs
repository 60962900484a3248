//! A rigid body (or point mass) carried by an element's coordinates.

use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// Skew-symmetric cross-product matrix: `skew(a) * b == a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Body b of DESIGN.md section 3: to first order its CoM velocity is
/// v = −[ρ]× θ̇ + ẋ + S q̇ and its angular velocity ω = θ̇ + R q̇.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Reference CoM position in the body frame (m).
    pub rho: Vector3<f64>,
    /// Mass (kg).
    pub mass: f64,
    /// Inertia about the body's own CoM, body-frame axes (kg·m²).
    pub inertia: Matrix3<f64>,
    /// CoM displacement per elastic coordinate, 3 × n_e.
    pub s: Matrix3xX<f64>,
    /// Small rotation per elastic coordinate, 3 × n_e.
    pub r: Matrix3xX<f64>,
}

impl Body {
    /// Add m GᵀG + HᵀIH to `m` over [θ, x, q_e], G = [−[ρ]×, I, S], H = [I, 0, R].
    pub fn add_mass_to(&self, m: &mut DMatrix<f64>) {
        let n = self.s.ncols();
        let mut g = DMatrix::<f64>::zeros(3, 6 + n);
        g.view_mut((0, 0), (3, 3)).copy_from(&(-skew(&self.rho)));
        g.view_mut((0, 3), (3, 3)).copy_from(&Matrix3::identity());
        g.view_mut((0, 6), (3, n)).copy_from(&self.s);
        let mut h = DMatrix::<f64>::zeros(3, 6 + n);
        h.view_mut((0, 0), (3, 3)).copy_from(&Matrix3::identity());
        h.view_mut((0, 6), (3, n)).copy_from(&self.r);
        *m += g.transpose() * &g * self.mass + h.transpose() * self.inertia * &h;
    }
}
