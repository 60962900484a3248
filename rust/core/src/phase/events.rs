//! Closed-form signals over one constant-input interval and the search for
//! the first switching event on them (a step rule that cannot step over a root).

use super::Plant;
use crate::error::{CoreError, Result};

/// One damped oscillatory term e^{−σt}(a cos ω_d t + b sin ω_d t).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    pub a: f64,
    pub b: f64,
    pub sigma: f64,
    pub wd: f64,
}

/// A scalar closed-form signal over one constant-input interval, local time t ≥ 0:
/// S(t) = p₀ + p₁t + p₂t² + d e^{−rt} + Σ e^{−σt}(a cos ω_d t + b sin ω_d t).
/// Sensor attitudes, switching lines α + τα̇ and the PWPF lag filter output all
/// have this form.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signal {
    pub poly: [f64; 3],
    pub lag: f64,
    pub lag_rate: f64,
    pub osc: Vec<Oscillation>,
}

impl Signal {
    /// S(t).
    pub fn value(&self, t: f64) -> f64 {
        let p = &self.poly;
        let mut s = p[0] + t * (p[1] + t * p[2]) + self.lag * (-self.lag_rate * t).exp();
        for o in &self.osc {
            let (sn, cs) = (o.wd * t).sin_cos();
            s += (-o.sigma * t).exp() * (o.a * cs + o.b * sn);
        }
        s
    }

    /// S'(t).
    pub fn derivative(&self, t: f64) -> f64 {
        let p = &self.poly;
        let mut s = p[1] + 2.0 * p[2] * t - self.lag * self.lag_rate * (-self.lag_rate * t).exp();
        for o in &self.osc {
            let (sn, cs) = (o.wd * t).sin_cos();
            s += (-o.sigma * t).exp() * ((o.wd * o.b - o.sigma * o.a) * cs - (o.sigma * o.b + o.wd * o.a) * sn);
        }
        s
    }

    /// Value, slope, scale and the bounds L ≥ |S'|, M ≥ |S''| over [t, t_max],
    /// from the sums `osc` of the oscillations at t ([`Signal::oscillations`]).
    fn evaluate(&self, t: f64, t_max: f64, osc: &Eval) -> Eval {
        let p = &self.poly;
        let lag_now = if self.lag == 0.0 { 0.0 } else { self.lag * (-self.lag_rate * t).exp() };
        let lag = lag_now.abs();
        Eval {
            value: p[0] + t * (p[1] + t * p[2]) + lag_now + osc.value,
            slope: p[1] + 2.0 * p[2] * t - lag_now * self.lag_rate + osc.slope,
            scale: p[0].abs() + (p[1] * t).abs() + (p[2] * t * t).abs() + lag + osc.scale,
            d1: (p[1] + 2.0 * p[2] * t).abs().max((p[1] + 2.0 * p[2] * t_max).abs()) + lag * self.lag_rate + osc.d1,
            d2: 2.0 * p[2].abs() + lag * self.lag_rate * self.lag_rate + osc.d2,
        }
    }

    /// The oscillations' part of [`Signal::evaluate`] in one pass, from their
    /// decays and phases `trig` at t and their precomputed amplitudes and
    /// rates `amp`, `rate`.
    ///
    /// Each oscillation contributes amplitude·ω (resp. ω²) times its decay at t
    /// to the bounds; the scale is the size of the terms at t, the scale of the
    /// root tolerance.
    fn oscillations(&self, trig: &Trig, amp: &[f64], rate: &[f64]) -> Eval {
        let mut e = Eval { value: 0.0, slope: 0.0, scale: 0.0, d1: 0.0, d2: 0.0 };
        for (j, o) in self.osc.iter().enumerate() {
            let (dc, cs, sn) = (trig.decay[j], trig.cos[j], trig.sin[j]);
            e.value += dc * (o.a * cs + o.b * sn);
            e.slope += dc * ((o.wd * o.b - o.sigma * o.a) * cs - (o.sigma * o.b + o.wd * o.a) * sn);
            let size = amp[j] * dc;
            e.scale += size;
            e.d1 += size * rate[j];
            e.d2 += size * rate[j] * rate[j];
        }
        e
    }
}

/// A signal's value, slope, scale and derivative bounds at one time.
#[derive(Debug, Clone, Copy)]
struct Eval {
    value: f64,
    slope: f64,
    scale: f64,
    d1: f64,
    d2: f64,
}

