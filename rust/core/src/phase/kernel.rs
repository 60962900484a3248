//! The structure-of-arrays kernels of the event search: the rates and
//! per-search constants of a signal's oscillations, their phases at a time
//! (filled, or advanced by rotation over a short step), and the sums of the
//! value, slope, curvature and derivative bounds over them.

/// One damped oscillatory term e^{−σt}(a cos ω_d t + b sin ω_d t).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    pub a: f64,
    pub b: f64,
    pub sigma: f64,
    pub wd: f64,
}

/// The frequencies ω_d, decay rates σ and rates |σ + iω_d| of one signal's
/// oscillations, as arrays (the phase kernel vectorises over them).
#[derive(Debug, Clone, Default)]
pub(super) struct Rates {
    pub(super) wd: Vec<f64>,
    pub(super) sigma: Vec<f64>,
    pub(super) norm: Vec<f64>,
    /// max |ω_d|: the phases at t stay in the fast range while it times t does.
    pub(super) wd_max: f64,
    /// Some σ ≠ 0.
    pub(super) damped: bool,
    /// max(0, max −σ): the fastest growth of a term (a closed loop's pole on
    /// the right of the axis by round-off), which the derivative bounds over a
    /// later time must carry.
    pub(super) growth: f64,
}

impl Rates {
    /// The rates of `osc`, kept as they are when unchanged (a closed-loop run
    /// searches the same modes at every switch: no square roots then).
    pub(super) fn set(&mut self, osc: &[Oscillation]) {
        let same = self.wd.len() == osc.len()
            && osc.iter().zip(self.wd.iter().zip(&self.sigma)).all(|(o, (&w, &s))| o.wd == w && o.sigma == s);
        if same {
            return;
        }
        self.wd.clear();
        self.wd.extend(osc.iter().map(|o| o.wd));
        self.sigma.clear();
        self.sigma.extend(osc.iter().map(|o| o.sigma));
        self.norm.clear();
        self.norm.extend(osc.iter().map(|o| (o.sigma * o.sigma + o.wd * o.wd).sqrt()));
        // (A NaN frequency keeps wd_max NaN: the phases then take the checked path.)
        self.wd_max = self.wd.iter().fold(0.0, |m, w| if w.abs() <= m || m.is_nan() { m } else { w.abs() });
        self.damped = self.sigma.iter().any(|&s| s != 0.0);
        self.growth = self.sigma.iter().fold(0.0, |g, &s| if -s > g { -s } else { g });
    }
}

/// The per-search constants of one signal's oscillations, as arrays: the
/// cos and sin coefficients of the value, slope and curvature, and the
/// amplitudes √(a² + b²).
///
/// Term j contributes e^{−σt}(a cos ω_d t + b sin ω_d t) to S; its slope has
/// coefficients (ω_d b − σa, −(σb + ω_d a)) and applying that map again gives
/// the curvature's. Its k-th derivative is at most amplitude·|σ + iω_d|^k
/// times its decay at t, for every later time.
#[derive(Debug, Clone, Default)]
pub(super) struct Coeffs {
    pub(super) c: [Vec<f64>; 6],
    pub(super) amp: Vec<f64>,
    /// Σ amp·|λ|^k, k = 0..3, when no term decays (the bounds are then constant).
    pub(super) constant: Option<[f64; 4]>,
}

impl Coeffs {
    pub(super) fn set(&mut self, osc: &[Oscillation], rates: &Rates) {
        let n = osc.len();
        for v in &mut self.c {
            v.resize(n, 0.0);
        }
        self.amp.resize(n, 0.0);
        let [a, b, a1, b1, a2, b2] = &mut self.c;
        for (j, o) in osc.iter().enumerate() {
            let (p, q) = (o.wd * o.b - o.sigma * o.a, -(o.sigma * o.b + o.wd * o.a));
            a[j] = o.a;
            b[j] = o.b;
            a1[j] = p;
            b1[j] = q;
            a2[j] = o.wd * q - o.sigma * p;
            b2[j] = -(o.sigma * q + o.wd * p);
        }
        // (Over the arrays: the square roots vectorise.)
        for ((amp, &a), &b) in self.amp.iter_mut().zip(&*a).zip(&*b) {
            *amp = (a * a + b * b).sqrt();
        }
        self.constant = (!rates.damped).then(|| {
            let mut k = [0.0; 4];
            for (&a, &r) in self.amp.iter().zip(&rates.norm) {
                k[0] += a;
                k[1] += a * r;
                k[2] += a * r * r;
                k[3] += a * r * r * r;
            }
            k
        });
    }

