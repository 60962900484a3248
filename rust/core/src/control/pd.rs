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
