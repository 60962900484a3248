//! A cantilevered Euler–Bernoulli beam (a boom, a mast) clamped to the hub at a
//! root point, discretised by Hermite cubic finite elements with consistent mass.
//!
//! The beam runs from `root` along the unit axis a for a length L. It bends along
//! the unit normal n (rigidity EI), optionally also along b = a × n (EI₂) and in
//! torsion about a (GJ, with polar mass moment ι per length). Coordinates, node
//! by node (nodes 1..N at s = ih, h = L/N; node 0 is clamped):
//! `w1, dw1, ..., wN, dwN` (deflection along n and its slope dw/ds), then
//! `v1, dv1, ...` along b when EI₂ > 0, then `phi1, ..., phiN` when GJ > 0.
//!
//! A material point at s moves with v = −[ρ(s)]× θ̇ + ẋ + ẇ(s) n + v̇(s) b,
//! ρ(s) = root + s a, and its cross-section turns by θ̇ + φ̇(s) a. Integrating
//! ½ μ |v|² + ½ ι (a·ω)² over the length gives the blocks exactly:
//! - m_rr: the rod as a body of mass μL at its midpoint with inertia
//!   μL³/12 (I − a aᵀ) + ιL a aᵀ;
//! - m_re: for a bending shape function N_j and its direction d,
//!   θ rows (root × d) μ∫N_j + (a × d) μ∫s N_j, x rows d μ∫N_j; torsion a ι∫N_j;
//! - m_ee: the consistent mass μh/420 [156, 22h, 54, −13h; …] per element;
//! - k_ee: EI/h³ [12, 6h, −12, 6h; …] per element, GJ/h [1, −1; −1, 1].
//!
//! A tip body (mass, inertia about its CoM at the tip) moves with the tip node:
//! S = (n, b) on (w_N, v_N), R = (a × n, a × b = −n, a) on (dw_N, dv_N, φ_N).

use super::params::Reader;
use super::{Body, ElementBlocks};
use crate::description::beam_layout::{element_count, MAX_ELEMENTS};
use crate::error::Result;
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// Hermite cubic element: ∫N_i dξ and ∫ξ N_i dξ over [0, h], DOFs (w₀, w₀', w₁, w₁').
fn shape_integrals(h: f64) -> ([f64; 4], [f64; 4]) {
    let h2 = h * h;
    ([h / 2.0, h2 / 12.0, h / 2.0, -h2 / 12.0], [3.0 * h2 / 20.0, h2 * h / 30.0, 7.0 * h2 / 20.0, -h2 * h / 20.0])
}

/// Consistent mass (per unit μ) and stiffness (per unit EI) of one Hermite element.
fn hermite(h: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let (m, k) = (h / 420.0, 1.0 / (h * h * h));
    let h2 = h * h;
    let mass = [
        [156.0 * m, 22.0 * h * m, 54.0 * m, -13.0 * h * m],
        [22.0 * h * m, 4.0 * h2 * m, 13.0 * h * m, -3.0 * h2 * m],
        [54.0 * m, 13.0 * h * m, 156.0 * m, -22.0 * h * m],
        [-13.0 * h * m, -3.0 * h2 * m, -22.0 * h * m, 4.0 * h2 * m],
    ];
    let stiff = [
        [12.0 * k, 6.0 * h * k, -12.0 * k, 6.0 * h * k],
        [6.0 * h * k, 4.0 * h2 * k, -6.0 * h * k, 2.0 * h2 * k],
        [-12.0 * k, -6.0 * h * k, 12.0 * k, -6.0 * h * k],
        [6.0 * h * k, 2.0 * h2 * k, -6.0 * h * k, 4.0 * h2 * k],
    ];
    (mass, stiff)
}

/// Cantilevered Euler–Bernoulli beam.
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    /// Clamped root point (m).
    pub root: Vector3<f64>,
    /// Unit axis a.
    pub axis: Vector3<f64>,
    /// Unit bending direction n ⟂ a.
    pub normal: Vector3<f64>,
    /// L (m).
    pub length: f64,
    /// μ (kg/m).
    pub mass_per_length: f64,
    /// EI for deflection along n (N·m²).
    pub bending: f64,
    /// EI₂ for deflection along a × n (N·m²); 0 leaves that plane rigid.
    pub bending_2: f64,
    /// GJ (N·m²); 0 leaves the beam rigid in torsion.
    pub torsion: f64,
    /// ι, polar mass moment per length about the axis (kg·m).
    pub torsion_inertia: f64,
    /// Tip body mass (kg).
    pub tip_mass: f64,
    /// Tip body inertia about its CoM at the tip (kg·m²).
    pub tip_inertia: Matrix3<f64>,
    /// Number of finite elements N.
    pub elements: usize,
}

