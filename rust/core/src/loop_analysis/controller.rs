//! The controller as gain, zeros and poles in s (continuous) or z (sampled):
//! C(x) = K Π(x − z_i) / Π(x − p_i), evaluated in product form (no expanded
//! polynomial coefficients, so lightly damped notches keep their accuracy).

use super::{recip, C64};
use crate::error::{CoreError, Result};

/// A SISO controller in zero-pole-gain form; complex zeros and poles come in
/// conjugate pairs (real coefficients).
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    pub gain: f64,
    pub zeros: Vec<C64>,
    pub poles: Vec<C64>,
}

/// Π(x − r) and its derivative.
#[inline]
fn product(roots: &[C64], x: C64) -> (C64, C64) {
    let (mut f, mut df) = (C64::new(1.0, 0.0), C64::new(0.0, 0.0));
    for &r in roots {
        let d = x - r;
        df = df * d + f;
        f *= d;
    }
    (f, df)
}

impl Controller {
    /// Check the description: finite values, a non-zero gain.
    pub fn new(gain: f64, zeros: Vec<C64>, poles: Vec<C64>) -> Result<Self> {
        if !(gain.is_finite() && gain != 0.0) {
            return Err(CoreError::invalid("controller", format!("gain must be finite and non-zero, got {gain}")));
        }
        for (what, roots) in [("zeros", &zeros), ("poles", &poles)] {
            if roots.iter().any(|r| !(r.re.is_finite() && r.im.is_finite())) {
                return Err(CoreError::invalid("controller", format!("{what} must be finite")));
            }
        }
        Ok(Controller { gain, zeros, poles })
    }

    /// C(x), dC/dx and Σ 1/(x − p_i) over the poles.
    #[inline]
    pub fn eval(&self, x: C64) -> [C64; 3] {
        let (f, df) = product(&self.zeros, x);
        let (g, dg) = product(&self.poles, x);
        let inv = recip(g);
        let c = f * inv * self.gain;
        [c, (df * self.gain - c * dg) * inv, dg * inv]
    }

    /// C(x) alone.
    #[inline]
    pub fn value(&self, x: C64) -> C64 {
        let f = self.zeros.iter().fold(C64::new(self.gain, 0.0), |acc, &r| acc * (x - r));
        f * recip(self.poles.iter().fold(C64::new(1.0, 0.0), |acc, &r| acc * (x - r)))
    }

    /// Zeros in excess of poles (negative for a strictly proper controller).
    pub fn excess(&self) -> isize {
        self.zeros.len() as isize - self.poles.len() as isize
    }
}
