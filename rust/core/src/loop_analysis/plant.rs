//! The plant of one axis, G(s) = (1/J)[g/s² + Σ k_i/(s² + 2ζ_iω_i s + ω_i²)], with
//! optional first-order actuator and sensor lags, in partial fractions; and its
//! exact zero-order-hold discretisation with a computation delay, per term in
//! closed form (no matrix exponential of the whole model).
//!
//! Every term is held as a real section N(x)/D(x) with N(x) = n2·x + n1 + n0/x:
//! a conjugate pair of poles (D quadratic) or a real lag pole (D linear, n2 = 0).
//! The 1/x term carries the delayed part of the hold of a fractional delay.

use super::{recip, C64};
use crate::error::{CoreError, Result};

/// One axis of the modal physical model.
#[derive(Debug, Clone, Copy)]
pub struct AxisModel<'a> {
    /// J_α (kg·m², > 0).
    pub inertia: f64,
    /// g = 1 + Σ mechanism k (> 0).
    pub rigid_gain: f64,
    /// ω_i (rad/s, > 0).
    pub omega: &'a [f64],
    /// k_i (≥ 0).
    pub k: &'a [f64],
    /// ζ_i (0 < ζ < 1), one per mode.
    pub damping: &'a [f64],
}

/// Sampling: period T (s) and a computation delay of `whole` periods plus
/// `fraction` ∈ [0, 1) of one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    pub period: f64,
    pub whole: usize,
    pub fraction: f64,
}

impl Sampling {
    /// The sampling of a delay of `delay` seconds at period `period`.
    pub fn new(period: f64, delay: f64) -> Result<Self> {
        if !(period > 0.0 && period.is_finite()) {
            return Err(CoreError::invalid("sample_time", format!("must be > 0 and finite (s), got {period}")));
        }
        if !(delay >= 0.0 && delay.is_finite()) {
            return Err(CoreError::invalid("delay", format!("must be ≥ 0 and finite (s), got {delay}")));
        }
        let periods = delay / period;
        // A delay within rounding of a whole number of periods is that number.
        let near = periods.round();
        let (whole, fraction) = if (periods - near).abs() <= 1e-12 * periods.max(1.0) {
            (near, 0.0)
        } else {
            (periods.floor(), periods - periods.floor())
        };
        if whole > 1e6 {
            return Err(CoreError::invalid("delay", format!("{delay} s is over a million periods")));
        }
        Ok(Sampling { period, whole: whole as usize, fraction })
    }

    /// Poles at z = 0 the delay adds.
    pub fn delay_poles(&self) -> usize {
        self.whole + usize::from(self.fraction > 0.0)
    }
}

/// k at or below this fraction of max(g, k_i) is the modal solution's rounding
/// (k is accurate to about 1e-13 of the largest): such a mode is not in the loop.
pub const K_NOISE: f64 = 1e-14;

/// A real section N(x)/D(x), N = n2·x + n1 + n0/x, D = x² + d1·x + d0 (`quadratic`)
/// or x + d0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub n2: f64,
    pub n1: f64,
    pub n0: f64,
    pub d1: f64,
    pub d0: f64,
    pub quadratic: bool,
}

impl Section {
    /// Value and (when `D`) derivative and D'/D at x (w = 1/x).
    #[inline]
    fn eval<const D: bool>(&self, x: C64, w: C64) -> [C64; 3] {
        let num = x * self.n2 + self.n1 + w * self.n0;
        let den = if self.quadratic { x * (x + self.d1) + self.d0 } else { x + self.d0 };
        let inv = recip(den);
        let v = num * inv;
        if !D {
            return [v, C64::new(0.0, 0.0), C64::new(0.0, 0.0)];
        }
        let dnum = C64::new(self.n2, 0.0) - w * w * self.n0;
        let dden = if self.quadratic { x * 2.0 + self.d1 } else { C64::new(1.0, 0.0) };
        [v, (dnum - v * dden) * inv, dden * inv]
    }

    /// The section of the pole pair p, p̄ with residues (numerator factors)
    /// g(x) = g0 + g1/x: g(x)/(x − p) + conj.
    fn pair(p: C64, g0: C64, g1: C64) -> Self {
        let pc = p.conj();
        Section {
            n2: 2.0 * g0.re,
            n1: 2.0 * (g1 - g0 * pc).re,
            n0: -2.0 * (g1 * pc).re,
            d1: -2.0 * p.re,
            d0: p.norm_sqr(),
            quadratic: true,
        }
    }

    /// The section of one real pole p with numerator g0 + g1/x.
    fn real(p: f64, g0: f64, g1: f64) -> Self {
        Section { n2: 0.0, n1: g0, n0: g1, d1: 0.0, d0: -p, quadratic: false }
    }
}

