//! Native on-off control laws run in closed loop on a [`Plant`], switching at the
//! exact state-dependent instants, and batched runs over many plants.
//!
//! - **Relay** (Schmitt trigger on the switching line σ = θ + τθ̇): off → fires
//!   −sign(σ)·Γ_max when |σ| reaches the dead band δ; on → stops when σ comes
//!   back to ±(δ − h); never stops before the minimum on-time.
//! - **PWPF** (pulse-width pulse-frequency modulator): command
//!   r = −(k_p θ + k_d θ̇)/Γ_max, lag filter τ_m ẏ = K_m (r − u) − y, Schmitt
//!   trigger on y: fires u = ±1 when |y| reaches U_on, stops when it falls back
//!   to U_off.
//!
//! - **PD** (continuous, [`pd`]): Γ = −(k_p θ + k_d θ̇) saturated at ±Γ_max,
//!   with a reaction wheel momentum limit; its arcs (linear, saturated, wheel
//!   full) end at events of the same kind.
//!
//! Between switches the torque is constant (the PD's linear arcs: a closed-form
//! loop), so the sensor and the filter output are closed-form [`Signal`]s and
//! [`first_event`](crate::phase::first_event) finds the next switch without
//! stepping over it.

mod linear_loop;
pub mod pd;

use crate::description::Description;
use crate::error::{CoreError, Result};
use crate::modal::{AxisModel, ModalOptions, ModalSolution};
use crate::phase::{sample, sensor_signals_into, EventOptions, EventSearch, Oscillation, Plant, Signal};
use crate::portrait::{Grid, PortraitOptions, Sweep, Target};
use rayon::prelude::*;

/// The law of one control axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisLaw {
    /// Thrusters with a switching line, dead band, hysteresis and minimum on-time.
    Relay { torque: f64, deadband: f64, hysteresis: f64, lead: f64, min_on: f64 },
    /// PWPF modulator driving the same thrusters.
    Pwpf { torque: f64, kp: f64, kd: f64, gain: f64, time_constant: f64, on: f64, off: f64 },
}

fn positive(path: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CoreError::invalid(path, format!("must be finite and > 0, got {v}")))
    }
}

fn non_negative(path: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(CoreError::invalid(path, format!("must be finite and ≥ 0, got {v}")))
    }
}

impl AxisLaw {
    /// Check the law's parameters.
    ///
    /// # Errors
    /// `InvalidParameter` naming the field and its admissible range.
    pub fn check(&self) -> Result<()> {
        match *self {
            AxisLaw::Relay { torque, deadband, hysteresis, lead, min_on } => {
                positive("torque", torque)?;
                positive("deadband", deadband)?;
                non_negative("hysteresis", hysteresis)?;
                non_negative("lead", lead)?;
                non_negative("min_on", min_on)?;
                if hysteresis > deadband {
                    return Err(CoreError::invalid(
                        "hysteresis",
                        format!(
                            "must be ≤ deadband ({deadband}) so the thrusters stop on the same side, got {hysteresis}"
                        ),
                    ));
                }
            }
            AxisLaw::Pwpf { torque, kp, kd, gain, time_constant, on, off } => {
                positive("torque", torque)?;
                positive("gain", gain)?;
                positive("time_constant", time_constant)?;
                positive("on", on)?;
                non_negative("off", off)?;
                for (p, v) in [("kp", kp), ("kd", kd)] {
                    if !v.is_finite() {
                        return Err(CoreError::invalid(p, "must be finite"));
                    }
                }
                if off >= on {
                    return Err(CoreError::invalid("off", format!("must be < on ({on}), got {off}")));
                }
            }
        }
        Ok(())
    }

    fn torque(&self) -> f64 {
        match *self {
            AxisLaw::Relay { torque, .. } | AxisLaw::Pwpf { torque, .. } => torque,
        }
    }
}

