//! The attitude loop of one axis: L = C·G with the modal plant G (continuous, or
//! sampled with zero-order hold and a computation delay), negative feedback.
//!
//! [`analyse`] gives the closed-loop poles ([`poles`]), every gain and phase
//! crossover refined by root finding on a frequency grid dense around every
//! lightly damped pole and zero, the delay, modulus and symmetric disk margins,
//! and per flexible mode its loop-gain peak, the phase there, its class (gain-
//! or phase-stabilised, or unstable) and its closed-loop pole. [`portrait`]
//! runs it over a portrait grid in parallel (the margin portrait).

mod controller;
mod margins;
mod plant;
pub mod poles;
pub mod portrait;
mod search;

pub use controller::Controller;
pub use plant::{AxisModel, Plant, Sampling};

use crate::error::{CoreError, Result};
use std::f64::consts::PI;

/// Complex numbers of the loop.
pub type C64 = nalgebra::Complex<f64>;

/// 1/d with one division (the library's takes two).
#[inline]
fn recip(d: C64) -> C64 {
    let s = 1.0 / d.norm_sqr();
    C64::new(d.re * s, -d.im * s)
}

/// |z| as √(|z|²): `norm`'s hypot guards against overflow at several times the
/// cost, and the loop's values are far inside the range where |z|² is finite.
#[inline]
fn abs(z: C64) -> f64 {
    z.norm_sqr().sqrt()
}

/// How a flexible mode is stabilised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeClass {
    /// Its loop-gain peak is below 0 dB.
    Gain = 0,
    /// Its peak reaches 0 dB; the loop phase there keeps it stable.
    Phase = 1,
    /// Its closed-loop pole is unstable.
    Unstable = 2,
}

/// One flexible mode in the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeLoop {
    /// Frequency of the loop-gain peak near the mode (rad/s; aliased into
    /// [0, π/T] when sampled).
    pub peak_frequency: f64,
    /// |L| there (dB); −∞ for a mode not in the loop (k at rounding level, `plant::K_NOISE`).
    pub peak_gain_db: f64,
    /// arg L there (degrees, (−180, 180]); NaN for a mode not in the loop.
    pub phase_deg: f64,
    pub class: ModeClass,
    /// Closed-loop pole matched to the mode (s, or z when sampled).
    pub pole: C64,
    /// Its natural frequency (rad/s, unaliased to the mode's band) and damping.
    pub cl_frequency: f64,
    pub cl_damping: f64,
}

/// Everything [`analyse`] finds.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopResult {
    pub stable: bool,
    /// Every closed-loop pole (s, or z when sampled).
    pub poles: Vec<C64>,
    /// (gain margin dB, frequency rad/s) at every phase crossover (arg L = −180°).
    pub gain_margins: Vec<(f64, f64)>,
    /// (phase margin deg, frequency rad/s) at every gain crossover (|L| = 1).
    pub phase_margins: Vec<(f64, f64)>,
    /// The smallest extra delay that destabilises the loop (s); 0 when unstable,
    /// ∞ without gain crossover.
    pub delay_margin: f64,
    /// (min |1 + L|, frequency).
    pub modulus_margin: (f64, f64),
    /// Symmetric disk margin α (0 when unstable) and its frequency.
    pub disk_margin: (f64, f64),
    pub modes: Vec<ModeLoop>,
}

impl LoopResult {
    /// The gain margin (dB) closest to 0 dB and its frequency (∞, NaN without phase crossover).
    pub fn gain_margin(&self) -> (f64, f64) {
        closest(&self.gain_margins)
    }

    /// The phase margin (deg) smallest in magnitude and its frequency.
    pub fn phase_margin(&self) -> (f64, f64) {
        closest(&self.phase_margins)
    }
}

fn closest(v: &[(f64, f64)]) -> (f64, f64) {
    v.iter().copied().fold((f64::INFINITY, f64::NAN), |b, m| if m.0.abs() < b.0.abs() { m } else { b })
}

/// The loop L = C·P ready to evaluate on the frequency axis.
struct Loop<'a> {
    plant: &'a Plant,
    ctl: &'a Controller,
    period: Option<f64>,
}

impl Loop<'_> {
    /// L, L' and D'/D (D the open-loop denominator) at x.
    #[inline]
    fn at(&self, x: C64) -> [C64; 3] {
        let [p, dp, lp] = self.plant.eval(x);
        let [c, dc, lc] = self.ctl.eval(x);
        [c * p, dc * p + c * dp, lp + lc]
    }

    /// s = iω, or z = e^{iωT}.
    #[inline]
    fn point(&self, w: f64) -> C64 {
        match self.period {
            None => C64::new(0.0, w),
            Some(t) => C64::from_polar(1.0, w * t),
        }
    }

    #[inline]
    fn response(&self, w: f64) -> C64 {
        let x = self.point(w);
        self.ctl.value(x) * self.plant.value(x)
    }

    /// A point of the x-plane as s (rad/s).
    fn to_s(&self, x: C64) -> C64 {
        match self.period {
            None => x,
            Some(t) => x.ln() / t,
        }
    }
}

