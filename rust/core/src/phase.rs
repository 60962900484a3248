//! Exact propagation of the modal physical model under piecewise-constant torque
//! (the paper's eq. 13, solved per interval as in eq. 16–17 and 22–23), and the
//! location of state-dependent switching instants on the closed-form solution.
//!
//! The plant has `m` control axes (1 for the single-axis model, 3 for the
//! coupled one) and `n` flexure modes in mass-normalised coordinates η_i:
//!
//! ```text
//! θ̄̈ = R Γ                          (R: m×m rigid compliance, J⁻¹ + mechanisms)
//! η̈_i + 2ζ_i ω_i η̇_i + ω_i² η_i = b_i·Γ
//! θ = θ̄ + Σ_i c_i η_i               (what the attitude sensor sees)
//! ```
//!
//! For a single axis, R = g/J_α and b_i = c_i = √(k_i/J_α), so that
//! α̃_i = c_i η_i obeys α̃̈_i + ω_i² α̃_i = k_i f with f = Γ/J_α.
//!
//! State layout: `[θ̄ (m), θ̄̇ (m), η_1, η̇_1, …, η_n, η̇_n]`. Over an interval of
//! constant Γ each mode is η_i(t) = s_i + e^{−σt}(A cos ω_d t + B sin ω_d t) with
//! s_i = b_i·Γ/ω_i², σ = ζω, ω_d = ω√(1−ζ²): no ODE solver anywhere.

mod axis;
mod events;
mod kernel;
mod outputs;
mod trig;

pub use events::{first_event, sensor_signals, sensor_signals_into, EventOptions, EventSearch, Signal};
pub use kernel::Oscillation;
pub use outputs::{sample_outputs, segment_work, Outputs, Work};

use crate::error::{CoreError, Result};
use rayon::prelude::*;

/// Modes per parallel work item: fixed, so results do not depend on the thread count.
const CHUNK: usize = 32;

/// The linear plant of the modal physical model (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// Number of control axes m (1 or 3).
    pub axes: usize,
    /// R, m×m row-major: θ̄̈ = R Γ (1/(kg·m²)).
    pub rigid: Vec<f64>,
    /// ω_i > 0 (rad/s).
    pub omega: Vec<f64>,
    /// Modal damping ratios 0 ≤ ζ_i < 1.
    pub zeta: Vec<f64>,
    /// b_i, n×m row-major (1/√(kg·m²)).
    pub input: Vec<f64>,
    /// c_i, n×m row-major (1/√(kg·m²)).
    pub output: Vec<f64>,
}

/// Per-mode constants of the closed form.
#[derive(Debug, Clone, Copy)]
struct Mode {
    omega: f64,
    sigma: f64,
    wd: f64,
    /// ω², 1/ω_d: kept so that a step multiplies instead of divides.
    w2: f64,
    inv_wd: f64,
    /// 1/ω², so that a static deflection b·Γ/ω² multiplies instead of divides.
    inv_w2: f64,
}

/// The per-mode constants of a plant, computed once for the many steps and
/// event searches of a closed-loop run.
#[derive(Debug, Clone)]
pub struct Modes(Vec<Mode>);

/// The transition of one mode over a fixed step: e^{−σh}, cos ω_d h, sin ω_d h.
#[derive(Debug, Clone, Copy)]
struct Transition {
    h: f64,
    decay: f64,
    cos: f64,
    sin: f64,
}

impl Mode {
    fn transition(&self, h: f64) -> Transition {
        let (sin, cos) = trig::sin_cos(self.wd * h);
        let decay = if self.sigma == 0.0 { 1.0 } else { (-self.sigma * h).exp() };
        Transition { h, decay, cos, sin }
    }

    /// State (η, η̇) after the step, with static deflection `s` = b·Γ/ω².
    #[inline]
    fn advance(&self, tr: &Transition, s: f64, x: f64, v: f64) -> (f64, f64) {
        let y = x - s;
        let b = (v + self.sigma * y) * self.inv_wd;
        let xn = s + tr.decay * (y * tr.cos + b * tr.sin);
        let vn = tr.decay * (v * tr.cos - (self.sigma * v + self.w2 * y) * self.inv_wd * tr.sin);
        (xn, vn)
    }
}

/// b·Γ for one mode's input row b (m values).
#[inline]
fn forcing(b: &[f64], torque: &[f64]) -> f64 {
    b.iter().zip(torque).map(|(b, t)| b * t).sum()
}

fn check_finite(path: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(CoreError::invalid(format!("{path}[{i}]"), "must be finite")),
        None => Ok(()),
    }
}

