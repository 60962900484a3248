//! The linear PD loop of one axis, z' = F z with F = A − b gᵀ and
//! g = k_p c_θ + k_d c_θ̇ (the torque is Γ = −g·z), solved in closed form:
//! z(t) = V e^{Λt} V⁻¹ z₀ through the refined eigen-decomposition of F, or
//! e^{Ft} z₀ (matrix exponential) where that modal form would cancel. The
//! torque and the wheel momentum of an arc are then [`Signal`]s (sums of
//! exponentials) for the event search.

use crate::error::{CoreError, Result};
use crate::phase::{Oscillation, Plant, Signal};
use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix, DVector, Schur};

type C64 = Complex<f64>;

/// Fraction of the lowest hub-fixed frequency the eigen-solver's absolute error
/// ε‖F‖₁ may reach. On a 690 kg·m² craft with a 2 rad/s hub-fixed mode this
/// refuses kp above about 4e14 N·m/rad (a 7e5 rad/s loop).
const RESOLVED: f64 = 1e-3;

/// A linear arc whose modal amplitudes w = V⁻¹z₀ (unit eigenvectors) exceed
/// this multiple of its state (‖w‖₁ > 10‖z₀‖₁) is propagated by the matrix
/// exponential: V e^{Λt} w would lose ‖w‖₁·cond(V)·ε of it to cancellation
/// (a nearly defective loop, e.g. both rigid poles near 0 for a tiny kd, or a
/// slow pole and a fast one sharing a large rigid rate for a tiny kp).
const CANCEL: f64 = 10.0;

/// Eigenpairs are refined when |λ| or the residual ‖(F − λ)x‖ (unit x) is below,
/// respectively above, these fractions of ‖F‖₁.
const SLOW: f64 = 1e-6;
const RESIDUAL: f64 = 1e-13;

/// Below this |λ|·t_end a pole's wheel term is its Taylor limit: the
/// truncation error (|λ|t)²/6 is then below the rounding of the exact form.
const SLOW_POLE: f64 = 1e-8;

/// Simpson intervals (halved) of the impulse ∫|Γ| dt over one linear arc.
const IMPULSE_PANELS: usize = 2048;

/// The closed loop z' = F z of a single-axis plant under Γ = −(k_p θ + k_d θ̇).
#[derive(Debug, Clone)]
pub(super) struct LinearLoop {
    /// The balanced B = D⁻¹FD and D's diagonal: e^{Ft} = D e^{Bt} D⁻¹, and the
    /// scaling and squaring of e^{Bt} does not over-scale a graded F.
    bal: DMatrix<f64>,
    d: DVector<f64>,
    lam: Vec<C64>,
    vec: DMatrix<C64>,
    inv: DMatrix<C64>,
    /// g, and gᵀV, c_θ̇ᵀV (rows over the poles).
    g: Vec<f64>,
    gv: Vec<C64>,
    rv: Vec<C64>,
}

/// The modal amplitudes of an arc that starts in a state: w = V⁻¹z₀, the
/// torque's Γ(t) = Re Σ p_j e^{λ_j t} and the rate's θ̇(t) = Re Σ q_j e^{λ_j t}.
#[derive(Debug, Clone)]
pub(super) struct Amplitudes {
    w: Vec<C64>,
    torque: Vec<C64>,
    /// Per pair (j, k) of poles, row-major: λ_j + λ_k, p_j q_k and p_j q_k/(λ_j + λ_k) (the work's terms).
    pair: Vec<C64>,
    pq: Vec<C64>,
    ratio: Vec<C64>,
    /// Whether V e^{Λt} w would cancel (see [`CANCEL`]): the states then come from e^{Ft}.
    cancels: bool,
}

/// (e^{λt} − 1)/λ (expm1: no cancellation), and its series t (1 + λt/2)
/// where |λt| < 1e-8 (error below (λt)²/6): at λ = 0, and at a subnormal λ
/// whose complex division would overflow.
fn phi1(lam: C64, t: f64) -> C64 {
    let x = lam * t;
    if x.norm() < 1e-8 {
        return (C64::new(1.0, 0.0) + x * 0.5) * t;
    }
    let half = (0.5 * x.im).sin();
    let expm1 = C64::new(x.re.exp_m1() * x.im.cos() - 2.0 * half * half, x.re.exp() * x.im.sin());
    expm1 / lam
}

