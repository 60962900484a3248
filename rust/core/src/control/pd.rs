//! The PD law of one axis in closed loop: Γ = −(k_p θ + k_d θ̇), saturated at
//! ±Γ_max, with a reaction wheel that stores h = −∫Γ dt and can hold no more
//! than ±H.
//!
//! The run is a sequence of arcs, each a closed form: *linear* (the loop of
//! [`LinearLoop`]), *saturated* (Γ = ±Γ_max, the open-loop closed form of the
//! plant) and *blocked* (the wheel is full, Γ = 0). Their ends, where the
//! demand reaches ±Γ_max or comes back, and where the wheel fills, are the
//! first events of the arc's [`Signal`]s, found by the same search as the
//! relay's switches.

use super::linear_loop::{Amplitudes, LinearLoop};
use super::{positive, RunOptions};
use crate::error::{CoreError, Result};
use crate::phase::{sensor_signals, EventSearch, Plant, Signal};

/// Most arc changes of one run: a PD loop that changes arcs more often chatters.
pub const MAX_ARC_CHANGES: usize = 1_000_000;

/// Relative margin of the wheel levels of a linear arc: an arc that resumes at
/// a full wheel then starts off its level instead of tangent to it.
const WHEEL_MARGIN: f64 = 1e-9;

/// Relative turn of the demand (of its scale) that ends a blocked arc, so that
/// the new linear arc starts moving away from the full wheel, not tangent to it.
const RESUME: f64 = 1e-9;

/// The PD law of one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdLaw {
    /// k_p > 0 (N·m/rad).
    pub kp: f64,
    /// k_d ≥ 0 (N·m·s/rad).
    pub kd: f64,
    /// Γ_max > 0 (N·m), +∞ for none.
    pub torque_limit: f64,
    /// H > 0 (N·m·s), +∞ for no wheel limit.
    pub momentum_limit: f64,
}

impl PdLaw {
    /// Check the gains and limits.
    ///
    /// # Errors
    /// `InvalidParameter` naming the field and its admissible range.
    pub fn check(&self) -> Result<()> {
        positive("kp", self.kp)?;
        if !(self.kd.is_finite() && self.kd >= 0.0) {
            return Err(CoreError::invalid("kd", format!("must be finite and ≥ 0, got {}", self.kd)));
        }
        for (path, v) in [("torque_limit", self.torque_limit), ("momentum_limit", self.momentum_limit)] {
            if !(v > 0.0) {
                return Err(CoreError::invalid(path, format!("must be > 0 (inf for no limit), got {v}")));
            }
        }
        Ok(())
    }
}

/// The kind of an arc.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arc {
    /// Γ = −(k_p θ + k_d θ̇) within the limits.
    Linear,
    /// Γ = sign·Γ_max (sign ±1).
    Saturated(i8),
    /// The wheel is full at sign·H (sign ±1): Γ = 0.
    Blocked(i8),
}

/// What starts next: a given arc, or the one the demand asks for (at the start
/// of a run and when a full wheel can take torque again).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Next {
    Demand,
    Arc(Arc),
}

/// Where a PD run stands between two arcs: everything it carries from one arc
/// to the next, so that a run continued from a carry is the same, to the bit,
/// as one that never stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct PdCarry {
    /// Time reached (s).
    pub t: f64,
    /// State at `t`.
    pub state: Vec<f64>,
    /// Wheel momentum h (N·m·s).
    pub wheel: f64,
    pub next: Next,
    /// Work ∫Γ θ̇ dt (J) and impulse ∫|Γ| dt (N·m·s) so far.
    pub work: f64,
    pub impulse: f64,
    /// Arc changes so far.
    pub changes: usize,
}

impl PdCarry {
    /// The start of a run from `x0` at t = 0, the wheel empty.
    ///
    /// # Errors
    /// `InvalidParameter` for a state of the wrong length or a non-finite value.
    pub fn start(plant: &Plant, x0: &[f64]) -> Result<PdCarry> {
        if x0.len() != plant.state_len() || x0.iter().any(|v| !v.is_finite()) {
            return Err(CoreError::invalid("x0", format!("must be {} finite values", plant.state_len())));
        }
        Ok(PdCarry { t: 0.0, state: x0.to_vec(), wheel: 0.0, next: Next::Demand, work: 0.0, impulse: 0.0, changes: 0 })
    }
}

/// One span of a PD run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PdSpan {
    /// Arc boundaries from the carry's time on (n_arc + 1 values, s).
    pub bounds: Vec<f64>,
    /// Torque of every saturated arc (N·m), 0 on the others.
    pub torques: Vec<f64>,
    /// Times of the arc changes (s).
    pub switches: Vec<f64>,
    /// Full states at the leading sample times that fall in the span, row-major.
    pub samples: Vec<f64>,
    /// Torque (N·m) and work since t = 0 (J) at those samples.
    pub torque: Vec<f64>,
    pub work: Vec<f64>,
}

