//! A rigid body (or point mass) carried by an element's coordinates.

use nalgebra::{DMatrix, Matrix3, Matrix3xX, Matrix6, Vector3};

/// Skew-symmetric cross-product matrix: `skew(a) * b == a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Body b of docs/theory.rst section 1: to first order its CoM velocity is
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
    /// Add this body's m GᵀG + HᵀIH to the blocks over [θ, x] (`m_rr`), the
    /// coupling (`m_re`, 6 × n) and [q_e] (`m_ee`), G = [−[ρ]×, I, S],
    /// H = [I, 0, R], without forming G or H (portraits call this per point).
    pub fn add_mass_to(&self, m_rr: &mut Matrix6<f64>, m_re: &mut DMatrix<f64>, m_ee: &mut DMatrix<f64>) {
        let m = self.mass;
        let x = skew(&self.rho);
        // Translational part: (−[ρ]×)ᵀ(−[ρ]×) = −[ρ]×², couplings ±m[ρ]×.
        let mut rr = Matrix6::zeros();
        rr.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-(x * x) * m + self.inertia));
        rr.fixed_view_mut::<3, 3>(0, 3).copy_from(&(x * m));
        rr.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-x * m));
        rr.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * m));
        *m_rr += rr;
        let ms = &self.s * m;
        // Rows θ: (−[ρ]×)ᵀ m S + I R = [ρ]× m S + I R; rows x: m S.
        let mut theta_rows = x * &ms;
        let rotating = self.inertia.iter().any(|v| *v != 0.0);
        if rotating {
            theta_rows += self.inertia * &self.r;
        }
        m_re.rows_mut(0, 3).zip_apply(&theta_rows, |a, b| *a += b);
        m_re.rows_mut(3, 3).zip_apply(&ms, |a, b| *a += b);
        m_ee.gemm_tr(1.0, &self.s, &ms, 1.0);
        if rotating {
            let ir = self.inertia * &self.r;
            m_ee.gemm_tr(1.0, &self.r, &ir, 1.0);
        }
    }
}