impl Eval {
    /// The largest step from t that provably keeps S away from 0 (S(t) ≠ 0).
    ///
    /// With s = |S(t)|, v = −sign(S)·S'(t) (the speed towards zero), L ≥ |S'|
    /// and M ≥ |S''| over the rest of the interval, both
    /// |S(t+h)| ≥ s − Lh and |S(t+h)| ≥ s − vh − Mh²/2 hold, so no root lies
    /// in (t, t + max(s/L, h_M)) with h_M the positive root of s − vh − Mh²/2.
    fn safe_step(&self, s: f64, v: f64) -> f64 {
        let h_lin = if self.d1 > 0.0 { s / self.d1 } else { f64::INFINITY };
        let den = v + (v * v + 2.0 * self.d2 * s).sqrt();
        let h_quad = if den > 0.0 { 2.0 * s / den } else { f64::INFINITY };
        h_lin.max(h_quad)
    }
}

/// Decays e^{−σt} and phases cos, sin ω_d t of a list of oscillations at one time.
#[derive(Debug, Clone, Default)]
struct Trig {
    decay: Vec<f64>,
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl Trig {
    fn fill(&mut self, osc: &[Oscillation], t: f64) {
        let n = osc.len();
        self.decay.resize(n, 1.0);
        self.cos.resize(n, 0.0);
        self.sin.resize(n, 0.0);
        for (o, ((dc, cs), sn)) in
            osc.iter().zip(self.decay.iter_mut().zip(self.cos.iter_mut()).zip(self.sin.iter_mut()))
        {
            (*sn, *cs) = super::trig::sin_cos(o.wd * t);
            *dc = if o.sigma == 0.0 { 1.0 } else { (-o.sigma * t).exp() };
        }
    }
}

/// The oscillations of `a` are those of `b` negated, term by term (the two
/// lines ±σ − δ of a relay at rest): their sums are the negated ones.
fn mirrored(a: &[Oscillation], b: &[Oscillation]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.a == -q.a && p.b == -q.b && p.sigma == q.sigma && p.wd == q.wd)
}

/// Same frequencies and decay rates, in the same order (mirrored relay lines).
fn same_rates(a: &[Oscillation], b: &[Oscillation]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.sigma == q.sigma && p.wd == q.wd)
}

/// Width of the zero zone at the start of a search, in units of the tolerance.
const START_ZONE: f64 = 1e3;

/// Options of the event search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventOptions {
    /// A signal within `rel_tol` × its scale of zero counts as having reached it.
    pub rel_tol: f64,
    /// Iteration limit of one search (guards against a malformed signal).
    pub max_iter: usize,
}

impl Default for EventOptions {
    fn default() -> Self {
        EventOptions { rel_tol: 1e-12, max_iter: 1_000_000 }
    }
}

/// The first time in [0, t_max] at which any of the `signals` (all meant to be
/// positive while nothing happens) reaches zero, and which one.
///
/// Steps are lower bounds on the distance to the nearest root
/// (`Eval::safe_step`), so a switch is never stepped over; near a transversal root the step is
/// Newton's, so convergence is quadratic. A signal already ≤ 0 at t = 0, or at
/// zero and heading down, fires at once; one at zero heading up is left first.
///
/// # Errors
/// `NoConvergence` if `max_iter` steps do not settle the search.
pub fn first_event(signals: &[Signal], t_max: f64, opts: &EventOptions) -> Result<Option<(f64, usize)>> {
    EventSearch::default().first_event(signals, t_max, opts)
}

/// The buffers of [`first_event`], kept between searches so that a closed-loop
/// run does not allocate per switch.
#[derive(Debug, Clone, Default)]
pub struct EventSearch {
    /// Per signal: amplitudes and rates of its oscillations, and whether its
    /// phases are those of the first signal (computed once per step then).
    amps: Vec<Vec<f64>>,
    rates: Vec<Vec<f64>>,
    shared: Vec<bool>,
    /// Per signal: its oscillations are the first signal's negated.
    mirror: Vec<bool>,
    first: Trig,
    own: Trig,
}