/// A thruster switch: at `time` (s) axis `axis` changes to `state` ∈ {−1, 0, 1}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Switch {
    pub time: f64,
    pub axis: usize,
    pub state: i8,
}

/// The closed-loop run: segments of constant torque and the switches between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Segment boundaries, 0 … t_end (n_seg + 1 values, s).
    pub bounds: Vec<f64>,
    /// Torque of every segment, n_seg × m row-major (N·m).
    pub torques: Vec<f64>,
    pub switches: Vec<Switch>,
    /// State at t_end.
    pub state: Vec<f64>,
    /// PWPF filter outputs at t_end (0 for relay axes).
    pub filter: Vec<f64>,
}

/// Options of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    pub events: EventOptions,
    /// More switches than this is a chattering law (no hysteresis nor minimum on-time).
    pub max_switches: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { events: EventOptions::default(), max_switches: 1_000_000 }
    }
}

/// The PWPF filter output over an interval: τ ẏ + y = x(t) with x a [`Signal`]
/// without lag term, y(0) = y0. Each term maps to its forced response
/// (1 → 1, t → t − τ, t² → t² − 2τt + 2τ², e^{λt} → e^{λt}/(1 + λτ)) and the
/// free response (y0 − y_p(0)) e^{−t/τ} takes up the initial value.
fn filter_signal(x: &Signal, y0: f64, tau: f64) -> Signal {
    let p = x.poly;
    let poly = [p[0] - tau * p[1] + 2.0 * tau * tau * p[2], p[1] - 2.0 * tau * p[2], p[2]];
    let osc: Vec<Oscillation> = x
        .osc
        .iter()
        .map(|o| {
            // (a − ib) / ((1 − στ) + iω_dτ), back to cos/sin coefficients.
            let (re, im) = (1.0 - o.sigma * tau, o.wd * tau);
            let n = re * re + im * im;
            Oscillation { a: (o.a * re - o.b * im) / n, b: (o.a * im + o.b * re) / n, sigma: o.sigma, wd: o.wd }
        })
        .collect();
    let start: f64 = poly[0] + osc.iter().map(|o| o.a).sum::<f64>();
    Signal { poly, lag: y0 - start, lag_rate: 1.0 / tau, osc }
}

/// What a candidate event does: axis `axis` goes to `state`.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    axis: usize,
    state: i8,
}

/// Where a closed-loop run stands between two of its segments: everything the
/// loop carries from one segment to the next, so that a run continued from a
/// carry (see [`run_span`]) is the same, to the bit, as a run that never stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct Carry {
    /// Time reached (s).
    pub t: f64,
    /// State at `t`.
    pub state: Vec<f64>,
    /// Thruster state of every axis ∈ {−1, 0, 1}.
    pub thrust: Vec<i8>,
    /// Time of every axis's last switch (s).
    pub since: Vec<f64>,
    /// PWPF filter outputs at `t` (0 for relay axes).
    pub filter: Vec<f64>,
    /// Switches so far (the chattering guard counts over the whole run).
    pub switches: usize,
}

impl Carry {
    /// The start of a run from `x0` at t = 0, thrusters off.
    ///
    /// # Errors
    /// `InvalidParameter` for a state of the wrong length or a non-finite value.
    pub fn start(plant: &Plant, x0: &[f64]) -> Result<Carry> {
        if x0.len() != plant.state_len() || x0.iter().any(|v| !v.is_finite()) {
            return Err(CoreError::invalid("x0", format!("must be {} finite values", plant.state_len())));
        }
        let m = plant.axes;
        Ok(Carry {
            t: 0.0,
            state: x0.to_vec(),
            thrust: vec![0; m],
            since: vec![0.0; m],
            filter: vec![0.0; m],
            switches: 0,
        })
    }

