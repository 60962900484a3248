//! Closed-form signals over one constant-input interval and the search for
//! the first switching event on them (a step rule that cannot step over a root).

use super::kernel::{Coeffs, Eval, Oscillation, Rates, Trig};
use super::{Mode, Modes, Plant};
use crate::error::{CoreError, Result};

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

    /// Value, slope, curvature, scale and the bounds L ≥ |S'|, M ≥ |S''|,
    /// M₃ ≥ |S'''| over [t, t_max], from the sums `osc` of the oscillations at
    /// t ([`Coeffs::sums`]).
    fn evaluate(&self, t: f64, t_max: f64, osc: &Eval) -> Eval {
        let p = &self.poly;
        let r = self.lag_rate;
        let lag_now = if self.lag == 0.0 { 0.0 } else { self.lag * (-r * t).exp() };
        let lag = lag_now.abs();
        Eval {
            value: p[0] + t * (p[1] + t * p[2]) + lag_now + osc.value,
            slope: p[1] + 2.0 * p[2] * t - lag_now * r + osc.slope,
            curv: 2.0 * p[2] + lag_now * r * r + osc.curv,
            scale: p[0].abs() + (p[1] * t).abs() + (p[2] * t * t).abs() + lag + osc.scale,
            d1: (p[1] + 2.0 * p[2] * t).abs().max((p[1] + 2.0 * p[2] * t_max).abs()) + lag * r + osc.d1,
            d2: 2.0 * p[2].abs() + lag * r * r + osc.d2,
            d3: lag * r * r * r + osc.d3,
        }
    }
}

/// The first positive root of s − vh + ch²/2 (s > 0), ∞ if none.
fn first_root(s: f64, v: f64, c: f64) -> f64 {
    let d = v * v - 2.0 * c * s;
    if d < 0.0 {
        return f64::INFINITY;
    }
    let den = v + d.sqrt();
    if den > 0.0 {
        2.0 * s / den
    } else {
        f64::INFINITY
    }
}