/// An arc's closed form from its start.
enum Form {
    Linear(Amplitudes),
    Constant(f64),
}

/// The event signals of an arc (positive while it lasts) and what follows each.
struct Events {
    signals: Vec<Signal>,
    next: Vec<Next>,
}

impl Events {
    /// `sign·s + level` > 0, kept when the level is finite (no limit: no event).
    fn push(&mut self, s: &Signal, sign: f64, level: f64, next: Next) {
        if !level.is_finite() {
            return;
        }
        let mut out = s.clone();
        out.poly = s.poly.map(|p| sign * p);
        out.poly[0] += level;
        out.lag *= sign;
        out.osc.iter_mut().for_each(|o| (o.a, o.b) = (sign * o.a, sign * o.b));
        self.signals.push(out);
        self.next.push(next);
    }
}

/// |S(0)| + its terms' amplitudes: the scale of a signal at its start.
fn scale(s: &Signal) -> f64 {
    s.poly[0].abs() + s.lag.abs() + s.osc.iter().map(|o| o.a.hypot(o.b)).sum::<f64>()
}

/// Continue a PD run (one axis) from `carry` for at most `max_arcs` arcs or up
/// to `t_end`, updating `carry`; the full states, torque and work at the
/// leading times of the sorted `t_eval` (≥ `carry.t`) that the span covers
/// (before its last boundary, or up to `t_end` once reached) are sampled on
/// the way, from the closed form of their arc.
///
/// # Errors
/// `InvalidParameter` for a bad law, plant (not one axis), carry, horizon or
/// `t_eval`, or gains too stiff for double precision (see [`LinearLoop::new`]);
/// `NoConvergence` when an event search does not settle or the arcs chatter.
pub fn run_span(
    plant: &Plant,
    law: &PdLaw,
    carry: &mut PdCarry,
    t_end: f64,
    opts: &RunOptions,
    max_arcs: usize,
    t_eval: &[f64],
) -> Result<PdSpan> {
    if plant.axes != 1 {
        return Err(CoreError::invalid(
            "law",
            "PD runs on a single-axis model; for three axes use Sampled with a PD callable",
        ));
    }
    law.check()?;
    positive("t_end", t_end)?;
    if carry.state.len() != plant.state_len() || carry.state.iter().any(|v| !v.is_finite()) || !carry.t.is_finite() {
        return Err(CoreError::invalid(
            "carry",
            format!("needs a finite t and {} finite state values", plant.state_len()),
        ));
    }
    if max_arcs == 0 {
        return Err(CoreError::invalid("max_segments", "must be ≥ 1"));
    }
    if t_eval.iter().any(|t| !(t.is_finite() && *t >= carry.t && *t <= t_end)) || t_eval.windows(2).any(|w| w[1] < w[0])
    {
        return Err(CoreError::invalid("t_eval", format!("must be sorted within [{}, {t_end}] s", carry.t)));
    }
    let lin = LinearLoop::new(plant, law.kp, law.kd)?;
    let (lim, hmax) = (law.torque_limit, law.momentum_limit);
    let mut search = EventSearch::default();
    let mut out = PdSpan { bounds: vec![carry.t], ..PdSpan::default() };
    let width = plant.state_len();
    let mut scratch = vec![0.0; width];
    let mut next = 0;
    let mut arcs = 0;
    while carry.t < t_end && arcs < max_arcs {
        let arc = match carry.next {
            Next::Arc(a) => a,
            Next::Demand => {
                let demand = lin.torque(&carry.state);
                if demand.abs() > lim {
                    Arc::Saturated(if demand > 0.0 { 1 } else { -1 })
                } else {
                    Arc::Linear
                }
            }
        };
        let h = carry.wheel;
        let mut ev = Events { signals: Vec::with_capacity(4), next: Vec::with_capacity(4) };
        let form = match arc {
            Arc::Linear => {
                let amp = lin.amplitudes(&carry.state);
                let demand = lin.torque_signal(&amp);
                let wheel = lin.wheel_signal(h, &amp, t_end);
                let full = hmax * (1.0 + WHEEL_MARGIN);
                ev.push(&demand, -1.0, lim, Next::Arc(Arc::Saturated(1)));
                ev.push(&demand, 1.0, lim, Next::Arc(Arc::Saturated(-1)));
                ev.push(&wheel, -1.0, full, Next::Arc(Arc::Blocked(1)));
                ev.push(&wheel, 1.0, full, Next::Arc(Arc::Blocked(-1)));
                Form::Linear(amp)
            }
            Arc::Saturated(s) | Arc::Blocked(s) => {
                let tq = if let Arc::Saturated(_) = arc { f64::from(s) * lim } else { 0.0 };
                let demand = sensor_signals(plant, &carry.state, &[tq], &[(-law.kp, -law.kd)]).remove(0);
                let wheel = Signal { poly: [h, -tq, 0.0], ..Signal::default() };
                match arc {
                    // Γ > 0 empties the wheel towards −H (ḣ = −Γ), Γ < 0 fills it towards +H.
                    Arc::Saturated(1) => {
                        ev.push(&demand, 1.0, -lim, Next::Arc(Arc::Linear));
                        ev.push(&wheel, 1.0, hmax, Next::Arc(Arc::Blocked(-1)));
                    }
                    Arc::Saturated(_) => {
                        ev.push(&demand, -1.0, -lim, Next::Arc(Arc::Linear));
                        ev.push(&wheel, -1.0, hmax, Next::Arc(Arc::Blocked(1)));
                    }
                    // Full at +H (a demand < 0 would fill it more) or −H: resume when the
                    // demand has turned by a hair.
                    _ => ev.push(&demand, -f64::from(s), RESUME * scale(&demand), Next::Demand),
                }
                Form::Constant(tq)
            }
        };
        let horizon = t_end - carry.t;
        let event = search.first_event(&ev.signals, horizon, &opts.events)?;
        let dt = event.map_or(horizon, |(h, _)| h);
        let t_next = if event.is_none() { t_end } else { carry.t + dt };
        let z0 = carry.state.clone();
        let att0 = plant.sensor(&z0).0[0];
        // Samples of this arc: before its end, or up to t_end at the last one.
        while next < t_eval.len() && (t_eval[next] < t_next || t_next == t_end) {
            let tau = t_eval[next] - carry.t;
            let (torque, work) = arc_at(plant, &lin, &form, &z0, att0, tau, &mut scratch);
            out.samples.extend_from_slice(&scratch);
            out.torque.push(torque);
            out.work.push(carry.work + work);
            next += 1;
        }
        let (_, work) = arc_at(plant, &lin, &form, &z0, att0, dt, &mut scratch);
        carry.state.copy_from_slice(&scratch);
        carry.work += work;
        match &form {
            Form::Linear(amp) => {
                carry.wheel -= lin.torque_integral(amp, dt);
                carry.impulse += lin.impulse(amp, dt);
                out.torques.push(0.0);
            }
            Form::Constant(tq) => {
                carry.wheel -= tq * dt;
                carry.impulse += tq.abs() * dt;
                out.torques.push(*tq);
            }
        }
        carry.t = t_next;
        out.bounds.push(t_next);
        arcs += 1;
        if let Some((_, idx)) = event {
            out.switches.push(t_next);
            carry.next = ev.next[idx];
            carry.changes += 1;
            if carry.changes > MAX_ARC_CHANGES {
                return Err(CoreError::NoConvergence {
                    what: format!("PD arcs chatter (more than {MAX_ARC_CHANGES} arc changes)"),
                    iterations: carry.changes,
                });
            }
        }
    }
    crate::phase::check_overflow(carry.state.iter().chain(&out.samples).chain(&out.work))?;
    Ok(out)
}