    fn check(&self, plant: &Plant) -> Result<()> {
        let m = plant.axes;
        if self.state.len() != plant.state_len() || self.state.iter().any(|v| !v.is_finite()) {
            return Err(CoreError::invalid("carry.state", format!("must be {} finite values", plant.state_len())));
        }
        if self.thrust.len() != m || self.thrust.iter().any(|u| !(-1..=1).contains(u)) {
            return Err(CoreError::invalid("carry.thrust", format!("must be {m} values in {{-1, 0, 1}}")));
        }
        let finite = self.since.iter().chain(&self.filter).all(|v| v.is_finite());
        if self.since.len() != m || self.filter.len() != m || !finite || !self.t.is_finite() || self.t < 0.0 {
            return Err(CoreError::invalid("carry", format!("since and filter need {m} finite values and t ≥ 0")));
        }
        Ok(())
    }
}

/// One span of a closed-loop run: its segments, switches, and the states at
/// the sample times it covers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Span {
    /// Segment boundaries from the carry's time on (n_seg + 1 values, s).
    pub bounds: Vec<f64>,
    /// Torque of every segment, n_seg × m row-major (N·m).
    pub torques: Vec<f64>,
    pub switches: Vec<Switch>,
    /// Sensor attitude at every boundary, (n_seg + 1) × m row-major (rad).
    pub attitude: Vec<f64>,
    /// Full states at the leading sample times that fall in the span, row-major.
    pub samples: Vec<f64>,
}

/// Run the laws (one per axis) in closed loop from `x0` over [0, t_end].
///
/// # Errors
/// `InvalidParameter` for bad laws, state or horizon; `NoConvergence` when an
/// event search does not settle or the law chatters past `max_switches`.
pub fn run(plant: &Plant, laws: &[AxisLaw], x0: &[f64], t_end: f64, opts: &RunOptions) -> Result<Run> {
    let mut carry = Carry::start(plant, x0)?;
    let span = run_span(plant, laws, &mut carry, t_end, opts, usize::MAX, &[])?;
    Ok(Run {
        bounds: span.bounds,
        torques: span.torques,
        switches: span.switches,
        state: carry.state,
        filter: carry.filter,
    })
}