impl Beam {
    /// Decode `[root, axis, normal, length, mass_per_length, bending, bending_2,
    /// torsion, torsion_inertia, tip_mass, tip_inertia (9), elements]`.
    pub fn from_params(p: &[f64], path: &str) -> Result<Self> {
        let mut r = Reader::new(p, path);
        let root = r.vec3();
        let axis = r.unit("axis")?;
        let normal = r.normal_to("normal", &axis)?;
        let length = r.positive("length")?;
        let mass_per_length = r.positive("mass_per_length")?;
        let bending = r.positive("bending")?;
        let bending_2 = r.non_negative("bending_2")?;
        let torsion = r.non_negative("torsion")?;
        let torsion_inertia = r.non_negative("torsion_inertia")?;
        let tip_mass = r.non_negative("tip_mass")?;
        let tip_inertia = r.inertia("tip_inertia", false)?;
        let raw = r.scalar();
        let elements = element_count(raw).ok_or_else(|| {
            r.error("elements", format!("must be a whole number from 1 to {MAX_ELEMENTS}, got {raw}"))
        })?;
        Ok(Beam {
            root,
            axis,
            normal,
            length,
            mass_per_length,
            bending,
            bending_2,
            torsion,
            torsion_inertia,
            tip_mass,
            tip_inertia: (tip_inertia + tip_inertia.transpose()) * 0.5,
            elements,
        })
    }

    /// Unit b = a × n, the second bending direction.
    pub fn binormal(&self) -> Vector3<f64> {
        self.axis.cross(&self.normal)
    }

    /// Bending planes modelled: (direction, rigidity, slope rotation axis).
    fn planes(&self) -> Vec<(Vector3<f64>, f64, Vector3<f64>)> {
        let b = self.binormal();
        let mut planes = vec![(self.normal, self.bending, b)];
        if self.bending_2 > 0.0 {
            planes.push((b, self.bending_2, -self.normal));
        }
        planes
    }

    /// Number of raw coordinates: 2N per bending plane, N in torsion.
    pub fn n_coords(&self) -> usize {
        let n = self.elements;
        2 * n * self.planes().len() + if self.torsion > 0.0 { n } else { 0 }
    }

    /// The consistent-mass blocks (module documentation).
    pub fn blocks(&self) -> ElementBlocks {
        let (ne, nc) = (self.elements, self.n_coords());
        let (l, mu, iota) = (self.length, self.mass_per_length, self.torsion_inertia);
        let h = l / ne as f64;
        let a = self.axis;
        let aat = a * a.transpose();
        let rod = Body {
            rho: self.root + a * (l / 2.0),
            mass: mu * l,
            inertia: (Matrix3::identity() - aat) * (mu * l * l * l / 12.0) + aat * (iota * l),
            s: Matrix3xX::zeros(nc),
            r: Matrix3xX::zeros(nc),
        };
        let mut tip = Body {
            rho: self.root + a * l,
            mass: self.tip_mass,
            inertia: self.tip_inertia,
            s: Matrix3xX::zeros(nc),
            r: Matrix3xX::zeros(nc),
        };
        let mut k = DMatrix::zeros(nc, nc);
        let mut m_ee = DMatrix::zeros(nc, nc);
        let mut m_re = DMatrix::zeros(6, nc);
        let (mass, stiff) = hermite(h);
        let (int0, int1) = shape_integrals(h);
        let mut offset = 0;
        for (d, ei, turn) in self.planes() {
            // Global index of local DOF i of element e (None: the clamped root node).
            let dof = |e: usize, i: usize| (2 * e + i).checked_sub(2).map(|g| offset + g);
            for e in 0..ne {
                let s0 = e as f64 * h;
                for i in 0..4 {
                    let Some(gi) = dof(e, i) else { continue };
                    let i0 = mu * int0[i];
                    let i1 = mu * (s0 * int0[i] + int1[i]);
                    let theta = self.root.cross(&d) * i0 + a.cross(&d) * i1;
                    for c in 0..3 {
                        m_re[(c, gi)] += theta[c];
                        m_re[(3 + c, gi)] += d[c] * i0;
                    }
                    for j in 0..4 {
                        if let Some(gj) = dof(e, j) {
                            m_ee[(gi, gj)] += mu * mass[i][j];
                            k[(gi, gj)] += ei * stiff[i][j];
                        }
                    }
                }
            }
            let (w_tip, slope_tip) = (offset + 2 * ne - 2, offset + 2 * ne - 1);
            tip.s.column_mut(w_tip).copy_from(&d);
            tip.r.column_mut(slope_tip).copy_from(&turn);
            offset += 2 * ne;
        }
        if self.torsion > 0.0 {
            let (mt, kt) = (iota * h / 6.0, self.torsion / h);
            for e in 0..ne {
                let nodes = [e.checked_sub(1).map(|g| offset + g), Some(offset + e)];
                for (i, gi) in nodes.iter().enumerate() {
                    let Some(gi) = *gi else { continue };
                    for c in 0..3 {
                        m_re[(c, gi)] += a[c] * iota * h / 2.0;
                    }
                    for (j, gj) in nodes.iter().enumerate() {
                        if let Some(gj) = *gj {
                            m_ee[(gi, gj)] += mt * if i == j { 2.0 } else { 1.0 };
                            k[(gi, gj)] += kt * if i == j { 1.0 } else { -1.0 };
                        }
                    }
                }
            }
            tip.r.column_mut(offset + ne - 1).copy_from(&a);
        }
        let mut blocks = ElementBlocks::from_bodies(&[rod, tip], k);
        blocks.m_re += m_re;
        blocks.m_ee += m_ee;
        blocks.flexibility = Some(self.flexibility());
        blocks
    }