    /// The oscillations' part of a signal's evaluation in one pass, from their
    /// decays and phases `trig` at t and their rates |σ + iω_d|.
    pub(super) fn sums(&self, trig: &Trig, rates: &[f64]) -> Eval {
        let n = self.amp.len();
        let dc = &trig.decay[..n];
        // (Undamped, every decay is 1: the products by it are left out, same sums.)
        let [value, slope, curv] =
            if self.constant.is_some() { self.lanes::<false>(trig) } else { self.lanes::<true>(trig) };
        let k = self.constant.unwrap_or_else(|| {
            let mut k = [0.0; 4];
            for j in 0..n {
                let size = self.amp[j] * dc[j];
                k[0] += size;
                k[1] += size * rates[j];
                k[2] += size * rates[j] * rates[j];
                k[3] += size * rates[j] * rates[j] * rates[j];
            }
            k
        });
        Eval { value, slope, curv, scale: k[0], d1: k[1], d2: k[2], d3: k[3] }
    }

    /// Σ decay·(a cos + b sin) for the value, slope and curvature, in LANES
    /// interleaved partial sums (fixed order) so that the loop vectorises.
    #[inline(always)]
    fn lanes<const DAMPED: bool>(&self, trig: &Trig) -> [f64; 3] {
        let [a, b, a1, b1, a2, b2] = &self.c;
        let n = a.len();
        // (All sliced to n: the loops run without bounds checks.)
        let (b, a1, b1, a2, b2) = (&b[..n], &a1[..n], &b1[..n], &a2[..n], &b2[..n]);
        let (dc, cs, sn) = (&trig.decay[..n], &trig.cos[..n], &trig.sin[..n]);
        let term = |j: usize| {
            let t = [a[j] * cs[j] + b[j] * sn[j], a1[j] * cs[j] + b1[j] * sn[j], a2[j] * cs[j] + b2[j] * sn[j]];
            if DAMPED {
                t.map(|x| dc[j] * x)
            } else {
                t
            }
        };
        let mut acc = [[0.0; LANES]; 3];
        let split = n - n % LANES;
        for lo in (0..split).step_by(LANES) {
            for l in 0..LANES {
                let t = term(lo + l);
                for (sum, x) in acc.iter_mut().zip(t) {
                    sum[l] += x;
                }
            }
        }
        let mut out = acc.map(|v| (v[0] + v[1]) + (v[2] + v[3]));
        for j in split..n {
            for (sum, x) in out.iter_mut().zip(term(j)) {
                *sum += x;
            }
        }
        out
    }
}

/// Partial sums of [`Coeffs::sums`].
const LANES: usize = 4;

/// A signal's value, slope, curvature, scale and derivative bounds at one time.
#[derive(Debug, Clone, Copy)]
pub(super) struct Eval {
    pub(super) value: f64,
    pub(super) slope: f64,
    pub(super) curv: f64,
    pub(super) scale: f64,
    pub(super) d1: f64,
    pub(super) d2: f64,
    pub(super) d3: f64,
}

/// Decays e^{−σt} and phases cos, sin ω_d t of a list of oscillations at one time.
#[derive(Debug, Clone, Default)]
pub(super) struct Trig {
    pub(super) decay: Vec<f64>,
    pub(super) cos: Vec<f64>,
    pub(super) sin: Vec<f64>,
}

/// Largest angle ω_d·h of a step by rotation (see [`Trig::advance`]): there
/// the series x − x³/6 + x⁵/120 and 1 − x²/2 + x⁴/24 are exact to 2e-21.
const SMALL_ANGLE: f64 = 1.0 / 1024.0;