impl Plant {
    /// Check the shapes and ranges of a plant.
    ///
    /// # Errors
    /// `InvalidParameter` naming the field: m not 1..=3, a length that does not
    /// match, ω ≤ 0, ζ outside [0, 1), or a non-finite value.
    pub fn new(
        axes: usize,
        rigid: Vec<f64>,
        omega: Vec<f64>,
        zeta: Vec<f64>,
        input: Vec<f64>,
        output: Vec<f64>,
    ) -> Result<Plant> {
        if !(1..=3).contains(&axes) {
            return Err(CoreError::invalid("axes", format!("must be 1, 2 or 3, got {axes}")));
        }
        let n = omega.len();
        let lengths = [
            ("rigid", rigid.len(), axes * axes),
            ("zeta", zeta.len(), n),
            ("input", input.len(), n * axes),
            ("output", output.len(), n * axes),
        ];
        for (name, got, want) in lengths {
            if got != want {
                return Err(CoreError::invalid(name, format!("must have {want} values, got {got}")));
            }
        }
        for (name, v) in [("rigid", &rigid), ("omega", &omega), ("zeta", &zeta), ("input", &input), ("output", &output)]
        {
            check_finite(name, v)?;
        }
        if let Some(i) = omega.iter().position(|&w| w <= 0.0) {
            return Err(CoreError::invalid(
                format!("omega[{i}]"),
                format!(
                    "must be > 0 rad/s, got {} (zero-frequency mechanisms belong in the rigid compliance)",
                    omega[i]
                ),
            ));
        }
        if let Some(i) = zeta.iter().position(|&z| !(0.0..1.0).contains(&z)) {
            return Err(CoreError::invalid(format!("zeta[{i}]"), format!("must be in [0, 1), got {}", zeta[i])));
        }
        Ok(Plant { axes, rigid, omega, zeta, input, output })
    }

    /// Number of flexure modes n.
    pub fn n_modes(&self) -> usize {
        self.omega.len()
    }

    /// Length of the state vector, 2m + 2n.
    pub fn state_len(&self) -> usize {
        2 * self.axes + 2 * self.n_modes()
    }

    /// The per-mode constants, for [`Plant::step_with`] and [`sensor_signals_into`].
    pub fn modes(&self) -> Modes {
        Modes((0..self.n_modes()).map(|i| self.mode(i)).collect())
    }

    fn mode(&self, i: usize) -> Mode {
        let (w, z) = (self.omega[i], self.zeta[i]);
        let wd = w * (1.0 - z * z).sqrt();
        Mode { omega: w, sigma: z * w, wd, w2: w * w, inv_wd: 1.0 / wd, inv_w2: 1.0 / (w * w) }
    }

    /// b_i·Γ for mode i.
    #[inline]
    fn forcing(&self, i: usize, torque: &[f64]) -> f64 {
        let m = self.axes;
        forcing(&self.input[i * m..(i + 1) * m], torque)
    }

    /// Rigid angular acceleration R Γ (the first m of 3 values; m ≤ 3 by [`Plant::new`]).
    fn rigid_accel(&self, torque: &[f64]) -> [f64; 3] {
        let m = self.axes;
        let mut acc = [0.0; 3];
        for (r, a) in acc.iter_mut().enumerate().take(m) {
            *a = (0..m).map(|c| self.rigid[r * m + c] * torque[c]).sum();
        }
        acc
    }

    fn check_state(&self, state: &[f64]) -> Result<()> {
        if state.len() != self.state_len() {
            return Err(CoreError::invalid(
                "x0",
                format!("must have {} values, got {}", self.state_len(), state.len()),
            ));
        }
        check_finite("x0", state)
    }

    fn check_torques(&self, torques: &[f64], n_int: usize) -> Result<()> {
        if torques.len() != n_int * self.axes {
            return Err(CoreError::invalid(
                "torque",
                format!(
                    "must have {} values ({n_int} intervals × {} axes), got {}",
                    n_int * self.axes,
                    self.axes,
                    torques.len()
                ),
            ));
        }
        check_finite("torque", torques)
    }

    /// Exact state after a step of length `h` ≥ 0 under constant `torque` (m values).
    pub fn step(&self, state: &mut [f64], torque: &[f64], h: f64) {
        let m = self.axes;
        let acc = self.rigid_accel(torque);
        for a in 0..m {
            state[a] += state[m + a] * h + 0.5 * acc[a] * h * h;
            state[m + a] += acc[a] * h;
        }
        for i in 0..self.n_modes() {
            let md = self.mode(i);
            let s = self.forcing(i, torque) / (md.omega * md.omega);
            let j = 2 * m + 2 * i;
            let (x, v) = md.advance(&md.transition(h), s, state[j], state[j + 1]);
            state[j] = x;
            state[j + 1] = v;
        }
    }