/// Continue a closed-loop run from `carry` for at most `max_segments`
/// segments or up to `t_end`, updating `carry`; the full states at the
/// leading times of the sorted `t_eval` (≥ `carry.t`) that the span covers
/// (before its last boundary, or up to `t_end` once reached) are sampled on
/// the way, from the closed form of their segment.
///
/// Spans chained through their carry give the same run, bit for bit, as one
/// span: the loop carries nothing else from one segment to the next.
///
/// # Errors
/// As [`run`]; `InvalidParameter` for a bad carry, `max_segments` = 0 or `t_eval`
/// unsorted or outside [carry.t, t_end].
pub fn run_span(
    plant: &Plant,
    laws: &[AxisLaw],
    carry: &mut Carry,
    t_end: f64,
    opts: &RunOptions,
    max_segments: usize,
    t_eval: &[f64],
) -> Result<Span> {
    let m = plant.axes;
    if laws.len() != m {
        return Err(CoreError::invalid("law", format!("needs one law per axis ({m}), got {}", laws.len())));
    }
    laws.iter().try_for_each(AxisLaw::check)?;
    positive("t_end", t_end)?;
    carry.check(plant)?;
    if max_segments == 0 {
        return Err(CoreError::invalid("max_segments", "must be ≥ 1"));
    }
    if t_eval.iter().any(|t| !(t.is_finite() && *t >= carry.t && *t <= t_end)) || t_eval.windows(2).any(|w| w[1] < w[0])
    {
        return Err(CoreError::invalid("t_eval", format!("must be sorted within [{}, {t_end}] s", carry.t)));
    }
    let Carry { t, state, thrust: u, since, filter, switches: n_switches } = carry;
    let mut search = EventSearch::default();
    let mut out = Span { bounds: vec![*t], ..Span::default() };
    plant.push_attitude(state, &mut out.attitude);
    let gains: Vec<(f64, f64)> = laws
        .iter()
        .map(|l| match *l {
            AxisLaw::Relay { lead, .. } => (1.0, lead),
            AxisLaw::Pwpf { torque, kp, kd, gain, .. } => (-gain * kp / torque, -gain * kd / torque),
        })
        .collect();
    let mut torque = vec![0.0; m];
    // Buffers reused from segment to segment: the sensors, and the event signals
    // (the first `used` of `signals`).
    let mut sensors: Vec<Signal> = Vec::new();
    let mut signals: Vec<Signal> = Vec::new();
    let mut cands: Vec<Candidate> = Vec::new();
    let mut filters: Vec<Option<Signal>> = vec![None; m];
    let mut scratch = vec![0.0; state.len()];
    let modes = plant.modes();
    let mut next = 0;
    let mut segments = 0;
    while *t < t_end && segments < max_segments {
        for (a, tq) in torque.iter_mut().enumerate() {
            *tq = f64::from(u[a]) * laws[a].torque();
        }
        sensor_signals_into(plant, &modes, state, &torque, &gains, &mut sensors);
        let mut horizon = t_end - *t;
        let mut used = 0;
        cands.clear();
        filters.iter_mut().for_each(|f| *f = None);
        for (a, (law, sigma)) in laws.iter().zip(&sensors).enumerate() {
            let mut push = |s: &Signal, sign: f64, level: f64, state: i8| {
                if signals.len() == used {
                    signals.push(Signal::default());
                }
                shift_into(&mut signals[used], s, sign, level);
                used += 1;
                cands.push(Candidate { axis: a, state });
            };
            match *law {
                AxisLaw::Relay { deadband, hysteresis, min_on, .. } => {
                    let release = deadband - hysteresis;
                    match u[a] {
                        0 => {
                            push(sigma, -1.0, deadband, -1);
                            push(sigma, 1.0, deadband, 1);
                        }
                        s => {
                            let wait = since[a] + min_on - *t;
                            if wait > 0.0 {
                                horizon = horizon.min(wait);
                            } else {
                                // u = −1 fired on σ > δ: stays on while σ − (δ − h) > 0.
                                push(sigma, -f64::from(s), -release, 0);
                            }
                        }
                    }
                }
                AxisLaw::Pwpf { gain, time_constant, on, off, .. } => {
                    let mut x = sigma.clone();
                    x.poly[0] -= gain * f64::from(u[a]);
                    let y = filter_signal(&x, filter[a], time_constant);
                    match u[a] {
                        0 => {
                            push(&y, -1.0, on, 1);
                            push(&y, 1.0, on, -1);
                        }
                        s => push(&y, f64::from(s), -off, 0),
                    }
                    filters[a] = Some(y);
                }
            }
        }
        let event = search.first_event(&signals[..used], horizon, &opts.events)?;
        let h = event.map_or(horizon, |(h, _)| h);
        if h > 0.0 {
            let t_next = if event.is_none() && horizon == t_end - *t { t_end } else { *t + h };
            // Samples of this segment: before its end, or up to t_end at the last one.
            while next < t_eval.len() && (t_eval[next] < t_next || t_next == t_end) {
                scratch.copy_from_slice(state);
                plant.step(&mut scratch, &torque, t_eval[next] - *t);
                out.samples.extend_from_slice(&scratch);
                next += 1;
            }
            // The search's last phases are those of the step when they cover every mode.
            match search.phases_at(h) {
                Some(ph) if m == 1 && ph.1.len() == plant.n_modes() => plant.step_with(&modes, state, &torque, h, ph),
                _ => plant.step(state, &torque, h),
            }
            *t = t_next;
            out.bounds.push(*t);
            out.torques.extend(&torque);
            plant.push_attitude(state, &mut out.attitude);
            segments += 1;
        }
        for (a, f) in filters.iter().enumerate() {
            if let Some(y) = f {
                filter[a] = y.value(h);
            }
        }
        if let Some((_, idx)) = event {
            let c = cands[idx];
            u[c.axis] = c.state;
            since[c.axis] = *t;
            out.switches.push(Switch { time: *t, axis: c.axis, state: c.state });
            *n_switches += 1;
            if *n_switches > opts.max_switches {
                return Err(CoreError::NoConvergence {
                    what: format!(
                        "closed loop chatters (more than {} switches): add hysteresis or a minimum on-time",
                        opts.max_switches
                    ),
                    iterations: *n_switches,
                });
            }
        }
    }
    // A law torque of 1e308 N·m or an initial rate near f64::MAX is finite but
    // leaves the closed form's range: an error, not inf in the result.
    crate::phase::check_overflow(state.iter().chain(&out.attitude).chain(&out.samples))?;
    Ok(out)
}

