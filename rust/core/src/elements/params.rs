//! Reading typed values out of an element's parameter slice, with the checks the
//! core repeats on every build (sweeps can push values out of range after the
//! Python validation ran).

use crate::error::{CoreError, Result};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Relative tolerance of an inertia tensor's symmetry and definiteness, as a
/// fraction of its largest entry (exported to Python, whose validation uses it).
pub const INERTIA_RTOL: f64 = 1e-9;

/// Largest |cos(angle)| between two directions that must be perpendicular
/// (exported to Python, whose validation uses it).
pub const PERPENDICULAR_RTOL: f64 = 1e-6;

/// Sequential reader of one element's parameters; `path` names the element.
pub struct Reader<'a> {
    p: &'a [f64],
    at: usize,
    path: &'a str,
    checked: bool,
}

impl<'a> Reader<'a> {
    pub fn new(p: &'a [f64], path: &'a str) -> Self {
        Reader { p, at: 0, path, checked: true }
    }

    /// A reader that skips the range checks (directions are still
    /// normalised): for the terms of a swept element's blocks, evaluated at
    /// values outside the physical range (a mass of 0 or 1) whose sweep has
    /// had its checks proved over the whole grid (`portrait/dense_update.rs`).
    pub fn unchecked(p: &'a [f64], path: &'a str) -> Self {
        Reader { p, at: 0, path, checked: false }
    }

    /// Whether range checks apply.
    pub fn checked(&self) -> bool {
        self.checked
    }

    fn field(&self, name: &str) -> String {
        format!("{}.{name}", self.path)
    }

    pub fn scalar(&mut self) -> f64 {
        self.at += 1;
        self.p[self.at - 1]
    }

    pub fn vec3(&mut self) -> Vector3<f64> {
        let v = Vector3::new(self.p[self.at], self.p[self.at + 1], self.p[self.at + 2]);
        self.at += 3;
        v
    }

    pub fn array<const N: usize>(&mut self) -> [f64; N] {
        let mut out = [0.0; N];
        out.copy_from_slice(&self.p[self.at..self.at + N]);
        self.at += N;
        out
    }

    pub fn mat3(&mut self) -> Matrix3<f64> {
        let m = Matrix3::from_row_slice(&self.p[self.at..self.at + 9]);
        self.at += 9;
        m
    }

    /// A strictly positive scalar.
    pub fn positive(&mut self, name: &str) -> Result<f64> {
        let v = self.scalar();
        if v > 0.0 || !self.checked {
            Ok(v)
        } else {
            Err(CoreError::invalid(self.field(name), format!("must be > 0, got {v}")))
        }
    }

    /// A non-negative scalar.
    pub fn non_negative(&mut self, name: &str) -> Result<f64> {
        let v = self.scalar();
        if v >= 0.0 || !self.checked {
            Ok(v)
        } else {
            Err(CoreError::invalid(self.field(name), format!("must be >= 0, got {v}")))
        }
    }

    /// A direction, normalised.
    pub fn unit(&mut self, name: &str) -> Result<Vector3<f64>> {
        let v = self.vec3();
        let n = v.norm();
        if (n > 0.0 && n.is_finite()) || !self.checked {
            Ok(v / n)
        } else {
            Err(CoreError::invalid(
                self.field(name),
                format!("must be a nonzero vector, got [{}, {}, {}]", v.x, v.y, v.z),
            ))
        }
    }

    /// A direction perpendicular to `axis` (to [`PERPENDICULAR_RTOL`] in cos(angle)), normalised
    /// with the tolerated residual along `axis` removed, so that it and `axis`
    /// are exactly orthonormal.
    pub fn normal_to(&mut self, name: &str, axis: &Vector3<f64>) -> Result<Vector3<f64>> {
        let n0 = self.unit(name)?;
        let cos = n0.dot(axis);
        if cos.abs() > PERPENDICULAR_RTOL && self.checked {
            return Err(self.error(name, format!("must be perpendicular to axis, cos(angle) = {cos:.3e}")));
        }
        Ok((n0 - axis * cos).normalize())
    }

    /// An inertia tensor: symmetric, positive (semi)definite, triangle inequality.
    pub fn inertia(&mut self, name: &str, definite: bool) -> Result<Matrix3<f64>> {
        let m = self.mat3();
        if self.checked && !plainly_physical(&m, definite) {
            check_inertia(&m, &self.field(name), definite)?;
        }
        Ok(m)
    }

    /// Error for a field of this element.
    pub fn error(&self, name: &str, reason: impl Into<String>) -> CoreError {
        CoreError::invalid(self.field(name), reason)
    }
}

/// Whether [`check_inertia`] surely accepts `m` without an eigen-decomposition
/// (the per-point rebuild of a swept element): exactly symmetric and
/// diagonal, with moments that pass its tests directly (any other matrix goes
/// through the full check).
fn plainly_physical(m: &Matrix3<f64>, definite: bool) -> bool {
    let off = [(0, 1), (0, 2), (1, 2)].iter().all(|&(i, j)| m[(i, j)] == 0.0 && m[(j, i)] == 0.0);
    if !off {
        return false;
    }
    let mut p = [m[(0, 0)], m[(1, 1)], m[(2, 2)]];
    p.sort_by(f64::total_cmp);
    let tol = INERTIA_RTOL * m.amax();
    (if definite { p[0] > tol } else { p[0] >= -tol }) && p[0] + p[1] >= p[2] - tol
}

/// Symmetric to [`INERTIA_RTOL`] relative, principal moments ≥ 0 (> 0 when `definite`) and
/// satisfying the triangle inequality, like any physical body.
pub fn check_inertia(m: &Matrix3<f64>, path: &str, definite: bool) -> Result<()> {
    let scale = m.amax();
    let tol = INERTIA_RTOL * scale;
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if (m[(i, j)] - m[(j, i)]).abs() > tol {
            return Err(CoreError::invalid(
                path,
                format!("not symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}", m[(i, j)], m[(j, i)]),
            ));
        }
    }
    let sym = (m + m.transpose()) * 0.5;
    let eig = SymmetricEigen::try_new(sym, f64::EPSILON, 1000)
        .ok_or_else(|| CoreError::NoConvergence { what: format!("{path}: principal moments"), iterations: 1000 })?;
    let mut p: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    p.sort_by(|a, b| a.total_cmp(b));
    if definite && p[0] <= tol {
        return Err(CoreError::invalid(path, format!("must be positive definite, principal moments {p:?}")));
    }
    if p[0] < -tol {
        return Err(CoreError::invalid(path, format!("principal moments must be >= 0, got {p:?}")));
    }
    if p[0] + p[1] < p[2] - tol {
        return Err(CoreError::invalid(
            path,
            format!("not physically realizable: principal moments {p:?} violate the triangle inequality"),
        ));
    }
    Ok(())
}