    /// Append the sensor attitude θ (m values) of a state to `out`, without allocating.
    pub fn push_attitude(&self, state: &[f64], out: &mut Vec<f64>) {
        let m = self.axes;
        for a in 0..m {
            // (Iterators over the column and the η's: no bounds checks, same order;
            // `skip`, not a slice from a, for a craft with no mode and m > 1.)
            let column = self.output.iter().skip(a).step_by(m);
            let att = column.zip(state[2 * m..].iter().step_by(2)).fold(state[a], |s, (c, x)| s + c * x);
            out.push(att);
        }
    }

    /// [`Plant::step`] given the modes' decays e^{−σ_i h}, cos ω_{d,i} h and
    /// sin ω_{d,i} h (one per mode, in order), e.g. from the event search.
    pub fn step_with(
        &self,
        modes: &Modes,
        state: &mut [f64],
        torque: &[f64],
        h: f64,
        phases: (&[f64], &[f64], &[f64]),
    ) {
        let m = self.axes;
        let acc = self.rigid_accel(torque);
        for a in 0..m {
            state[a] += state[m + a] * h + 0.5 * acc[a] * h * h;
            state[m + a] += acc[a] * h;
        }
        let (decay, cos, sin) = phases;
        // (Zipped slices: the loop over modes runs without bounds checks.)
        let phases = decay.iter().zip(cos).zip(sin);
        let modal = modes.0.iter().zip(state[2 * m..].chunks_exact_mut(2)).zip(phases);
        let step = |md: &Mode, x: &mut [f64], force: f64, (decay, cos, sin)| {
            let tr = Transition { h, decay, cos, sin };
            (x[0], x[1]) = md.advance(&tr, force * md.inv_w2, x[0], x[1]);
        };
        if m == 1 {
            // One axis: the forcing without a loop over axes.
            for (((md, x), ((&decay, &cos), &sin)), &b) in modal.zip(&self.input) {
                step(md, x, b * torque[0], (decay, cos, sin));
            }
        } else {
            for (((md, x), ((&decay, &cos), &sin)), b) in modal.zip(self.input.chunks_exact(m)) {
                step(md, x, forcing(b, torque), (decay, cos, sin));
            }
        }
    }

    /// Sensor attitude θ and rate θ̇ (m values each) of a state.
    pub fn sensor(&self, state: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let m = self.axes;
        let mut att = state[..m].to_vec();
        let mut rate = state[m..2 * m].to_vec();
        for i in 0..self.n_modes() {
            let j = 2 * m + 2 * i;
            for a in 0..m {
                att[a] += self.output[i * m + a] * state[j];
                rate[a] += self.output[i * m + a] * state[j + 1];
            }
        }
        (att, rate)
    }
}

/// Sensor history and final state of [`propagate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Propagation {
    /// θ at the start and at the end of every interval, (n_int + 1) × m row-major (rad).
    pub attitude: Vec<f64>,
    /// θ̇ likewise (rad/s).
    pub rate: Vec<f64>,
    /// The state at the end of the last interval.
    pub state: Vec<f64>,
}

fn check_steps(dt: &[f64]) -> Result<()> {
    match dt.iter().position(|&h| !(h >= 0.0 && h.is_finite())) {
        Some(i) => Err(CoreError::invalid(format!("dt[{i}]"), format!("must be finite and ≥ 0 s, got {}", dt[i]))),
        None => Ok(()),
    }
}