/// `out` = `sign·S + level`: positive while nothing happens (reusing `out`'s buffer).
fn shift_into(out: &mut Signal, s: &Signal, sign: f64, level: f64) {
    out.poly = s.poly.map(|p| sign * p);
    out.poly[0] += level;
    out.lag = sign * s.lag;
    out.lag_rate = s.lag_rate;
    out.osc.clear();
    out.osc.extend(s.osc.iter().map(|o| Oscillation { a: sign * o.a, b: sign * o.b, ..*o }));
}

/// When a run has settled: the sensor attitude of every axis stays within
/// ±`band` (rad) at every one of `samples` equally spaced times of [0, t_end]
/// from the settling time on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settle {
    pub band: f64,
    pub samples: usize,
}

/// Totals of one closed-loop run, the figures of merit of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Thruster firings (off → on switches), all axes.
    pub firings: usize,
    /// ∫|Γ_a| dt per axis (N·m·s).
    pub impulse: Vec<f64>,
    /// Time of the last switch (s), 0 if none: when the thrusters go quiet.
    pub last_switch: f64,
    /// First sample time from which every later sample is within the band (s);
    /// NaN if the last sample is outside it or no [`Settle`] was asked for.
    pub settling: f64,
    /// Residual energy ½(η̇² + ω²η²) of every mode at t_end (J).
    pub modal_energy: Vec<f64>,
    /// The state at t_end.
    pub state: Vec<f64>,
}

impl Summary {
    /// The totals of a run on `plant` from `x0` over [0, t_end].
    ///
    /// # Errors
    /// `InvalidParameter` for a settling band ≤ 0 or fewer than 2 samples.
    pub fn of(plant: &Plant, x0: &[f64], run: &Run, settle: Option<&Settle>) -> Result<Summary> {
        let m = plant.axes;
        let mut impulse = vec![0.0; m];
        for (w, tq) in run.bounds.windows(2).zip(run.torques.chunks_exact(m)) {
            for (total, t) in impulse.iter_mut().zip(tq) {
                *total += t.abs() * (w[1] - w[0]);
            }
        }
        let modal_energy = (0..plant.n_modes())
            .map(|i| {
                let (x, v) = (run.state[2 * m + 2 * i], run.state[2 * m + 2 * i + 1]);
                0.5 * (v * v + plant.omega[i] * plant.omega[i] * x * x)
            })
            .collect();
        let settling = match settle {
            Some(s) => settling_time(plant, x0, run, s)?,
            None => f64::NAN,
        };
        Ok(Summary {
            firings: run.switches.iter().filter(|s| s.state != 0).count(),
            impulse,
            last_switch: run.switches.last().map_or(0.0, |s| s.time),
            settling,
            modal_energy,
            state: run.state.clone(),
        })
    }
}