/// Re[a e^{λt}] as a term of a [`Signal`].
fn term(a: C64, lam: C64) -> Oscillation {
    Oscillation { a: a.re, b: -a.im, sigma: -lam.re, wd: lam.im }
}

fn norm1(f: &DMatrix<f64>) -> f64 {
    f.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

impl LinearLoop {
    /// The loop of `plant` (one axis) under gains `kp` > 0, `kd` ≥ 0.
    ///
    /// # Errors
    /// `InvalidParameter` naming the gain whose loop is too stiff for double
    /// precision to resolve the flexible modes (ε‖F‖₁ beyond 1e-3 of the
    /// lowest hub-fixed frequency), or whose decomposition does not come out finite.
    pub(super) fn new(plant: &Plant, kp: f64, kd: f64) -> Result<LinearLoop> {
        let n = plant.n_modes();
        let size = 2 + 2 * n;
        let mut a = DMatrix::zeros(size, size);
        let (mut b, mut c_att, mut c_rate) = (vec![0.0; size], vec![0.0; size], vec![0.0; size]);
        a[(0, 1)] = 1.0;
        b[1] = plant.rigid[0];
        c_att[0] = 1.0;
        c_rate[1] = 1.0;
        for i in 0..n {
            let (w, z) = (plant.omega[i], plant.zeta[i]);
            let j = 2 + 2 * i;
            a[(j, j + 1)] = 1.0;
            a[(j + 1, j)] = -(w * w);
            a[(j + 1, j + 1)] = -2.0 * z * w;
            b[j + 1] = plant.input[i];
            c_att[j] = plant.output[i];
            c_rate[j + 1] = plant.output[i];
        }
        let g: Vec<f64> = c_att.iter().zip(&c_rate).map(|(p, d)| kp * p + kd * d).collect();
        let f = DMatrix::from_fn(size, size, |r, c| a[(r, c)] - b[r] * g[c]);
        let norm = norm1(&f);
        // eig resolves a pole only to ε‖F‖₁: the flexible poles, which a stiff loop
        // clamps towards the hub-fixed frequencies (≥ ω₁/√(1 + Σc²/R)), must stay
        // far above that. The gain named is the one whose term dominates F.
        let gain2: f64 = plant.output.iter().map(|c| c * c).sum();
        let clamped = plant.omega.iter().copied().fold(f64::INFINITY, f64::min) / (1.0 + gain2 / plant.rigid[0]).sqrt();
        let two = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let (name, value, unit) =
            if kp * two(&c_att) >= kd * two(&c_rate) { ("kp", kp, "N·m/rad") } else { ("kd", kd, "N·m·s/rad") };
        let refused = || {
            CoreError::invalid(
                name,
                format!(
                    "{value:e} {unit} gives a closed loop (‖F‖₁ = {norm:.3e} 1/s) too stiff for double precision to \
                     resolve the flexible modes: a gain far outside any physical range (check the units)"
                ),
            )
        };
        if !norm.is_finite() || f64::EPSILON * norm > RESOLVED * clamped {
            return Err(refused());
        }
        // The eigenpairs of the balanced B = D⁻¹FD (as LAPACK's eig balances): a
        // stiff loop's F is graded, and balancing keeps the flexible poles' error
        // at ε‖B‖ instead of ε‖F‖. F's eigenvectors are then D y.
        let mut bal = f.clone();
        let d = balance_parlett_reinsch(&mut bal);
        let norm_b = norm1(&bal);
        let schur = Schur::try_new(bal.clone(), f64::EPSILON, 100 * size.max(10)).ok_or_else(refused)?;
        let mut lam: Vec<C64> = schur.complex_eigenvalues().iter().copied().collect();
        let bc = bal.map(|v| C64::new(v, 0.0));
        let mut vec = DMatrix::<C64>::zeros(size, size);
        for (j, l) in lam.iter_mut().enumerate() {
            let y = eigenvector(&bc, *l, norm_b);
            let refine = l.norm() < SLOW * norm_b || residual(&bc, *l, &y) > RESIDUAL * norm_b;
            let y = if refine { newton(&bc, l, y) } else { y };
            let x = y.zip_map(&d, |y, d| y * d);
            let unit = x.norm();
            vec.set_column(j, &(x / C64::new(unit, 0.0)));
        }
        let inv = vec.clone().try_inverse().ok_or_else(refused)?;
        let finite = |m: &DMatrix<C64>| m.iter().all(|v| v.re.is_finite() && v.im.is_finite());
        if !(finite(&vec) && finite(&inv) && lam.iter().all(|l| l.re.is_finite() && l.im.is_finite())) {
            return Err(refused());
        }
        let row =
            |v: &[f64]| -> Vec<C64> { (0..size).map(|j| (0..size).map(|r| vec[(r, j)] * v[r]).sum::<C64>()).collect() };
        let (gv, rv) = (row(&g), row(&c_rate));
        Ok(LinearLoop { bal, d, lam, vec, inv, g, gv, rv })
    }

    /// Torque Γ = −g·z of a state.
    pub(super) fn torque(&self, state: &[f64]) -> f64 {
        -self.g.iter().zip(state).map(|(g, z)| g * z).sum::<f64>()
    }

    /// The modal amplitudes of an arc starting in `state`.
    pub(super) fn amplitudes(&self, state: &[f64]) -> Amplitudes {
        let size = state.len();
        let w: Vec<C64> = (0..size).map(|j| (0..size).map(|c| self.inv[(j, c)] * state[c]).sum::<C64>()).collect();
        let torque: Vec<C64> = w.iter().zip(&self.gv).map(|(w, gv)| -gv * w).collect();
        let rate: Vec<C64> = w.iter().zip(&self.rv).map(|(w, rv)| rv * w).collect();
        let mut pair = Vec::with_capacity(size * size);
        let mut pq = Vec::with_capacity(size * size);
        for (&p, &lj) in torque.iter().zip(&self.lam) {
            for (&q, &lk) in rate.iter().zip(&self.lam) {
                pair.push(lj + lk);
                pq.push(p * q);
            }
        }
        let ratio =
            pq.iter().zip(&pair).map(|(pq, s)| if s.norm() > 0.0 { pq / s } else { C64::new(0.0, 0.0) }).collect();
        let total: f64 = w.iter().map(|w| w.norm()).sum();
        let cancels = total > CANCEL * state.iter().map(|z| z.abs()).sum::<f64>();
        Amplitudes { w, torque, pair, pq, ratio, cancels }
    }

    /// The state (into `out`) and the work ∫₀^τ Γ θ̇ dt at local time `tau` of
    /// an arc from `state`.
    ///
    /// The work is exact: Re Σ_jk p_j q_k (e^{(λ_j+λ_k)τ} − 1)/(λ_j + λ_k), each
    /// pair with |λ_j + λ_k|τ < 1 (a mode with its conjugate, slow poles) by
    /// [`phi1`], the others as r_jk (e^{λ_jτ}e^{λ_kτ} − 1) from the phases
    /// e^{λτ} of the state, whose rounding is then that of the argument.
    pub(super) fn at(&self, state: &[f64], amp: &Amplitudes, tau: f64, out: &mut [f64]) -> f64 {
        let phases: Vec<C64> = self.lam.iter().map(|l| (l * tau).exp()).collect();
        if amp.cancels {
            let scaled = DVector::from_iterator(state.len(), state.iter().zip(&self.d).map(|(z, d)| z / d));
            let e = (&self.bal * tau).exp() * scaled;
            for ((o, e), d) in out.iter_mut().zip(&e).zip(&self.d) {
                *o = e * d;
            }
        } else {
            let modal: Vec<C64> = phases.iter().zip(&amp.w).map(|(e, w)| e * w).collect();
            for (r, o) in out.iter_mut().enumerate() {
                *o = (0..modal.len()).map(|j| self.vec[(r, j)] * modal[j]).sum::<C64>().re;
            }
        }
        let size = phases.len();
        let mut sum = C64::new(0.0, 0.0);
        for (j, ej) in phases.iter().enumerate() {
            for (k, ek) in phases.iter().enumerate() {
                let i = j * size + k;
                sum += if amp.pair[i].norm() * tau < 1.0 {
                    amp.pq[i] * phi1(amp.pair[i], tau)
                } else {
                    amp.ratio[i] * (ej * ek - 1.0)
                };
            }
        }
        sum.re
    }

    /// The torque demand Γ(t) of an arc, as a signal.
    pub(super) fn torque_signal(&self, amp: &Amplitudes) -> Signal {
        Signal { osc: amp.torque.iter().zip(&self.lam).map(|(&a, &l)| term(a, l)).collect(), ..Signal::default() }
    }

    /// The wheel momentum h(t) = h₀ − ∫₀ᵗ Γ dτ of an arc, as a signal: a pole
    /// with |λ|·t_end ≥ 1e-8 contributes (p/λ)(1 − e^{λt}); a slower one its
    /// limit −p(t + λt²/2), which avoids the 0/0 and the cancellation of two huge terms.
    pub(super) fn wheel_signal(&self, h0: f64, amp: &Amplitudes, t_end: f64) -> Signal {
        let mut sig = Signal { poly: [h0, 0.0, 0.0], ..Signal::default() };
        for (&p, &l) in amp.torque.iter().zip(&self.lam) {
            if l.norm() * t_end < SLOW_POLE {
                sig.poly[1] -= p.re;
                sig.poly[2] -= 0.5 * (p * l).re;
            } else {
                let r = p / l;
                sig.poly[0] += r.re;
                sig.osc.push(term(-r, l));
            }
        }
        sig
    }

    /// ∫₀^τ Γ dt over an arc.
    pub(super) fn torque_integral(&self, amp: &Amplitudes, tau: f64) -> f64 {
        amp.torque.iter().zip(&self.lam).map(|(&p, &l)| p * phi1(l, tau)).sum::<C64>().re
    }

    /// ∫₀^L |Γ| dt over an arc (composite Simpson on the closed form, its
    /// phases stepped by the factors e^{λh} of the fixed step h).
    pub(super) fn impulse(&self, amp: &Amplitudes, length: f64) -> f64 {
        let n = 2 * IMPULSE_PANELS;
        let step: Vec<C64> = self.lam.iter().map(|l| (l * (length / n as f64)).exp()).collect();
        let mut terms = amp.torque.clone();
        let mut sum = 0.0;
        for k in 0..=n {
            let y = terms.iter().sum::<C64>().re.abs();
            sum += y * if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            terms.iter_mut().zip(&step).for_each(|(t, s)| *t *= s);
        }
        length / (3 * n) as f64 * sum
    }
}

/// ‖(F − λ)x‖₂ / ‖x‖₂.
fn residual(f: &DMatrix<C64>, lam: C64, x: &DVector<C64>) -> f64 {
    (f * x - x * lam).norm() / x.norm()
}

/// An eigenvector of F for the eigenvalue estimate λ: two steps of inverse
/// iteration from a fixed start, the shift moved off λ by ε‖F‖ so that F − λ
/// stays invertible.
fn eigenvector(f: &DMatrix<C64>, lam: C64, norm: f64) -> DVector<C64> {
    let size = f.nrows();
    let shift = lam + C64::new(1.0, 1.0) * (f64::EPSILON * norm.max(f64::MIN_POSITIVE));
    let lu = (f - DMatrix::<C64>::identity(size, size) * shift).lu();
    let mut x = DVector::from_fn(size, |r, _| C64::new(1.0, (r as f64 + 1.0) / size as f64));
    for _ in 0..2 {
        match lu.solve(&x) {
            Some(y) if y.iter().all(|v| v.re.is_finite() && v.im.is_finite()) && y.norm() > 0.0 => {
                x = &y / C64::new(y.norm(), 0.0);
            }
            _ => break,
        }
    }
    x
}

/// Newton's iteration on (F − λ)x = 0, x_p = 1 (p: the largest component of
/// x), three steps, refining `lam` in place and returning x.
///
/// For a tiny kp the closed loop is graded (the θ̄ column is of order kp) and
/// the slow pole λ ≈ −kp/kd comes out of the Schur form with only the absolute
/// accuracy ε‖F‖ (its eigenvector then spoils the rigid attitude through the
/// 1/λ of its integral); the slow pair is graded like F, so Newton's residual
/// is computed at the scale of λ and it converges to full relative accuracy.
fn newton(f: &DMatrix<C64>, lam: &mut C64, x: DVector<C64>) -> DVector<C64> {
    let size = f.nrows();
    let p = (0..size).fold(0, |p, r| if x[r].norm() > x[p].norm() { r } else { p });
    let mut x = &x / x[p];
    let mut mu = *lam;
    let mut jac = DMatrix::<C64>::zeros(size + 1, size + 1);
    jac[(size, p)] = C64::new(1.0, 0.0);
    for _ in 0..3 {
        jac.view_mut((0, 0), (size, size)).copy_from(&(f - DMatrix::<C64>::identity(size, size) * mu));
        jac.view_mut((0, size), (size, 1)).copy_from(&(-&x));
        let mut rhs = DVector::<C64>::zeros(size + 1);
        rhs.rows_mut(0, size).copy_from(&(&x * mu - f * &x));
        match jac.clone().lu().solve(&rhs) {
            // A defective pair: keep what there is.
            Some(d) if d.iter().all(|v| v.re.is_finite() && v.im.is_finite()) => {
                x += d.rows(0, size);
                mu += d[size];
            }
            _ => break,
        }
    }
    *lam = mu;
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two flexible modes under PD: the modal form against the matrix
    /// exponential of F (an independent route), and the work against the
    /// energy change of the undamped plant (½Jθ̄̇² + Σ ½(η̇² + ω²η²)).
    #[test]
    fn the_modal_form_is_the_matrix_exponential_and_the_work_the_energy() {
        let j = 100.0;
        let (omega, c) = (vec![0.5, 2.0], vec![(3.0f64 / j).sqrt(), (0.3f64 / j).sqrt()]);
        let plant = Plant::new(1, vec![1.0 / j], omega.clone(), vec![0.0; 2], c.clone(), c.clone()).unwrap();
        let (kp, kd) = (5.0, 40.0);
        let lin = LinearLoop::new(&plant, kp, kd).unwrap();
        let z0 = [0.02, -1e-3, 0.01, 0.0, 0.0, 2e-3];
        let amp = lin.amplitudes(&z0);
        assert!(!amp.cancels);
        let mut f = DMatrix::<f64>::zeros(6, 6);
        let g = [kp, kd, kp * c[0], kd * c[0], kp * c[1], kd * c[1]];
        let b = [0.0, 1.0 / j, 0.0, c[0], 0.0, c[1]];
        f[(0, 1)] = 1.0;
        for i in 0..2 {
            f[(2 + 2 * i, 3 + 2 * i)] = 1.0;
            f[(3 + 2 * i, 2 + 2 * i)] = -omega[i] * omega[i];
        }
        let f = DMatrix::from_fn(6, 6, |r, col| f[(r, col)] - b[r] * g[col]);
        let energy = |z: &[f64]| {
            0.5 * j * z[1] * z[1]
                + (0..2).map(|i| 0.5 * (z[3 + 2 * i].powi(2) + (omega[i] * z[2 + 2 * i]).powi(2))).sum::<f64>()
        };
        let mut z = [0.0; 6];
        for t in [0.0, 0.7, 3.0, 12.5, 40.0] {
            let work = lin.at(&z0, &amp, t, &mut z);
            let want = (&f * t).exp() * DVector::from_column_slice(&z0);
            for (r, (got, want)) in z.iter().zip(want.iter()).enumerate() {
                assert!((got - want).abs() <= 1e-13, "z[{r}]({t}) = {got} vs {want}");
            }
            assert!((work - (energy(&z) - energy(&z0))).abs() <= 1e-12 * energy(&z0), "work({t})");
            assert!((lin.torque(&z) + g.iter().zip(&z).map(|(g, z)| g * z).sum::<f64>()).abs() <= 1e-18);
        }
    }
}