/// Propagate exactly through intervals of length `dt[k]` with constant torque
/// `torques[k·m .. (k+1)·m]` (N·m), recording the sensor at every boundary.
///
/// Modes are independent under a given input, so they run in parallel in fixed
/// chunks summed in order: the result is the same for any thread count.
///
/// # Errors
/// `InvalidParameter` for a state, torque or step of the wrong length or value.
pub fn propagate(plant: &Plant, x0: &[f64], torques: &[f64], dt: &[f64]) -> Result<Propagation> {
    plant.check_state(x0)?;
    check_steps(dt)?;
    plant.check_torques(torques, dt.len())?;
    let m = plant.axes;
    let rows = dt.len() + 1;
    let mut state = x0.to_vec();
    let mut attitude = vec![0.0; rows * m];
    let mut rate = vec![0.0; rows * m];
    // Rigid part, sequentially (it is cheap).
    let (mut th, mut om) = (x0[..m].to_vec(), x0[m..2 * m].to_vec());
    for k in 0..rows {
        attitude[k * m..(k + 1) * m].copy_from_slice(&th);
        rate[k * m..(k + 1) * m].copy_from_slice(&om);
        if k < dt.len() {
            let acc = plant.rigid_accel(&torques[k * m..(k + 1) * m]);
            let h = dt[k];
            for a in 0..m {
                th[a] += om[a] * h + 0.5 * acc[a] * h * h;
                om[a] += acc[a] * h;
            }
        }
    }
    state[..m].copy_from_slice(&th);
    state[m..2 * m].copy_from_slice(&om);
    let n = plant.n_modes();
    if m == 1 {
        axis::single_axis_modes(plant, x0, torques, dt, &mut attitude, &mut rate, &mut state);
        check_overflow(attitude.iter().chain(&rate).chain(&state))?;
        return Ok(Propagation { attitude, rate, state });
    }
    let starts: Vec<usize> = (0..n).step_by(CHUNK).collect();
    let parts: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = starts
        .par_iter()
        .map(|&lo| {
            let hi = (lo + CHUNK).min(n);
            let modes: Vec<Mode> = (lo..hi).map(|i| plant.mode(i)).collect();
            let inv_w2: Vec<f64> = modes.iter().map(|md| 1.0 / (md.omega * md.omega)).collect();
            let mut x: Vec<f64> = (lo..hi).map(|i| x0[2 * m + 2 * i]).collect();
            let mut v: Vec<f64> = (lo..hi).map(|i| x0[2 * m + 2 * i + 1]).collect();
            let mut trs: Vec<Transition> = modes.iter().map(|md| md.transition(0.0)).collect();
            let mut att = vec![0.0; rows * m];
            let mut rat = vec![0.0; rows * m];
            // Time outside, modes inside: the modes' independent recurrences overlap
            // in the pipeline instead of waiting on one chain of divisions.
            for k in 0..rows {
                for (j, i) in (lo..hi).enumerate() {
                    let c = &plant.output[i * m..(i + 1) * m];
                    for a in 0..m {
                        att[k * m + a] += c[a] * x[j];
                        rat[k * m + a] += c[a] * v[j];
                    }
                }
                if k < dt.len() {
                    let tq = &torques[k * m..(k + 1) * m];
                    let renew = dt[k] != trs.first().map_or(dt[k], |t| t.h);
                    for (j, i) in (lo..hi).enumerate() {
                        if renew || k == 0 {
                            trs[j] = modes[j].transition(dt[k]);
                        }
                        let s = plant.forcing(i, tq) * inv_w2[j];
                        (x[j], v[j]) = modes[j].advance(&trs[j], s, x[j], v[j]);
                    }
                }
            }
            let ends: Vec<f64> = x.iter().zip(&v).flat_map(|(a, b)| [*a, *b]).collect();
            (att, rat, ends)
        })
        .collect();
    for (lo, (att, rat, ends)) in starts.iter().zip(parts) {
        for (dst, src) in attitude.iter_mut().zip(&att) {
            *dst += src;
        }
        for (dst, src) in rate.iter_mut().zip(&rat) {
            *dst += src;
        }
        state[2 * m + 2 * lo..2 * m + 2 * lo + ends.len()].copy_from_slice(&ends);
    }
    check_overflow(attitude.iter().chain(&rate).chain(&state))?;
    Ok(Propagation { attitude, rate, state })
}

/// Finite inputs can still overflow the response (1e300 N·m over 1e5 s).
pub(crate) fn check_overflow<'a>(mut values: impl Iterator<Item = &'a f64>) -> Result<()> {
    if values.any(|v| !v.is_finite()) {
        return Err(CoreError::invalid(
            "torques",
            "the response overflows double precision: torques, steps or initial state are far \
             outside any physical range (check the units)",
        ));
    }
    Ok(())
}

/// [`propagate`] over many plants with the same input, in parallel.
///
/// # Errors
/// The first error of any plant, as [`propagate`].
pub fn propagate_many(plants: &[Plant], x0: &[Vec<f64>], torques: &[f64], dt: &[f64]) -> Result<Vec<Propagation>> {
    if plants.len() != x0.len() {
        return Err(CoreError::invalid(
            "x0",
            format!("needs one state per plant ({}), got {}", plants.len(), x0.len()),
        ));
    }
    plants.par_iter().zip(x0).map(|(p, x)| propagate(p, x, torques, dt)).collect()
}

/// Below this many (mode, time) steps [`sample`] runs on the calling thread.
const SERIAL_WORK: usize = 1 << 16;