/// The plant, continuous or sampled, ready to evaluate at s or z.
#[derive(Debug, Clone)]
pub struct Plant {
    pub sampling: Option<Sampling>,
    /// Rigid part: continuous a2/s² + a1/s; sampled (c0 + c1/z)/(z − 1) + (e0 + e1/z)/(z − 1)².
    rigid: [f64; 4],
    /// Flexible sections, one per mode in the loop (k above [`K_NOISE`]; `coupled` says which).
    pub modes: Vec<Section>,
    /// Lag sections.
    lags: Vec<Section>,
    /// Indices of the modes with k > 0, in the order of `modes`.
    pub coupled: Vec<usize>,
    /// Open-loop pole of every model mode (upper half plane; s, or z when sampled).
    pub mode_poles: Vec<C64>,
    /// Continuous-time pole of every model mode (upper half plane, rad/s).
    pub mode_poles_s: Vec<C64>,
    /// Every open-loop pole of the coupled part (s or z), with multiplicity.
    pub poles: Vec<C64>,
    /// Relative degree of the plant (numerator degree below the denominator's).
    pub relative_degree: usize,
}

/// exp(z) − 1 without cancellation for small |z|.
fn expm1(z: C64) -> C64 {
    let h = (0.5 * z.im).sin();
    C64::new(z.re.exp_m1() * z.im.cos() - 2.0 * h * h, z.re.exp() * z.im.sin())
}

/// Hold integrals of one pole p over a period with a fractional delay: the
/// numerator g0 + g1/z of the term r/(s − p) held, per unit residue.
fn hold(p: C64, s: &Sampling) -> (C64, C64) {
    let (h0, h1) = ((1.0 - s.fraction) * s.period, s.fraction * s.period);
    let g0 = expm1(p * h0) / p;
    let g1 = if s.fraction > 0.0 { (p * h0).exp() * expm1(p * h1) / p } else { C64::new(0.0, 0.0) };
    (g0, g1)
}

impl Plant {
    /// Build and check the plant.
    pub fn new(m: &AxisModel<'_>, lags: &[f64], sampling: Option<Sampling>) -> Result<Self> {
        check(m, lags)?;
        let a2 = m.rigid_gain / m.inertia;
        let total_lag: f64 = lags.iter().sum();
        let a1 = -a2 * total_lag;
        // ℓ(s) = Π 1/(τ s + 1); its residue at each lag pole λ = −1/τ.
        let lag_of = |s: C64| lags.iter().fold(C64::new(1.0, 0.0), |acc, &t| acc / (s * t + 1.0));
        let lag_poles: Vec<f64> = lags.iter().map(|&t| -1.0 / t).collect();
        let lag_res: Vec<f64> = lags
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let l = lag_poles[i];
                lags.iter().enumerate().filter(|&(j, _)| j != i).fold(1.0 / t, |acc, (_, &u)| acc / (u * l + 1.0))
            })
            .collect();
        let mut lag_total: Vec<f64> = lag_res.iter().zip(&lag_poles).map(|(c, l)| a2 * c / (l * l)).collect();
        let k_max = m.k.iter().fold(m.rigid_gain, |a, &b| a.max(b));
        let mut modes = Vec::new();
        let mut coupled = Vec::new();
        let mut mode_poles = Vec::new();
        let mut mode_poles_s = Vec::new();
        for i in 0..m.omega.len() {
            let (w, z) = (m.omega[i], m.damping[i]);
            let p = C64::new(-z * w, w * (1.0 - z * z).sqrt());
            mode_poles_s.push(p);
            // The pair's upper-half-plane member (a mode aliased past π/T lands below).
            mode_poles.push(match &sampling {
                Some(s) => {
                    let q = (p * s.period).exp();
                    if q.im < 0.0 {
                        q.conj()
                    } else {
                        q
                    }
                }
                None => p,
            });
            if m.k[i] <= K_NOISE * k_max {
                continue;
            }
            let r0 = C64::new(m.k[i] / m.inertia, 0.0) / (p - p.conj());
            let r = r0 * lag_of(p);
            for (j, &l) in lag_poles.iter().enumerate() {
                let to_lag = r0 / (C64::new(l, 0.0) - p) * lag_res[j];
                lag_total[j] += 2.0 * to_lag.re;
            }
            let (g0, g1) = match &sampling {
                Some(s) => {
                    let (h0, h1) = hold(p, s);
                    (r * h0, r * h1)
                }
                None => (r, C64::new(0.0, 0.0)),
            };
            modes.push(match &sampling {
                Some(s) => Section::pair((p * s.period).exp(), g0, g1),
                None => Section::pair(p, g0, g1),
            });
            coupled.push(i);
        }
        let lag_sections: Vec<Section> = lag_poles
            .iter()
            .zip(&lag_total)
            .map(|(&l, &c)| match &sampling {
                Some(s) => {
                    let (h0, h1) = hold(C64::new(l, 0.0), s);
                    Section::real((l * s.period).exp(), c * h0.re, c * h1.re)
                }
                None => Section::real(l, c, 0.0),
            })
            .collect();
        let rigid = match &sampling {
            None => [a2, a1, 0.0, 0.0],
            Some(s) => {
                let t = s.period;
                let (h0, h1) = ((1.0 - s.fraction) * t, s.fraction * t);
                [a2 * h0 * h0 / 2.0 + a1 * h0, a2 * (h1 * h1 / 2.0 + h0 * h1) + a1 * h1, t * a2 * h0, t * a2 * h1]
            }
        };
        let mut poles: Vec<C64> = Vec::new();
        let origin = if sampling.is_some() { C64::new(1.0, 0.0) } else { C64::new(0.0, 0.0) };
        poles.extend([origin, origin]);
        for &i in &coupled {
            poles.push(mode_poles[i]);
            poles.push(mode_poles[i].conj());
        }
        for sec in &lag_sections {
            poles.push(C64::new(-sec.d0, 0.0));
        }
        let delay = sampling.map_or(0, |s| s.delay_poles());
        poles.extend(std::iter::repeat_n(C64::new(0.0, 0.0), delay));
        let relative_degree = match &sampling {
            None => 2 + lags.len(),
            Some(s) => 1 + s.whole,
        };
        Ok(Plant {
            sampling,
            rigid,
            modes,
            lags: lag_sections,
            coupled,
            mode_poles,
            mode_poles_s,
            poles,
            relative_degree,
        })
    }

    /// P(x), dP/dx and Σ 1/(x − p_j) over the open-loop poles [`Plant::poles`], at s
    /// (continuous) or z (sampled).
    pub fn eval(&self, x: C64) -> [C64; 3] {
        self.eval_with::<true>(x)
    }

    /// P(x) alone.
    pub fn value(&self, x: C64) -> C64 {
        self.eval_with::<false>(x)[0]
    }

    #[inline]
    fn eval_with<const D: bool>(&self, x: C64) -> [C64; 3] {
        let w = recip(x);
        let (mut p, mut dp, mut logd) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0), C64::new(0.0, 0.0));
        for sec in self.modes.iter().chain(&self.lags) {
            let [v, d, l] = sec.eval::<D>(x, w);
            p += v;
            dp += d;
            logd += l;
        }
        let [c0, c1, e0, e1] = self.rigid;
        match &self.sampling {
            None => {
                // a2/s² + a1/s
                p += w * (w * c0 + c1);
                dp -= w * w * (w * (2.0 * c0) + c1);
                logd += w * 2.0;
            }
            Some(s) => {
                let v = recip(x - 1.0);
                let (gx, gv) = (w * c1 + c0, w * e1 + e0);
                let (dgx, dgv) = (-w * w * c1, -w * w * e1);
                p += v * (gx + v * gv);
                dp += v * (dgx - v * gx) + v * v * (dgv - v * gv * 2.0);
                logd += v * 2.0 + w * s.delay_poles() as f64;
                if s.whole > 0 {
                    let wm = w.powu(s.whole as u32);
                    dp = wm * (dp - w * p * s.whole as f64);
                    p *= wm;
                }
            }
        }
        [p, dp, logd]
    }
}