    /// K⁻¹ in closed form: the cantilever's static response at the nodes to unit
    /// nodal loads, which the Hermite (and, in torsion, linear) elements
    /// reproduce exactly. Per plane, with s< = min(sᵢ, sⱼ), s> = max, over EI:
    /// w by a force s<²(3s> − s<)/6; slope by a force at sⱼ sᵢ(2sⱼ − sᵢ)/2 when
    /// sᵢ ≤ sⱼ, else sⱼ²/2 (w by a moment: the transpose); slope by a moment s<.
    /// Torsion: s</GJ. No entry cancels, where K's do: a smooth mode's strain
    /// energy is ~N⁴ below the sizes of K's entries, so K φ loses that many
    /// digits and F never does (the soft modes of the element's constrained
    /// modes come from F).
    pub fn flexibility(&self) -> DMatrix<f64> {
        let ne = self.elements;
        let h = self.length / ne as f64;
        let s = |i: usize| (i + 1) as f64 * h;
        let mut f = DMatrix::zeros(self.n_coords(), self.n_coords());
        let mut offset = 0;
        for (_, ei, _) in self.planes() {
            for i in 0..ne {
                for j in 0..ne {
                    let (si, sj) = (s(i), s(j));
                    let (lo, hi) = (si.min(sj), si.max(sj));
                    let slope_by_force = if si <= sj { si * (2.0 * sj - si) / 2.0 } else { sj * sj / 2.0 };
                    f[(offset + 2 * i, offset + 2 * j)] = lo * lo * (3.0 * hi - lo) / (6.0 * ei);
                    f[(offset + 2 * i + 1, offset + 2 * j)] = slope_by_force / ei;
                    f[(offset + 2 * j, offset + 2 * i + 1)] = slope_by_force / ei;
                    f[(offset + 2 * i + 1, offset + 2 * j + 1)] = lo / ei;
                }
            }
            offset += 2 * ne;
        }
        if self.torsion > 0.0 {
            for i in 0..ne {
                for j in 0..ne {
                    f[(offset + i, offset + j)] = s(i.min(j)) / self.torsion;
                }
            }
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beam(elements: usize) -> Beam {
        Beam {
            root: Vector3::new(0.3, -0.2, 0.5),
            axis: Vector3::new(0.0, 0.6, 0.8),
            normal: Vector3::new(1.0, 0.0, 0.0),
            length: 2.0,
            mass_per_length: 1.5,
            bending: 40.0,
            bending_2: 70.0,
            torsion: 30.0,
            torsion_inertia: 0.02,
            tip_mass: 0.7,
            tip_inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03)),
            elements,
        }
    }

    #[test]
    fn flexibility_is_the_inverse_of_the_stiffness() {
        for elements in [1, 3, 8] {
            let b = beam(elements);
            let blocks = b.blocks();
            let product = blocks.flexibility.as_ref().unwrap() * &blocks.k_ee;
            let err = (product - DMatrix::identity(b.n_coords(), b.n_coords())).amax();
            assert!(err < 1e-12, "{elements} elements: ‖FK − I‖ = {err:e}");
        }
    }