/// The state (into `out`), torque and work since the arc's start at local time `tau`.
fn arc_at(
    plant: &Plant,
    lin: &LinearLoop,
    form: &Form,
    z0: &[f64],
    att0: f64,
    tau: f64,
    out: &mut [f64],
) -> (f64, f64) {
    match form {
        Form::Linear(amp) => {
            let work = lin.at(z0, amp, tau, out);
            (lin.torque(out), work)
        }
        Form::Constant(tq) => {
            out.copy_from_slice(z0);
            plant.step(out, &[*tq], tau);
            (*tq, tq * (plant.sensor(out).0[0] - att0))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const J: f64 = 400.0;

    fn rigid() -> Plant {
        Plant::new(1, vec![1.0 / J], vec![], vec![], vec![], vec![]).unwrap()
    }

    fn run(plant: &Plant, law: PdLaw, x0: &[f64], t_end: f64, t_eval: &[f64]) -> (PdSpan, PdCarry) {
        let mut carry = PdCarry::start(plant, x0).unwrap();
        let span = run_span(plant, &law, &mut carry, t_end, &RunOptions::default(), usize::MAX, t_eval).unwrap();
        (span, carry)
    }

    /// A rigid body under an unsaturated, underdamped PD (ω² = k_p/J, 2ζω = k_d/J):
    /// θ = θ₀ e^{−ζωt}(cos ω_d t + (ζω/ω_d) sin ω_d t); the work is the kinetic
    /// energy given.
    #[test]
    fn a_rigid_linear_loop_is_the_damped_oscillator() {
        let (kp, kd, th0) = (4.0, 16.0, 0.02);
        let (w, zeta) = ((kp / J).sqrt(), kd / J / (2.0 * (kp / J).sqrt()));
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let law = PdLaw { kp, kd, torque_limit: f64::INFINITY, momentum_limit: f64::INFINITY };
        let times: Vec<f64> = (0..=40).map(|k| k as f64 * 2.5).collect();
        let (span, carry) = run(&rigid(), law, &[th0, 0.0], 100.0, &times);
        assert_eq!(span.bounds, vec![0.0, 100.0]);
        for (j, &t) in times.iter().enumerate() {
            let want = (-zeta * w * t).exp() * th0 * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
            assert!((span.samples[2 * j] - want).abs() <= 1e-14, "θ({t}) = {} vs {want}", span.samples[2 * j]);
            let (th, om) = (span.samples[2 * j], span.samples[2 * j + 1]);
            // Work of the torque = change of kinetic energy ½Jθ̇² (it starts at rest).
            assert!((span.work[j] - 0.5 * J * om * om).abs() <= 1e-15, "work({t})");
            assert!((span.torque[j] + kp * th + kd * om).abs() <= 1e-15);
        }
        // The torque integral: the wheel holds what the body gained, h = −Jθ̇.
        assert!((carry.wheel + J * carry.state[1]).abs() <= 1e-14);
    }

    /// A rigid body far out saturates at once (Γ = −Γ_max) and leaves saturation
    /// where −k_p θ − k_d θ̇ = −Γ_max on θ = θ₀ − ½aT², θ̇ = −aT (a = Γ_max/J).
    #[test]
    fn saturation_ends_where_the_demand_comes_back_to_the_limit() {
        let (kp, kd, lim, th0) = (4.0, 40.0, 0.01, 0.05);
        let law = PdLaw { kp, kd, torque_limit: lim, momentum_limit: f64::INFINITY };
        let (span, _) = run(&rigid(), law, &[th0, 0.0], 60.0, &[]);
        let a = lim / J;
        // kp(θ₀ − ½aT²) − kd·aT = lim: ½kp a T² + kd a T − (kp θ₀ − lim) = 0.
        let (qa, qb, qc) = (0.5 * kp * a, kd * a, -(kp * th0 - lim));
        let t = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!((span.switches[0] - t).abs() <= 1e-9 * t, "{} vs {t}", span.switches[0]);
        assert_eq!(span.torques[0], -lim);
    }

    /// Saturated at −Γ_max the wheel fills at Γ_max per second and blocks at H:
    /// the torque stops (Γ = 0) at t = H/Γ_max, and the wheel never passes H.
    #[test]
    fn a_full_wheel_blocks_the_torque() {
        let (lim, h) = (0.01, 0.05);
        let law = PdLaw { kp: 4.0, kd: 40.0, torque_limit: lim, momentum_limit: h };
        let times: Vec<f64> = (0..=600).map(|k| k as f64 * 0.1).collect();
        let (span, carry) = run(&rigid(), law, &[0.05, 0.0], 60.0, &times);
        assert!((span.switches[0] - h / lim).abs() <= 1e-9 * h / lim, "{:?}", span.switches);
        assert_eq!(&span.torques[..2], &[-lim, 0.0]);
        assert!(carry.wheel <= h * (1.0 + 1e-9));
        let mut blocked = times.iter().zip(&span.torque).filter(|(t, _)| **t > h / lim && **t < span.bounds[2]);
        assert!(blocked.clone().count() > 0 && blocked.all(|(_, tq)| *tq == 0.0));
    }

    /// A three-axis plant and bad laws are refused with the field named.
    #[test]
    fn bad_inputs_name_the_field() {
        let p3 = Plant::new(3, vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], vec![], vec![], vec![], vec![]);
        let law = PdLaw { kp: 1.0, kd: 1.0, torque_limit: 1.0, momentum_limit: f64::INFINITY };
        let p3 = p3.unwrap();
        let mut c = PdCarry::start(&p3, &[0.0; 6]).unwrap();
        let err = run_span(&p3, &law, &mut c, 1.0, &RunOptions::default(), 1, &[]).unwrap_err();
        assert!(err.to_string().contains("single-axis"));
        for (bad, path) in [
            (PdLaw { kp: 0.0, ..law }, "kp"),
            (PdLaw { kd: f64::NAN, ..law }, "kd"),
            (PdLaw { torque_limit: -1.0, ..law }, "torque_limit"),
            (PdLaw { momentum_limit: f64::NAN, ..law }, "momentum_limit"),
        ] {
            assert!(bad.check().unwrap_err().to_string().contains(path), "{path}");
        }
    }
}