/// Analysis options.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopOptions {
    /// Sampling (None: a continuous loop).
    pub sampling: Option<Sampling>,
    /// Actuator and sensor first-order lag time constants (s; 0 for none).
    pub actuator_lag: f64,
    pub sensor_lag: f64,
}

impl LoopOptions {
    fn lags(&self) -> Vec<f64> {
        [self.actuator_lag, self.sensor_lag].into_iter().filter(|&t| t != 0.0).collect()
    }
}

/// Analyse the loop of `model` closed by `ctl` (zeros and poles in s, or in z
/// when `opts.sampling` is set).
pub fn analyse(model: &AxisModel<'_>, ctl: &Controller, opts: &LoopOptions) -> Result<LoopResult> {
    let plant = Plant::new(model, &opts.lags(), opts.sampling)?;
    if ctl.excess() >= plant.relative_degree as isize {
        return Err(CoreError::invalid(
            "controller",
            format!(
                "has {} more zeros than poles: the loop must be strictly proper (add roll-off poles)",
                ctl.excess()
            ),
        ));
    }
    let lp = Loop { plant: &plant, ctl, period: opts.sampling.map(|s| s.period) };
    let mut ol: Vec<C64> = plant.poles.clone();
    ol.extend(&ctl.poles);
    let scale = ol.iter().chain(&ctl.zeros).map(|p| lp.to_s_norm(*p)).fold(1e-300f64, f64::max);
    let scale_x = if lp.period.is_some() { 1.0 } else { scale };
    let mut poles = poles::closed_loop_poles(&ol, |x| lp.at(x), scale_x)?;
    let stable = poles.iter().all(|&p| match lp.period {
        None => p.re < 0.0,
        Some(_) => p.norm() < 1.0,
    });
    // The features of the loop: its poles and zeros, less the modes too weak to shape it.
    let weak = weak_modes(model, &plant);
    let strong = plant.coupled.iter().filter(|&&i| !weak[i]).map(|&i| plant.mode_poles[i]);
    let rest = ol.iter().skip(2 + 2 * plant.coupled.len()).chain(&ctl.zeros).copied();
    let grid = frequency_grid(&lp, strong.chain(rest), scale);
    let values: Vec<C64> = grid.iter().map(|&w| lp.response(w)).collect();
    let (gain_margins, phase_margins) = margins::crossings(&lp, &grid, &values);
    let near: Vec<f64> = gain_margins.iter().chain(&phase_margins).map(|m| m.1).collect();
    let delay_margin = if !stable {
        0.0
    } else {
        phase_margins.iter().map(|&(pm, w)| pm.to_radians().rem_euclid(2.0 * PI) / w).fold(f64::INFINITY, f64::min)
    };
    let modulus = |l: C64| (l + 1.0).norm_sqr();
    let modulus_margin = margins::minimise(&grid, &values, &near, modulus, |w| modulus(lp.response(w)));
    let disk = |l: C64| 4.0 * (l + 1.0).norm_sqr() / (C64::new(1.0, 0.0) - l).norm_sqr();
    let disk_margin =
        if stable { margins::minimise(&grid, &values, &near, disk, |w| disk(lp.response(w))) } else { (0.0, f64::NAN) };
    let modes = mode_loops(&lp, model, &weak, &grid, &values, &mut poles);
    Ok(LoopResult { stable, poles, gain_margins, phase_margins, delay_margin, modulus_margin, disk_margin, modes })
}

impl Loop<'_> {
    /// |s| of a point of the x-plane (0 for z = 0, which has no frequency).
    fn to_s_norm(&self, x: C64) -> f64 {
        if self.period.is_some() && x.norm() < 1e-300 {
            return 0.0;
        }
        self.to_s(x).norm()
    }
}

/// Cluster offsets (in units of a feature's half-width σ) around every lightly damped pole or zero.
const CLUSTER: [f64; 9] = [-6.0, -3.0, -1.5, -0.5, 0.0, 0.5, 1.5, 3.0, 6.0];
/// Points per decade of the base grid.
const PER_DECADE: f64 = 12.0;