impl Eval {
    /// A step from t that provably keeps S > 0, given s = S(t) > 0.
    ///
    /// With v = −S'(t) (the speed towards zero), q = S''(t), and L, M, M₃
    /// bounding |S'|, |S''|, |S'''| over the rest of the interval, each of
    /// S(t+h) ≥ s − Lh, S(t+h) ≥ s − vh − Mh²/2 and, for h ≤ H,
    /// S(t+h) ≥ s − vh + (q − M₃H/3)h²/2 (Taylor with the cubic remainder)
    /// holds, so no root lies before the first root of any of these lower
    /// bounds (the last capped at H). H is the first root of s − vh + qh²/2,
    /// so near a transversal root the step converges cubically.
    ///
    /// A bound that already reaches `enough` is returned at once (the caller
    /// takes the smallest step over the signals, capped at the end).
    fn safe_step(&self, s: f64, v: f64, enough: f64) -> f64 {
        let h_lin = if self.d1 > 0.0 { s / self.d1 } else { f64::INFINITY };
        if h_lin >= enough {
            return h_lin;
        }
        let base = h_lin.max(first_root(s, v, -self.d2));
        if base >= enough {
            return base;
        }
        let trial = first_root(s, v, self.curv);
        let cap = if trial.is_finite() { trial } else { 4.0 * base };
        if !cap.is_finite() {
            return base;
        }
        base.max(cap.min(first_root(s, v, self.curv - self.d3 * cap / 3.0)))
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
/// (`Eval::safe_step`), so a switch is never stepped over; near a transversal
/// root they come from the Taylor cubic, so convergence is cubic. A signal already ≤ 0 at t = 0, or at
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
    /// Per signal: the constants of its oscillations, their rates (unused when
    /// shared), and whether its phases are those of the first signal
    /// (computed once per step then).
    coeffs: Vec<Coeffs>,
    rates: Vec<Rates>,
    shared: Vec<bool>,
    /// Per signal: its oscillations are the first signal's negated.
    mirror: Vec<bool>,
    /// Per signal at the current time: value, bound on |S'| and zero zone.
    levels: Vec<(f64, f64, f64)>,
    first: Trig,
    own: Trig,
    /// The time of the last search's final step, where `first` holds the phases.
    last: f64,
}

/// The signal that limits a step, as evaluated at its start.
#[derive(Debug, Clone, Copy)]
struct Nearest {
    idx: usize,
    ev: Eval,
    zone: f64,
}

impl Nearest {
    /// Whether the step `h` (taken from t) provably ends on this signal's root
    /// within half its zero zone, so that the event is known without
    /// evaluating there: S(t + h) ≥ 0 by the step rule, and Taylor's cubic
    /// bound S(t + h) ≤ S + S'h + S''h²/2 + M₃h³/6. The other signals must be
    /// clearly positive at t + h (S_j − L_j h above their zone), so that the
    /// event is this signal's alone, as an evaluation there would find.
    fn lands(&self, h: f64, levels: &[(f64, f64, f64)]) -> bool {
        let ev = &self.ev;
        let upper = ev.value + h * (ev.slope + h * (0.5 * ev.curv + h * ev.d3 * (1.0 / 6.0)));
        upper <= 0.5 * self.zone
            && levels.iter().enumerate().all(|(j, &(s, d1, zone))| j == self.idx || s - d1 * h > zone)
    }
}

impl EventSearch {
    /// [`first_event`] with these buffers.
    ///
    /// # Errors
    /// `NoConvergence` if `max_iter` steps do not settle the search.
    pub fn first_event(&mut self, signals: &[Signal], t_max: f64, opts: &EventOptions) -> Result<Option<(f64, usize)>> {
        // (Plain square roots: amplitudes and rates of physical signals are far from overflow.)
        let n_sig = signals.len();
        // Grown, never shrunk: a signal's buffers are reused by the next searches.
        if self.coeffs.len() < n_sig {
            self.coeffs.resize_with(n_sig, Coeffs::default);
            self.rates.resize_with(n_sig, Rates::default);
        }
        self.shared.clear();
        self.mirror.clear();
        self.levels.clear();
        self.levels.resize(n_sig, (0.0, 0.0, 0.0));
        for (i, s) in signals.iter().enumerate() {
            let sh = i == 0 || same_rates(&s.osc, &signals[0].osc);
            let mirror = i > 0 && mirrored(&s.osc, &signals[0].osc);
            self.shared.push(sh);
            self.mirror.push(mirror);
            if !(sh && i > 0) {
                self.rates[i].set(&s.osc);
            }
            if !mirror {
                // (A mirrored signal's sums are the first's negated: no constants needed.)
                let (coeffs, rates) = (&mut self.coeffs[i], &self.rates[if sh { 0 } else { i }]);
                coeffs.set(&s.osc, rates);
            }
        }
        let EventSearch { coeffs, rates, shared, mirror, levels, first, own, last } = self;
        let zero = Eval { value: 0.0, slope: 0.0, curv: 0.0, scale: 0.0, d1: 0.0, d2: 0.0, d3: 0.0 };
        *last = f64::NAN;
        let mut t = 0.0;
        for _ in 0..opts.max_iter {
            let mut h = f64::INFINITY;
            let mut nearest = None;
            let mut osc0 = zero;
            if !signals.is_empty() {
                if last.is_nan() {
                    first.fill(&rates[0], t);
                } else {
                    first.advance(&rates[0], *last, t);
                }
                *last = t;
                osc0 = coeffs[0].sums(first, &rates[0].norm);
            }
            for (idx, sig) in signals.iter().enumerate() {
                let osc = if idx == 0 {
                    osc0
                } else if mirror[idx] {
                    Eval { value: -osc0.value, slope: -osc0.slope, curv: -osc0.curv, ..osc0 }
                } else if shared[idx] {
                    coeffs[idx].sums(first, &rates[0].norm)
                } else {
                    own.fill(&rates[idx], t);
                    coeffs[idx].sums(own, &rates[idx].norm)
                };
                let grow = rates[if shared[idx] { 0 } else { idx }].growth;
                let osc = if grow > 0.0 {
                    // A growing term's bounds over [t, t_max] are its bounds at t_max.
                    let f = (grow * (t_max - t)).exp();
                    Eval { d1: f * osc.d1, d2: f * osc.d2, d3: f * osc.d3, ..osc }
                } else {
                    osc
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
                    ev.safe_step(s, -ds, h.min(t_max - t))
                };
                levels[idx] = (s, ev.d1, zone);
                if step < h {
                    h = step;
                    nearest = Some(Nearest { idx, ev, zone });
                }
            }
            if t >= t_max {
                return Ok(None);
            }
            // A step that lands on the root ends the search without a last evaluation
            // (the same event as that evaluation would find); only the phases are needed.
            if let Some(near) = nearest.filter(|n| t > 0.0 && t + h < t_max && n.lands(h, levels)) {
                first.advance(&rates[0], t, t + h);
                t += h;
                *last = t;
                return Ok(Some((t, near.idx)));
            }
            t = (t + h).min(t_max);
        }
        Err(CoreError::NoConvergence { what: "switching-event search".into(), iterations: opts.max_iter })
    }
}

impl EventSearch {
    /// The decays e^{−σh}, cos ω_d h and sin ω_d h of the first signal's
    /// oscillations at the time h where the last search stopped, if that was h
    /// (a closed-loop step to the event reuses them instead of recomputing).
    pub fn phases_at(&self, h: f64) -> Option<(&[f64], &[f64], &[f64])> {
        (self.last == h && !self.first.cos.is_empty()).then_some((&self.first.decay, &self.first.cos, &self.first.sin))
    }
}

/// The sensor signals w_a θ_a(t) + w'_a θ̇_a(t) (one per axis, weights
/// `(w, w')` = `gains[a]`) over an interval that starts in `state` with
/// constant `torque`.
pub fn sensor_signals(plant: &Plant, state: &[f64], torque: &[f64], gains: &[(f64, f64)]) -> Vec<Signal> {
    let mut out = Vec::new();
    sensor_signals_into(plant, &plant.modes(), state, torque, gains, &mut out);
    out
}

/// [`sensor_signals`] written into `out` (m signals), reusing its buffers;
/// `modes` are the plant's [`Plant::modes`].
pub fn sensor_signals_into(
    plant: &Plant,
    modes: &Modes,
    state: &[f64],
    torque: &[f64],
    gains: &[(f64, f64)],
    out: &mut Vec<Signal>,
) {
    let m = plant.axes;
    let acc = plant.rigid_accel(torque);
    out.resize_with(m, Signal::default);
    for (a, sig) in out.iter_mut().enumerate() {
        let (th, om) = (state[a], state[m + a]);
        let (wp, wd) = gains[a];
        sig.poly = [wp * th + wd * om, wp * om + wd * acc[a], 0.5 * wp * acc[a]];
        sig.lag = 0.0;
        sig.lag_rate = 0.0;
        sig.osc.clear();
    }
    for sig in out.iter_mut() {
        sig.osc.reserve(modes.0.len());
    }
    // (Zipped slices: the loops run without bounds checks.)
    if m == 1 {
        // One axis: no loop over axes per mode.
        let (sig, (wp, wd), tq) = (&mut out[0], gains[0], torque[0]);
        let rows = plant.input.iter().zip(&plant.output);
        for ((md, (&input, &c)), xv) in modes.0.iter().zip(rows).zip(state[2..].chunks_exact(2)) {
            if c != 0.0 {
                add_mode(sig, (wp, wd), c, md, mode_terms(md, input * tq, xv[0], xv[1]));
            }
        }
        return;
    }
    let rows = plant.input.chunks_exact(m).zip(plant.output.chunks_exact(m));
    for ((md, (input, output)), xv) in modes.0.iter().zip(rows).zip(state[2 * m..].chunks_exact(2)) {
        let terms = mode_terms(md, super::forcing(input, torque), xv[0], xv[1]);
        for ((sig, &c), &gain) in out.iter_mut().zip(output).zip(gains) {
            if c != 0.0 {
                add_mode(sig, gain, c, md, terms);
            }
        }
    }
}

/// Add mode `md`, seen with output coefficient `c` through the gains `(w, w')`,
/// to `sig`: its static deflection to the constant term, its oscillation.
#[inline(always)]
fn add_mode(sig: &mut Signal, (wp, wd): (f64, f64), c: f64, md: &Mode, (s, y, b, ra, rb): (f64, f64, f64, f64, f64)) {
    sig.poly[0] += wp * c * s;
    sig.osc.push(Oscillation { a: c * (wp * y + wd * ra), b: c * (wp * b + wd * rb), sigma: md.sigma, wd: md.wd });
}

/// Of one mode with forcing b·Γ = `force` starting at (η, η̇) = (x, v): the
/// static deflection s, the cos and sin coefficients (y, b) of η − s and
/// (ra, rb) of η̇ (times e^{−σt}).
#[inline(always)]
fn mode_terms(md: &Mode, force: f64, x: f64, v: f64) -> (f64, f64, f64, f64, f64) {
    let s = force * md.inv_w2;
    let y = x - s;
    let b = (v + md.sigma * y) * md.inv_wd;
    // d/dt of e^{−σt}(y cos + b sin) has cos coefficient v and sin coefficient −(σv + ω²y)/ω_d.
    (s, y, b, v, -(md.sigma * v + md.w2 * y) * md.inv_wd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// The cubic safe step never passes a root: densely sampled, every signal
        /// stays positive before the event found (a random sum of a drift and
        /// damped oscillations, some nearly grazing zero).
        #[test]
        fn no_root_is_stepped_over(
            p0 in 0.05f64..1.0, p1 in -0.5f64..0.2, p2 in -0.05f64..0.05,
            terms in proptest::collection::vec((-0.3f64..0.3, -0.3f64..0.3, 0.0f64..0.2, 0.1f64..8.0), 1..6),
            lag in -0.2f64..0.2, lag_rate in 0.1f64..3.0,
        ) {
            let osc = terms.iter().map(|&(a, b, sigma, wd)| Oscillation { a, b, sigma, wd }).collect();
            // level ± X(t), both positive at t = 0: the two lines of a relay at rest.
            let level = p0 + lag.abs() + terms.iter().map(|t| t.0.abs()).sum::<f64>();
            let sig = Signal { poly: [level, p1, p2], lag, lag_rate, osc };
            let mirror = mirrored_line(&sig);
            let t_max = 30.0;
            let found = first_event(&[sig.clone(), mirror.clone()], t_max, &EventOptions::default()).unwrap();
            let end = found.map_or(t_max, |(t, _)| t);
            let n = 30_000;
            for j in 0..n {
                let t = end * j as f64 / n as f64;
                let tol = 1e-9 * (1.0 + sig.value(t).abs());
                prop_assert!(sig.value(t) > -tol && mirror.value(t) > -tol, "root before {end} at {t}");
            }
            if let Some((t, i)) = found {
                let s = if i == 0 { &sig } else { &mirror };
                prop_assert!(s.value(t).abs() <= 1e-9, "S({t}) = {}", s.value(t));
            }
        }
    }

    /// A search that ends by landing on the root (no evaluation there) leaves
    /// the phases of the event time, as a step to it needs, and the event is
    /// on the zero zone.
    #[test]
    fn a_landing_search_leaves_the_phases_of_the_event() {
        let osc = vec![
            Oscillation { a: 3e-4, b: -1e-4, sigma: 0.0, wd: 0.7 },
            Oscillation { a: -2e-4, b: 2e-4, sigma: 0.0, wd: 2.9 },
        ];
        let sig = Signal { poly: [1.5e-3, -2e-3, 1e-4], osc, ..Signal::default() };
        let mirror = mirrored_line(&sig);
        let mut search = EventSearch::default();
        let (t, idx) = search.first_event(&[sig.clone(), mirror], 10.0, &EventOptions::default()).unwrap().unwrap();
        assert_eq!(idx, 0);
        let scale = 1.5e-3 + 2e-3 * t + 1e-4 * t * t + 3e-4f64.hypot(1e-4) + 2e-4f64.hypot(2e-4);
        assert!(sig.value(t).abs() <= 1e-12 * scale, "S({t}) = {}", sig.value(t));
        let (decay, cos, sin) = search.phases_at(t).expect("phases at the event");
        for (j, o) in sig.osc.iter().enumerate() {
            let (s, c) = (o.wd * t).sin_cos();
            assert_eq!(decay[j], 1.0);
            assert!((cos[j] - c).abs() <= 1e-15 && (sin[j] - s).abs() <= 1e-15);
        }
    }

    /// p₀ − (S − p₀): the other line of a relay (mirrored oscillations).
    fn mirrored_line(s: &Signal) -> Signal {
        let mut m = s.clone();
        m.poly = [s.poly[0], -s.poly[1], -s.poly[2]];
        m.lag = -s.lag;
        for o in &mut m.osc {
            o.a = -o.a;
            o.b = -o.b;
        }
        m
    }
}