fn check(m: &AxisModel<'_>, lags: &[f64]) -> Result<()> {
    if !(m.inertia > 0.0 && m.inertia.is_finite()) {
        return Err(CoreError::invalid("inertia", format!("must be > 0 and finite (kg·m²), got {}", m.inertia)));
    }
    if !(m.rigid_gain > 0.0 && m.rigid_gain.is_finite()) {
        return Err(CoreError::invalid("rigid_gain", format!("must be > 0 and finite, got {}", m.rigid_gain)));
    }
    let n = m.omega.len();
    if m.k.len() != n || m.damping.len() != n {
        return Err(CoreError::invalid("damping", format!("needs one value per mode ({n}), got {}", m.damping.len())));
    }
    for i in 0..n {
        if !(m.omega[i] > 0.0 && m.omega[i].is_finite()) {
            return Err(CoreError::invalid(
                format!("omega[{i}]"),
                format!("must be > 0 and finite, got {}", m.omega[i]),
            ));
        }
        if !(m.k[i] >= 0.0 && m.k[i].is_finite()) {
            return Err(CoreError::invalid(format!("k[{i}]"), format!("must be ≥ 0 and finite, got {}", m.k[i])));
        }
        if !(m.damping[i] > 0.0 && m.damping[i] < 1.0) {
            return Err(CoreError::invalid(
                format!("damping[{i}]"),
                format!(
                    "must be in (0, 1), got {}: an undamped mode puts poles on the stability boundary, where margins \
                     are not defined; give the structure's damping (typically 0.001–0.01)",
                    m.damping[i]
                ),
            ));
        }
    }
    for (i, &t) in lags.iter().enumerate() {
        if !(t > 0.0 && t.is_finite()) {
            return Err(CoreError::invalid("lag", format!("time constants must be > 0 and finite (s), got {t}")));
        }
        if lags[..i].iter().any(|&u| (u - t).abs() <= 1e-9 * t) {
            return Err(CoreError::invalid(
                "sensor_lag",
                "equals actuator_lag: a repeated lag is not supported; give their sum as one of them (the same phase \
                 lag to first order) or make them differ",
            ));
        }
    }
    Ok(())
}