/// Full states at the sorted times `t_eval`, given segments `[bounds[k], bounds[k+1])`
/// of constant torque `torques[k·m..]` starting from `x0` at `bounds[0]`.
/// Returns `t_eval.len()` × state_len values, row-major.
///
/// # Errors
/// `InvalidParameter` when bounds decrease, `t_eval` is not sorted or leaves
/// `[bounds[0], bounds[last]]`, or lengths do not match.
pub fn sample(plant: &Plant, x0: &[f64], bounds: &[f64], torques: &[f64], t_eval: &[f64]) -> Result<Vec<f64>> {
    plant.check_state(x0)?;
    if bounds.is_empty() {
        return Err(CoreError::invalid("bounds", "needs at least one time"));
    }
    check_finite("bounds", bounds)?;
    let dt: Vec<f64> = bounds.windows(2).map(|w| w[1] - w[0]).collect();
    check_steps(&dt).map_err(|_| CoreError::invalid("bounds", "must be non-decreasing"))?;
    plant.check_torques(torques, dt.len())?;
    check_finite("t_eval", t_eval)?;
    if t_eval.windows(2).any(|w| w[1] < w[0]) {
        return Err(CoreError::invalid("t_eval", "must be sorted in increasing order"));
    }
    let (t0, t1) = (bounds[0], bounds[bounds.len() - 1]);
    if let Some(i) = t_eval.iter().position(|&t| t < t0 || t > t1) {
        return Err(CoreError::invalid(
            format!("t_eval[{i}]"),
            format!("must lie in [{t0}, {t1}] s, got {}", t_eval[i]),
        ));
    }
    // Segment index of every sample: the last k with bounds[k] ≤ t (and k < n_seg).
    let n_seg = dt.len();
    let mut seg = Vec::with_capacity(t_eval.len());
    let mut k = 0;
    for &t in t_eval {
        while k + 1 < n_seg && bounds[k + 1] <= t {
            k += 1;
        }
        seg.push(k);
    }
    let width = plant.state_len();
    let m = plant.axes;
    let mut out = vec![0.0; t_eval.len() * width];
    // Rigid part.
    let (mut th, mut om) = (x0[..m].to_vec(), x0[m..2 * m].to_vec());
    let mut j = 0;
    for k in 0..n_seg.max(1) {
        let acc = if n_seg == 0 { [0.0; 3] } else { plant.rigid_accel(&torques[k * m..(k + 1) * m]) };
        while j < t_eval.len() && (n_seg == 0 || seg[j] == k) {
            let h = t_eval[j] - bounds[k.min(bounds.len() - 1)];
            for a in 0..m {
                out[j * width + a] = th[a] + om[a] * h + 0.5 * acc[a] * h * h;
                out[j * width + m + a] = om[a] + acc[a] * h;
            }
            j += 1;
        }
        if n_seg > 0 {
            let h = dt[k];
            for a in 0..m {
                th[a] += om[a] * h + 0.5 * acc[a] * h * h;
                om[a] += acc[a] * h;
            }
        }
    }
    // Modes, in parallel when the work pays for the thread hand-off (a 10-mode
    // closed-loop run is faster on the calling thread); each writes its own columns.
    let n = plant.n_modes();
    let column = |i: usize| {
        let md = plant.mode(i);
        let inv_w2 = 1.0 / (md.omega * md.omega);
        let mut col = Vec::with_capacity(2 * t_eval.len());
        let (mut x, mut v) = (x0[2 * m + 2 * i], x0[2 * m + 2 * i + 1]);
        let mut j = 0;
        for k in 0..n_seg.max(1) {
            let s = if n_seg == 0 { 0.0 } else { plant.forcing(i, &torques[k * m..(k + 1) * m]) * inv_w2 };
            while j < t_eval.len() && (n_seg == 0 || seg[j] == k) {
                let (xs, vs) = md.advance(&md.transition(t_eval[j] - bounds[k.min(bounds.len() - 1)]), s, x, v);
                col.extend([xs, vs]);
                j += 1;
            }
            if n_seg > 0 {
                (x, v) = md.advance(&md.transition(dt[k]), s, x, v);
            }
        }
        col
    };
    let cols: Vec<Vec<f64>> = if n * (n_seg + t_eval.len()) < SERIAL_WORK {
        (0..n).map(column).collect()
    } else {
        (0..n).into_par_iter().map(column).collect()
    };
    for (i, col) in cols.iter().enumerate() {
        let c0 = 2 * m + 2 * i;
        for (j, pair) in col.chunks_exact(2).enumerate() {
            out[j * width + c0] = pair[0];
            out[j * width + c0 + 1] = pair[1];
        }
    }
    check_overflow(out.iter())?;
    Ok(out)
}
