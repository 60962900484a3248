//! The transfer-function route to the modal physical model (the paper's eq. 8–12).
//!
//! Per axis, α/f = g/s² + Σ_i k_i/(s² + ω_i²) = D(s)/(s² C(s)). Everything here
//! works in u = s² (C and D have only even powers of s), coefficients ascending
//! in u, with the paper's normalisation: C monic, c_0 = Π ω_i² and
//! d_0 = g c_0 (so c_0 = d_0 without mechanisms), and
//!
//!   C(u) = Π_i (u + ω_i²),   D(u) = g C(u) + u Σ_i k_i Π_{j≠i}(u + ω_j²),
//!
//! so (D − C)/u = Σ_i k_i Π_{j≠i}(u + ω_j²) for g = 1: the relations (12a)–(12b).
//!
//! Both directions: [`polynomials`] (model → C, D) and [`partial_fractions`]
//! (C, D → ω, k: roots of C by [`roots`], residues by contour or closed form,
//! with error bounds), plus [`from_transfer_function`] for user coefficients in
//! s and [`structure::structure_polynomials`] for C, D from M and K directly.
//!
//! ```
//! use flexcraft_core::transfer::{polynomials, partial_fractions, Options};
//! let p = polynomials(&[1.0, 3.0], &[0.5, 0.25], 1.0).unwrap();
//! assert_eq!(p.c, vec![9.0, 10.0, 1.0]); // (u + 1)(u + 9)
//! let pf = partial_fractions(&p.c, &p.d, &Options::default()).unwrap();
//! assert!((pf.omega[1] - 3.0).abs() < 1e-14 && (pf.k[0] - 0.5).abs() < 1e-14);
//! ```

mod eft;
mod residues;
pub mod roots;
pub mod structure;
mod validate;

use crate::error::{CoreError, Result};

/// C(u) and D(u), ascending in u = s², C monic.
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomials {
    pub c: Vec<f64>,
    pub d: Vec<f64>,
}

fn mul_linear(p: &[f64], a: f64) -> Vec<f64> {
    // p(u) (u + a)
    let mut out = vec![0.0; p.len() + 1];
    for (j, &x) in p.iter().enumerate() {
        out[j] += a * x;
        out[j + 1] += x;
    }
    out
}

fn product(w2: impl Iterator<Item = f64>) -> Vec<f64> {
    w2.fold(vec![1.0], |p, a| mul_linear(&p, a))
}

/// C(u) and D(u) of the model g/u + Σ k_i/(u + ω_i²).
///
/// Every coefficient is a sum of positive terms when k ≥ 0, so each is accurate
/// to a few ulps whatever the spread of the frequencies.
pub fn polynomials(omega: &[f64], k: &[f64], rigid_gain: f64) -> Result<Polynomials> {
    if omega.len() != k.len() {
        return Err(CoreError::invalid("k", format!("needs one value per mode: {} ω but {} k", omega.len(), k.len())));
    }
    if let Some(i) = omega.iter().position(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(CoreError::invalid(
            format!("omega[{i}]"),
            format!(
                "must be finite and > 0 rad/s, got {} (zero-frequency mechanisms belong in the rigid gain)",
                omega[i]
            ),
        ));
    }
    if let Some(i) = k.iter().position(|x| !x.is_finite()) {
        return Err(CoreError::invalid(format!("k[{i}]"), format!("must be finite, got {}", k[i])));
    }
    if !(rigid_gain.is_finite() && rigid_gain > 0.0) {
        return Err(CoreError::invalid("rigid_gain", format!("must be finite and > 0, got {rigid_gain}")));
    }
    let w2: Vec<f64> = omega.iter().map(|w| w * w).collect();
    let c = product(w2.iter().copied());
    let mut d: Vec<f64> = c.iter().map(|x| rigid_gain * x).collect();
    for (i, &ki) in k.iter().enumerate() {
        let ci = product(w2.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &a)| a));
        for (j, &x) in ci.iter().enumerate() {
            d[j + 1] += ki * x;
        }
    }
    if c.iter().chain(&d).any(|x| !x.is_finite()) {
        return Err(CoreError::IllConditioned {
            what: "C(s), D(s)".into(),
            reason: format!(
                "the coefficients of {} modes up to ω = {:.3e} rad/s overflow double precision; keep fewer modes",
                omega.len(),
                omega.iter().cloned().fold(0.0, f64::max)
            ),
        });
    }
    Ok(Polynomials { c, d })
}