/// The settling time of a run (see [`Settle`]), from the exact sensor at the samples.
fn settling_time(plant: &Plant, x0: &[f64], run: &Run, settle: &Settle) -> Result<f64> {
    positive("band", settle.band)?;
    if settle.samples < 2 {
        return Err(CoreError::invalid("samples", format!("must be ≥ 2, got {}", settle.samples)));
    }
    let (t0, t1) = (run.bounds[0], run.bounds[run.bounds.len() - 1]);
    let n = settle.samples;
    let times: Vec<f64> =
        (0..n).map(|j| if j + 1 == n { t1 } else { t0 + (t1 - t0) * j as f64 / (n - 1) as f64 }).collect();
    let states = sample(plant, x0, &run.bounds, &run.torques, &times)?;
    let width = plant.state_len();
    let inside = |j: usize| plant.sensor(&states[j * width..(j + 1) * width]).0.iter().all(|a| a.abs() <= settle.band);
    match (0..n).rev().find(|&j| !inside(j)) {
        None => Ok(times[0]),
        Some(j) if j + 1 == n => Ok(f64::NAN),
        Some(j) => Ok(times[j + 1]),
    }
}

/// Closed-loop runs of the same laws on many plants (e.g. a portrait grid), in
/// parallel; one result per plant, in order (a failing point does not stop the others).
///
/// # Errors
/// `InvalidParameter` when `x0` does not hold one state per plant.
pub fn run_many(
    plants: &[Plant],
    laws: &[AxisLaw],
    x0: &[Vec<f64>],
    t_end: f64,
    opts: &RunOptions,
    settle: Option<&Settle>,
) -> Result<Vec<Result<Summary>>> {
    if plants.len() != x0.len() {
        return Err(CoreError::invalid(
            "x0",
            format!("needs one state per plant ({}), got {}", plants.len(), x0.len()),
        ));
    }
    Ok(plants
        .par_iter()
        .zip(x0.par_iter())
        .map(|(p, x)| run(p, laws, x, t_end, opts).and_then(|r| Summary::of(p, x, &r, settle)))
        .collect())
}

/// The single-axis plant of an axis model with modal damping ζ on every mode:
/// θ̄̈ = (1 + Σ mechanism k)/J · Γ and b_i = c_i = √(k_i/J) (the Python `phase.plant`).
///
/// # Errors
/// `InvalidParameter` for a damping ratio outside [0, 1) or a degenerate model.
pub fn axis_plant(model: &AxisModel, damping: f64) -> Result<Plant> {
    let j = model.inertia;
    let gain = 1.0 + model.mechanism_k.iter().sum::<f64>();
    let c: Vec<f64> = model.k.iter().map(|k| (k / j).sqrt()).collect();
    let n = model.omega.len();
    Plant::new(1, vec![gain / j], model.omega.clone(), vec![damping; n], c.clone(), c)
}

/// The single-axis plants of the spacecraft at every point of a portrait grid
/// (row-major, as [`Sweep::values`]), in parallel. With no target, the base
/// spacecraft alone. A point whose modal solution fails keeps its error.
///
/// # Errors
/// What [`Sweep::new`] rejects (targets, grid, axis).
pub fn grid_plants(
    base: &Description,
    targets: &[Target],
    grid: &Grid,
    axis: usize,
    damping: f64,
    modal: &ModalOptions,
) -> Result<Vec<Result<Plant>>> {
    let solve =
        |desc: &Description| ModalSolution::compute(desc, modal).and_then(|s| axis_plant(&s.axis(axis), damping));
    if targets.is_empty() {
        if axis > 2 {
            return Err(CoreError::invalid("axis", format!("must be 0, 1 or 2, got {axis}")));
        }
        return Ok(vec![solve(base)]);
    }
    let opts = PortraitOptions { axes: vec![axis], modal: *modal, ..PortraitOptions::default() };
    let sweep = Sweep::new(base.clone(), targets.to_vec(), grid.clone(), opts)?;
    Ok((0..sweep.n_points())
        .into_par_iter()
        .map(|g| {
            let mut ws = base.clone();
            for (t, v) in targets.iter().zip(sweep.values(g)) {
                for (&i, &s) in t.indices.iter().zip(&t.scales) {
                    ws.set(i, s * v)?;
                }
            }
            solve(&ws)
        })
        .collect())
}