impl Trig {
    /// Fill at time t ≥ 0 for oscillations of these rates.
    pub(super) fn fill(&mut self, rates: &Rates, t: f64) {
        let n = rates.wd.len();
        self.decay.resize(n, 1.0);
        self.cos.resize(n, 0.0);
        self.sin.resize(n, 0.0);
        if t == 0.0 {
            // The start of every search: no trigonometry needed.
            self.decay.fill(1.0);
            self.cos.fill(1.0);
            self.sin.fill(0.0);
            return;
        }
        let (cos, sin) = (&mut self.cos[..n], &mut self.sin[..n]);
        if super::trig::in_fast_range(rates.wd_max * t) {
            // Branch-free kernel over arrays: the loop vectorises.
            for ((cs, sn), &w) in cos.iter_mut().zip(sin.iter_mut()).zip(&rates.wd) {
                (*sn, *cs) = super::trig::reduced(w * t);
            }
        } else {
            for ((cs, sn), &w) in cos.iter_mut().zip(sin.iter_mut()).zip(&rates.wd) {
                (*sn, *cs) = super::trig::sin_cos(w * t);
            }
        }
        if rates.damped {
            for (&s, dc) in rates.sigma.iter().zip(self.decay.iter_mut()) {
                *dc = if s == 0.0 { 1.0 } else { (-s * t).exp() };
            }
        } else {
            self.decay.fill(1.0);
        }
    }

    /// From the phases at `from` (filled for these rates) to those at t ≥ `from`:
    /// a short step of undamped oscillations is a rotation by ω_d(t − from),
    /// its sine and cosine from their series (no range reduction); anything
    /// else is filled afresh. A search takes few steps from its exact start
    /// at t = 0, so the rotations add a few ulps at most.
    pub(super) fn advance(&mut self, rates: &Rates, from: f64, t: f64) {
        let h = t - from;
        if rates.damped || self.cos.len() != rates.wd.len() || !(h >= 0.0 && rates.wd_max * h <= SMALL_ANGLE) {
            self.fill(rates, t);
            return;
        }
        let n = rates.wd.len();
        let (cos, sin) = (&mut self.cos[..n], &mut self.sin[..n]);
        for ((cs, sn), &w) in cos.iter_mut().zip(sin.iter_mut()).zip(&rates.wd) {
            let x = w * h;
            let z = x * x;
            let (s, c) = (x + x * z * (-1.0 / 6.0 + z * (1.0 / 120.0)), 1.0 + z * (-0.5 + z * (1.0 / 24.0)));
            (*cs, *sn) = (*cs * c - *sn * s, *sn * c + *cs * s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Short steps by rotation stay on the directly computed phases (to a few
    /// ulps), a long or damped step is filled afresh.
    #[test]
    fn rotations_follow_the_phases() {
        let osc: Vec<Oscillation> =
            [0.3, 1.7, 4.1, 25.0].iter().map(|&wd| Oscillation { a: 1.0, b: 0.0, sigma: 0.0, wd }).collect();
        let mut rates = Rates::default();
        rates.set(&osc);
        let mut trig = Trig::default();
        let mut t = 0.123;
        trig.fill(&rates, t);
        for h in [3e-5, 1e-11, 3.9e-5, 0.25, 2e-6] {
            trig.advance(&rates, t, t + h);
            t += h;
            for (j, o) in osc.iter().enumerate() {
                // (Up to the rounding of the argument ω_d·t itself, a few ulps of it.)
                let tol = 4.0 * f64::EPSILON * (o.wd * t).max(1.0);
                let (s, c) = (o.wd * t).sin_cos();
                assert!((trig.cos[j] - c).abs() <= tol && (trig.sin[j] - s).abs() <= tol, "mode {j} at {t}");
            }
        }
        let damped = [Oscillation { a: 1.0, b: 0.0, sigma: 0.2, wd: 2.0 }];
        rates.set(&damped);
        trig.fill(&rates, 1.0);
        trig.advance(&rates, 1.0, 1.0 + 1e-6);
        assert_eq!(trig.decay[0], (-0.2f64 * (1.0 + 1e-6)).exp());
    }
}