/// A sorted frequency grid (rad/s): log-spaced over the loop's features and
/// dense around every lightly damped pole and zero; up to π/T when sampled.
fn frequency_grid(lp: &Loop<'_>, points: impl Iterator<Item = C64>, scale: f64) -> Vec<f64> {
    let features: Vec<(f64, f64)> = points
        .filter(|x| lp.period.is_none() || x.norm() > 1e-300)
        .map(|x| {
            let s = lp.to_s(x);
            (s.im.abs(), s.re.abs())
        })
        .filter(|&(w, s)| (w + s) > 1e-12 * scale)
        .collect();
    let nyquist = lp.period.map(|t| PI / t);
    let low = features.iter().map(|&(w, s)| (w * w + s * s).sqrt()).fold(f64::INFINITY, f64::min);
    let low = if low.is_finite() { low * 1e-2 } else { 1e-3 };
    let high = nyquist.unwrap_or(1e3 * scale.max(low * 1e6));
    let decades = (high / low).log10().max(1.0);
    let n = (decades * PER_DECADE).ceil() as usize;
    let mut grid: Vec<f64> = (0..=n).map(|i| low * (high / low).powf(i as f64 / n as f64)).collect();
    for &(w, s) in &features {
        if s < 0.3 * w {
            grid.extend(CLUSTER.iter().map(|c| w + c * s).filter(|&x| x > low && x < high));
        } else if w > low && w < high {
            grid.push(w);
        }
    }
    grid.sort_by(f64::total_cmp);
    grid.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * *b);
    if let Some(last) = grid.last_mut() {
        if let Some(ny) = nyquist {
            *last = ny;
        }
    }
    grid
}

/// Relative size below which a mode's resonance, k/(2ζg) (its peak over the
/// rigid response there), cannot shape the loop: such a mode gets no grid
/// cluster and no peak search, the loop is taken at its frequency.
const WEAK: f64 = 1e-4;

/// Which modes are too weakly coupled to shape the loop.
fn weak_modes(model: &AxisModel<'_>, plant: &Plant) -> Vec<bool> {
    (0..model.omega.len())
        .map(|i| model.k[i] < WEAK * 2.0 * model.damping[i] * model.rigid_gain || !plant.coupled.contains(&i))
        .collect()
}

/// Per model mode: the loop-gain peak near its (aliased) frequency, the phase
/// there, the matched closed-loop pole and the class. Modes with k at rounding level are not
/// in the loop: their open-loop poles are closed-loop poles as they are, and are
/// appended to `poles`.
fn mode_loops(
    lp: &Loop<'_>,
    model: &AxisModel<'_>,
    weak: &[bool],
    grid: &[f64],
    values: &[C64],
    poles: &mut Vec<C64>,
) -> Vec<ModeLoop> {
    let plant = lp.plant;
    let n = model.omega.len();
    let assigned = match_poles(lp, poles);
    let mut out = Vec::with_capacity(n);
    // Where the loop sees each coupled mode: a peak search stops halfway to its neighbours.
    let mut seen: Vec<f64> = plant.coupled.iter().map(|&i| lp.to_s(plant.mode_poles[i]).im.abs()).collect();
    seen.sort_by(f64::total_cmp);
    let mut which = plant.coupled.iter().zip(&assigned);
    let mut next = which.next();
    for (i, &weak) in weak.iter().enumerate().take(n) {
        let x_ol = plant.mode_poles[i];
        let s_ol = lp.to_s(x_ol);
        let (w_a, sigma) = (s_ol.im.abs(), s_ol.re.abs());
        let pole = match next {
            Some((&c, &j)) if c == i => {
                next = which.next();
                poles[j]
            }
            _ => x_ol,
        };
        let in_loop = plant.coupled.binary_search(&i).is_ok();
        if !in_loop {
            poles.extend([x_ol, x_ol.conj()]);
        }
        let (cl_frequency, cl_damping) = natural(lp, pole, plant.mode_poles_s[i].im);
        let unstable = match lp.period {
            None => pole.re >= 0.0,
            Some(_) => pole.norm() >= 1.0,
        };
        let (peak_frequency, peak_gain_db, phase_deg) = if !in_loop {
            (w_a, f64::NEG_INFINITY, f64::NAN)
        } else if weak {
            let l = lp.response(w_a.clamp(grid[0], grid[grid.len() - 1]));
            (w_a, 20.0 * l.norm().log10(), l.arg().to_degrees())
        } else {
            let below = seen[..seen.partition_point(|&w| w < w_a)].last().map_or(0.0, |&w| 0.5 * (w + w_a));
            let above = seen[seen.partition_point(|&w| w <= w_a)..].first().map_or(f64::INFINITY, |&w| 0.5 * (w + w_a));
            peak(lp, grid, values, (w_a - 4.0 * sigma).max(below), (w_a + 4.0 * sigma).min(above), w_a)
        };
        let class = if unstable {
            ModeClass::Unstable
        } else if peak_gain_db < 0.0 {
            ModeClass::Gain
        } else {
            ModeClass::Phase
        };
        out.push(ModeLoop { peak_frequency, peak_gain_db, phase_deg, class, pole, cl_frequency, cl_damping });
    }
    out
}