    /// Independent route: integrate ½μ|v|² with point masses at 4-point
    /// Gauss–Legendre nodes of every element (exact for the degree-6 integrands)
    /// and the polar inertia with 2-point nodes, each carried by its shape functions.
    fn gauss_blocks(b: &Beam) -> ElementBlocks {
        let nc = b.n_coords();
        let ne = b.elements;
        let h = b.length / ne as f64;
        let x = [-0.861_136_311_594_053, -0.339_981_043_584_856, 0.339_981_043_584_856, 0.861_136_311_594_053];
        let w = [0.347_854_845_137_454, 0.652_145_154_862_546, 0.652_145_154_862_546, 0.347_854_845_137_454];
        let mut bodies = Vec::new();
        let bn = b.binormal();
        for e in 0..ne {
            for g in 0..4 {
                let t: f64 = 0.5 * (x[g] + 1.0);
                let shape = [
                    1.0 - 3.0 * t * t + 2.0 * t.powi(3),
                    h * (t - 2.0 * t * t + t.powi(3)),
                    3.0 * t * t - 2.0 * t.powi(3),
                    h * (t.powi(3) - t * t),
                ];
                let mut s = Matrix3xX::zeros(nc);
                for (plane, d) in [(0usize, b.normal), (1, bn)] {
                    for (i, &n) in shape.iter().enumerate() {
                        if let Some(gi) = (2 * e + i).checked_sub(2) {
                            s.column_mut(plane * 2 * ne + gi).axpy(n, &d, 1.0);
                        }
                    }
                }
                let mut r = Matrix3xX::zeros(nc);
                for (i, node) in [e.checked_sub(1), Some(e)].iter().enumerate() {
                    if let Some(gi) = node {
                        let lin = if i == 0 { 1.0 - t } else { t };
                        r.column_mut(4 * ne + gi).axpy(lin, &b.axis, 1.0);
                    }
                }
                let dm = b.mass_per_length * h * w[g] / 2.0;
                let di = b.torsion_inertia * h * w[g] / 2.0;
                let rho = b.root + b.axis * ((e as f64 + t) * h);
                bodies.push(Body { rho, mass: dm, inertia: b.axis * b.axis.transpose() * di, s, r });
            }
        }
        ElementBlocks::from_bodies(&bodies, DMatrix::zeros(nc, nc))
    }

    #[test]
    fn blocks_equal_exact_integration_of_the_kinetic_energy() {
        let b = beam(3);
        let mut free = b.clone();
        free.tip_mass = 0.0;
        free.tip_inertia = Matrix3::zeros();
        let blocks = free.blocks();
        let m = gauss_blocks(&free);
        let nc = free.n_coords();
        assert_eq!(nc, 3 * 2 * 2 + 3);
        assert!((blocks.m_rr - m.m_rr).amax() < 1e-12);
        assert!((&blocks.m_re - &m.m_re).amax() < 1e-12);
        assert!((&blocks.m_ee - &m.m_ee).amax() < 1e-12);
        // The tip body adds exactly its own rigid-body terms.
        let with_tip = b.blocks();
        let dm = with_tip.m_rr - blocks.m_rr;
        assert!((dm[(3, 3)] - 0.7).abs() < 1e-14 && (dm[(4, 4)] - 0.7).abs() < 1e-14);
    }

    #[test]
    fn rigid_rotation_about_the_root_couples_as_its_nodal_values() {
        // A hub rotation ψ about b = a × n through the root (here the origin)
        // moves the beam by w(s) = s ψ along n, which Hermite cubics interpolate
        // exactly: nodal (w_i, dw_i) = (s_i, 1) ψ, the clamped root node carrying
        // slope 1. So the θ–q coupling about b equals M_ee q_rig plus the first
        // element's root-slope column μh/420 (13h, −3h²) on (w1, dw1).
        let mut b = beam(4);
        b.root = Vector3::zeros();
        let blocks = b.blocks();
        let ne = b.elements;
        let h = b.length / ne as f64;
        let mut q = DMatrix::zeros(b.n_coords(), 1);
        for i in 1..=ne {
            q[(2 * (i - 1), 0)] = i as f64 * h;
            q[(2 * (i - 1) + 1, 0)] = 1.0;
        }
        let bn = b.binormal();
        let coupling = blocks.m_re.rows(0, 3).transpose() * bn;
        let mut expected = &blocks.m_ee * &q;
        let c = b.mass_per_length * h / 420.0;
        expected[(0, 0)] += c * 13.0 * h;
        expected[(1, 0)] -= c * 3.0 * h * h;
        let diff = &coupling - &expected;
        assert!(diff.amax() < 1e-14, "{}", diff.transpose());
        let (l, mu) = (b.length, b.mass_per_length);
        let j_root = mu * l.powi(3) / 3.0 + b.tip_mass * l * l + (bn.transpose() * b.tip_inertia * bn)[(0, 0)];
        let j = (bn.transpose() * blocks.m_rr.fixed_view::<3, 3>(0, 0) * bn)[(0, 0)];
        assert!((j - j_root).abs() < 1e-12 * j_root);
    }
}