/// Options of [`partial_fractions`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Roots of C closer than `cluster_tol`·|ω²| (or within their error bounds)
    /// are merged into one mode with the combined residue.
    pub cluster_tol: f64,
    /// Relative precision of the coefficients (2⁻⁵² for exact values rounded to
    /// double); every error bound scales with it.
    pub precision: f64,
    /// Required relative accuracy of every ω_i and k_i, beyond which the call
    /// fails with [`CoreError::IllConditioned`] instead of returning garbage.
    pub rtol: f64,
    /// Absolute accuracy, relative to g + Σ|k|, that suffices for any k_i:
    /// k_i must be known to max(rtol·|k_i|, k_tol·(g + Σ|k|)), so a negligible
    /// k need only be known to be negligible.
    pub k_tol: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options { cluster_tol: 1e-9, precision: f64::EPSILON / 2.0, rtol: 1e-6, k_tol: 1e-6 }
    }
}

/// Modes recovered from C and D, ascending in ω.
#[derive(Debug, Clone, PartialEq)]
pub struct PartialFractions {
    pub omega: Vec<f64>,
    pub k: Vec<f64>,
    /// Roots of C merged into each mode (1 for a simple root).
    pub multiplicity: Vec<usize>,
    /// Spread of the merged roots relative to ω² (0 for simple roots).
    pub spread: Vec<f64>,
    /// First-order bound of the relative error of ω_i.
    pub omega_error: Vec<f64>,
    /// First-order bound of the absolute error of k_i.
    pub k_error: Vec<f64>,
    /// Relative condition number of ω_i² under relative coefficient perturbations.
    pub condition: Vec<f64>,
    /// g = d_0/c_0, the double-integrator gain.
    pub rigid_gain: f64,
}

fn check_options(o: &Options) -> Result<()> {
    let bad = |name: &str, v: f64, what: &str| CoreError::invalid(name, format!("must be {what}, got {v}"));
    if !(o.cluster_tol >= 0.0 && o.cluster_tol < 1.0) {
        return Err(bad("cluster_tol", o.cluster_tol, "in [0, 1)"));
    }
    if !(o.precision > 0.0 && o.precision < 1.0) {
        return Err(bad("precision", o.precision, "in (0, 1)"));
    }
    if !(o.rtol > 0.0 && o.rtol.is_finite()) {
        return Err(bad("rtol", o.rtol, "finite and > 0"));
    }
    if !(o.k_tol >= 0.0 && o.k_tol.is_finite()) {
        return Err(bad("k_tol", o.k_tol, "finite and >= 0"));
    }
    Ok(())
}