/// The largest |L| in [lo, hi] (around the mode's ω_a): (frequency, dB, phase deg).
/// Searched as the minimum of 1/|L|², which a resonance makes a parabola in ω
/// near its peak (|L| itself has a sharp Lorentzian top that Brent's parabolic
/// steps fit poorly).
fn peak(lp: &Loop<'_>, grid: &[f64], values: &[C64], lo: f64, hi: f64, w_a: f64) -> (f64, f64, f64) {
    let first = grid.partition_point(|&w| w < lo);
    let end = grid.partition_point(|&w| w <= hi);
    let inv = |l: C64| 1.0 / l.norm_sqr();
    let (w, v) = if first < end {
        let (mut at, mut best) = (first, f64::INFINITY);
        for (i, &l) in values.iter().enumerate().take(end).skip(first) {
            if inv(l) < best {
                (at, best) = (i, inv(l));
            }
        }
        let (a, b) = (grid[at.saturating_sub(1)].max(lo.max(grid[0])), grid[(at + 1).min(grid.len() - 1)].min(hi));
        let f = |w: f64| inv(lp.response(w));
        let (w, v) = if a < b { search::minimum(f, a, b, (grid[at], best), 1e-7) } else { (grid[at], best) };
        if v < best {
            (w, v)
        } else {
            (grid[at], best)
        }
    } else {
        let w = w_a.clamp(grid[0], grid[grid.len() - 1]);
        (w, inv(lp.response(w)))
    };
    let l = lp.response(w);
    (w, -10.0 * v.log10(), l.arg().to_degrees())
}

/// Closed-loop poles (indices into `poles`) matched to the coupled modes' open-loop
/// poles: greedily by distance (relative to |p| in s, absolute in z), each used once,
/// upper half plane only.
fn match_poles(lp: &Loop<'_>, poles: &[C64]) -> Vec<usize> {
    let plant = lp.plant;
    let m = plant.coupled.len();
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(m * poles.len());
    for (a, &i) in plant.coupled.iter().enumerate() {
        let p = plant.mode_poles[i];
        let scale = if lp.period.is_some() { 1.0 } else { p.norm() };
        for (j, &x) in poles.iter().enumerate() {
            if x.im >= 0.0 {
                pairs.push((abs(x - p) / scale, a, j));
            }
        }
    }
    pairs.sort_by(|u, v| u.0.total_cmp(&v.0));
    let mut out = vec![usize::MAX; m];
    let mut used = vec![false; poles.len()];
    for (_, a, j) in pairs {
        if out[a] == usize::MAX && !used[j] {
            out[a] = j;
            used[j] = true;
        }
    }
    // Fewer closed-loop poles in the upper half plane than modes (pairs turned
    // real): the nearest pole, shared.
    for (a, o) in out.iter_mut().enumerate() {
        if *o == usize::MAX {
            let p = plant.mode_poles[plant.coupled[a]];
            *o = (0..poles.len()).min_by(|&u, &v| (poles[u] - p).norm().total_cmp(&(poles[v] - p).norm())).unwrap_or(0);
        }
    }
    out
}

/// Natural frequency and damping of a closed-loop pole; a sampled pole is taken
/// back to the band of the mode's own frequency `w_d` (rad/s) among its aliases
/// ±ω + n·2π/T.
fn natural(lp: &Loop<'_>, x: C64, w_d: f64) -> (f64, f64) {
    let mut s = lp.to_s(x);
    if let Some(t) = lp.period {
        let band = 2.0 * PI / t;
        let (up, n) = (s.im.abs(), (w_d / band).round());
        let best = [n * band + up, n * band - up, (n + 1.0) * band - up, (n - 1.0) * band + up]
            .into_iter()
            .min_by(|a, b| (a - w_d).abs().total_cmp(&(b - w_d).abs()))
            .unwrap_or(up);
        s = C64::new(s.re, best);
    }
    let r = s.norm();
    (r, if r > 0.0 { -s.re / r } else { 1.0 })
}

/// The loop's frequency response at `w` (rad/s, > 0): L(iω), or L(e^{iωT})
/// when sampled.
pub fn response(model: &AxisModel<'_>, ctl: &Controller, opts: &LoopOptions, w: &[f64]) -> Result<Vec<C64>> {
    let plant = Plant::new(model, &opts.lags(), opts.sampling)?;
    let lp = Loop { plant: &plant, ctl, period: opts.sampling.map(|s| s.period) };
    Ok(w.iter().map(|&x| lp.response(x)).collect())
}