impl EventSearch {
    /// [`first_event`] with these buffers.
    ///
    /// # Errors
    /// `NoConvergence` if `max_iter` steps do not settle the search.
    pub fn first_event(&mut self, signals: &[Signal], t_max: f64, opts: &EventOptions) -> Result<Option<(f64, usize)>> {
        // (Plain square roots: amplitudes and rates of physical signals are far from overflow.)
        let n_sig = signals.len();
        self.amps.resize_with(n_sig, Vec::new);
        self.rates.resize_with(n_sig, Vec::new);
        self.shared.clear();
        self.mirror.clear();
        for (i, s) in signals.iter().enumerate() {
            let sh = same_rates(&s.osc, &signals[0].osc);
            self.shared.push(sh);
            self.mirror.push(i > 0 && mirrored(&s.osc, &signals[0].osc));
            self.amps[i].clear();
            self.amps[i].extend(s.osc.iter().map(|o| (o.a * o.a + o.b * o.b).sqrt()));
            self.rates[i].clear();
            if !(sh && i > 0) {
                self.rates[i].extend(s.osc.iter().map(|o| o.sigma.hypot(o.wd)));
            }
        }
        let EventSearch { amps, rates, shared, mirror, first, own } = self;
        let zero = Eval { value: 0.0, slope: 0.0, scale: 0.0, d1: 0.0, d2: 0.0 };
        let mut t = 0.0;
        for _ in 0..opts.max_iter {
            let mut h = f64::INFINITY;
            let mut osc0 = zero;
            if let Some(s0) = signals.first() {
                first.fill(&s0.osc, t);
                osc0 = s0.oscillations(first, &amps[0], &rates[0]);
            }
            for (idx, sig) in signals.iter().enumerate() {
                let osc = if idx == 0 {
                    osc0
                } else if mirror[idx] {
                    Eval { value: -osc0.value, slope: -osc0.slope, ..osc0 }
                } else if shared[idx] {
                    sig.oscillations(first, &amps[idx], &rates[0])
                } else {
                    own.fill(&sig.osc, t);
                    sig.oscillations(own, &amps[idx], &rates[idx])
                };
                let ev = sig.evaluate(t, t_max, &osc);
                let (s, ds) = (ev.value, ev.slope);
                let tol = opts.rel_tol * ev.scale;
                // At the start of a search, a signal that has just been switched to
                // sits at zero up to round-off: a wider zone decides by its slope.
                let zone = if t > 0.0 { tol } else { START_ZONE * tol };
                if s <= -zone || (s.abs() <= zone && (ds <= 0.0 || t > 0.0)) {
                    return Ok(Some((t, idx)));
                }
                let step = if s.abs() <= zone {
                    // At zero and heading up (only at t = 0): step to where the lower
                    // bound s + S'h − Mh²/2 peaks.
                    if ev.d2 > 0.0 {
                        ds / ev.d2
                    } else {
                        f64::INFINITY
                    }
                } else {
                    ev.safe_step(s, -ds)
                };
                h = h.min(step);
            }
            if t >= t_max {
                return Ok(None);
            }
            t = (t + h).min(t_max);
        }
        Err(CoreError::NoConvergence { what: "switching-event search".into(), iterations: opts.max_iter })
    }
}

/// The sensor signals w_a θ_a(t) + w'_a θ̇_a(t) (one per axis, weights
/// `(w, w')` = `gains[a]`) over an interval that starts in `state` with
/// constant `torque`.
pub fn sensor_signals(plant: &Plant, state: &[f64], torque: &[f64], gains: &[(f64, f64)]) -> Vec<Signal> {
    let m = plant.axes;
    let acc = plant.rigid_accel(torque);
    let mut sigs: Vec<Signal> = (0..m)
        .map(|a| {
            let (th, om) = (state[a], state[m + a]);
            let (wp, wd) = gains[a];
            Signal {
                poly: [wp * th + wd * om, wp * om + wd * acc[a], 0.5 * wp * acc[a]],
                osc: Vec::with_capacity(plant.n_modes()),
                ..Signal::default()
            }
        })
        .collect();
    for i in 0..plant.n_modes() {
        let md = plant.mode(i);
        let s = plant.forcing(i, torque) / (md.omega * md.omega);
        let (x, v) = (state[2 * m + 2 * i], state[2 * m + 2 * i + 1]);
        let y = x - s;
        let b = (v + md.sigma * y) / md.wd;
        // d/dt of e^{−σt}(y cos + b sin) has cos coefficient v and sin coefficient −(σv + ω²y)/ω_d.
        let (ra, rb) = (v, -(md.sigma * v + md.omega * md.omega * y) / md.wd);
        for (a, sig) in sigs.iter_mut().enumerate() {
            let c = plant.output[i * m + a];
            if c == 0.0 {
                continue;
            }
            let (wp, wd) = gains[a];
            sig.poly[0] += wp * c * s;
            sig.osc.push(Oscillation {
                a: c * (wp * y + wd * ra),
                b: c * (wp * b + wd * rb),
                sigma: md.sigma,
                wd: md.wd,
            });
        }
    }
    sigs
}