/// ω_i, k_i and g of W(u) = D(u)/(u C(u)), C and D ascending in u.
pub fn partial_fractions(c: &[f64], d: &[f64], opts: &Options) -> Result<PartialFractions> {
    check_options(opts)?;
    let m = c.len().saturating_sub(1);
    if c.is_empty() || d.len() > c.len() || c[m] == 0.0 {
        return Err(CoreError::invalid("C", "needs a nonzero leading coefficient and deg D <= deg C"));
    }
    if c.iter().chain(d).any(|x| !x.is_finite()) {
        return Err(CoreError::invalid("C, D", "coefficients must be finite"));
    }
    let lead = c[m];
    let c: Vec<f64> = c.iter().map(|x| x / lead).collect();
    let mut d: Vec<f64> = d.iter().map(|x| x / lead).collect();
    d.resize(m + 1, 0.0);
    if c[0] == 0.0 {
        return Err(CoreError::invalid(
            "den",
            "C(0) = 0: more than the double integrator (a zero-frequency pole of C)",
        ));
    }
    let rigid_gain = d[0] / c[0];
    // Finite coefficients whose ratios overflow (1e9 over a leading 1e-300).
    if d.iter().chain(&c).any(|x| !x.is_finite()) || !rigid_gain.is_finite() {
        return Err(CoreError::invalid(
            "C, D",
            "the ratios of the coefficients overflow double precision: they span more than \
             the float range (check the units, or scale num and den alike)",
        ));
    }
    let mut out = PartialFractions {
        omega: vec![],
        k: vec![],
        multiplicity: vec![],
        spread: vec![],
        omega_error: vec![],
        k_error: vec![],
        condition: vec![],
        rigid_gain,
    };
    if m == 0 {
        return Ok(out);
    }
    let scaled = roots::scale_monic(&c)?;
    let d_s = roots::scale_coeffs(&d, scaled.exp2, m, "D(s)")?;
    let zs = roots::aberth(&scaled.coeffs)?;
    let prec = opts.precision + 2.0 * m as f64 * f64::EPSILON;
    let groups = roots::group_roots(&scaled.coeffs, &zs, prec, opts.cluster_tol);
    let sigma = scaled.sigma();
    // Members of a group are checked through its contour (real, repeated roots).
    for g in groups.iter().filter(|g| g.members.len() == 1) {
        let u = g.centre * sigma;
        if g.centre.im.abs() > 10.0 * g.errors[0] + 1e-12 * g.centre.norm() {
            return Err(CoreError::invalid(
                "den",
                format!(
                    "C(s²) has the complex root s² = {:.6e} {:+.6e}i: damped or unstable, not an undamped structure",
                    u.re, u.im
                ),
            ));
        }
    }
    let modes = residues::modes(&scaled.coeffs, &d_s, &groups, prec)?;
    for md in &modes {
        if md.v >= -md.v_error {
            return Err(CoreError::invalid(
                "den",
                format!("C(s²) has the root s² = {:.6e} >= 0: a real pole pair (negative stiffness) or another rigid-body mode, not a flexure mode", md.v * sigma),
            ));
        }
        out.omega.push((-md.v * sigma).sqrt());
        out.k.push(md.k);
        out.multiplicity.push(md.multiplicity);
        out.spread.push(md.spread);
        out.omega_error.push(0.5 * md.v_error / md.v.abs());
        out.k_error.push(md.k_error);
        out.condition.push(md.v_error / (md.v.abs() * prec));
    }
    judge(&out, opts)?;
    Ok(out)
}

/// Refuse a result whose error bounds exceed the required accuracy.
fn judge(pf: &PartialFractions, opts: &Options) -> Result<()> {
    let k_scale = pf.rigid_gain.abs() + pf.k.iter().map(|x| x.abs()).sum::<f64>();
    for i in 0..pf.omega.len() {
        let (w, k) = (pf.omega[i], pf.k[i]);
        let k_allowed = (opts.rtol * k.abs()).max(opts.k_tol * k_scale);
        let why = if !(pf.omega_error[i] <= opts.rtol) {
            format!("ω is uncertain to {:.1e} (relative, condition number {:.1e})", pf.omega_error[i], pf.condition[i])
        } else if !(pf.k_error[i] <= k_allowed) {
            format!("k = {k:.6e} is uncertain to {:.1e} (k_tol = {:.1e} of g + Σk)", pf.k_error[i], opts.k_tol)
        } else {
            continue;
        };
        return Err(CoreError::IllConditioned {
            what: format!("mode {} (ω = {w:.6e} rad/s)", i + 1),
            reason: format!(
                "{why}, beyond rtol = {:.1e} with coefficient precision {:.1e}: the coefficients do not \
                 determine this mode to a useful accuracy (too many or too close modes); supply fewer modes, \
                 or the poles and residues themselves",
                opts.rtol, opts.precision
            ),
        });
    }
    Ok(())
}

/// ω, k, g from a transfer function given in s, highest power first (the
/// convention of scipy.signal and python-control): W = num/den.
pub fn from_transfer_function(num: &[f64], den: &[f64], odd_tol: f64, opts: &Options) -> Result<PartialFractions> {
    let (c, d) = validate::to_u_polynomials(num, den, odd_tol)?;
    partial_fractions(&c, &d, opts)
}

/// num and den of W(s) in s, highest power first, from C(u), D(u) ascending.
pub fn in_s(p: &Polynomials) -> (Vec<f64>, Vec<f64>) {
    let spread = |q: &[f64], extra: usize| {
        let deg = 2 * (q.len() - 1) + extra;
        let mut out = vec![0.0; deg + 1];
        for (j, &x) in q.iter().enumerate() {
            out[deg - 2 * j - extra] = x;
        }
        out
    };
    (spread(&p.d, 0), spread(&p.c, 2))
}
