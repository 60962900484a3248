//! What a simulation reports at its sample times, from the full states there:
//! the sensor, the modal deflections and the energy; for a piecewise-constant
//! torque history also the torque held, the work done and the impulse.
//!
//! One pass in Rust instead of some thirty small numpy operations: the Python
//! `Simulation` of a closed-loop run is assembled from these arrays.

use super::Plant;
use crate::error::{CoreError, Result};
use nalgebra::DMatrix;

/// The per-sample outputs of a simulation (row-major, n_t samples, m axes, n modes).
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    /// Sensor attitude θ = θ̄ + Σ c_i η_i, n_t × m (rad).
    pub attitude: Vec<f64>,
    /// Sensor rate θ̇ = θ̄̇ + Σ c_i η̇_i, n_t × m (rad/s).
    pub rate: Vec<f64>,
    /// α̃ of every mode on every axis, c_{i,a} η_i: n_t × n × m (rad).
    pub modal: Vec<f64>,
    /// α̃̇ likewise, n_t × n × m (rad/s).
    pub modal_rate: Vec<f64>,
    /// Kinetic + strain energy ½θ̄̇ᵀR⁻¹θ̄̇ + Σ ½(η̇_i² + ω_i²η_i²) of the
    /// undamped part, n_t (J).
    pub energy: Vec<f64>,
}

/// The outputs at `states` (n_t × (2m + 2n), row-major).
///
/// # Errors
/// `InvalidParameter` when `states` is not a whole number of states, or the
/// rigid compliance R is singular (no energy then).
pub fn sample_outputs(plant: &Plant, states: &[f64]) -> Result<Outputs> {
    let (m, n, width) = (plant.axes, plant.n_modes(), plant.state_len());
    if !states.len().is_multiple_of(width) {
        return Err(CoreError::invalid("states", format!("must be rows of {width} values, got {}", states.len())));
    }
    let inertia = DMatrix::from_row_slice(m, m, &plant.rigid).try_inverse().ok_or_else(|| {
        CoreError::invalid("rigid", "the rigid compliance must be invertible (a finite inertia on every axis)")
    })?;
    let rows = states.len() / width;
    let mut out = Outputs {
        attitude: Vec::with_capacity(rows * m),
        rate: Vec::with_capacity(rows * m),
        modal: Vec::with_capacity(rows * n * m),
        modal_rate: Vec::with_capacity(rows * n * m),
        energy: Vec::with_capacity(rows),
    };
    for x in states.chunks_exact(width) {
        let (theta, omega) = (&x[..m], &x[m..2 * m]);
        let mut att = [0.0; 3];
        let mut rate = [0.0; 3];
        att[..m].copy_from_slice(theta);
        rate[..m].copy_from_slice(omega);
        let mut strain = 0.0;
        for (i, (eta, w)) in x[2 * m..].chunks_exact(2).zip(&plant.omega).enumerate() {
            let (e, de) = (eta[0], eta[1]);
            for (a, &c) in plant.output[i * m..(i + 1) * m].iter().enumerate() {
                att[a] += c * e;
                rate[a] += c * de;
                out.modal.push(c * e);
                out.modal_rate.push(c * de);
            }
            strain += de * de + (w * e) * (w * e);
        }
        let kinetic: f64 =
            (0..m).map(|r| (0..m).map(|c| omega[r] * inertia[(r, c)] * omega[c]).sum::<f64>()).sum::<f64>();
        out.attitude.extend_from_slice(&att[..m]);
        out.rate.extend_from_slice(&rate[..m]);
        out.energy.push(0.5 * kinetic + 0.5 * strain);
    }
    Ok(out)
}

/// The torque history's part of the outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Work {
    /// Torque held at every sample (right-continuous), n_t × m (N·m).
    pub torque: Vec<f64>,
    /// Work ∫Γ·θ̇ dt done since the first bound, n_t (J): exact per segment, Γ_k·Δθ.
    pub work: Vec<f64>,
    /// ∫|Γ_a| dt per axis over all segments, m (N·m·s).
    pub impulse: Vec<f64>,
}

/// The torque, work and impulse at the sorted times `t_eval` (≥ `bounds[0]`) of
/// segments `[bounds[k], bounds[k+1])` of constant `torques[k·m..]`, given the
/// sensor attitude at the bounds ((n_seg + 1) × m) and at the samples (n_t × m).
///
/// # Errors
/// `InvalidParameter` for lengths that do not match, no segment, or `t_eval`
/// unsorted.
pub fn segment_work(
    m: usize,
    bounds: &[f64],
    torques: &[f64],
    bound_attitude: &[f64],
    t_eval: &[f64],
    attitude: &[f64],
) -> Result<Work> {
    let n_seg = bounds.len().saturating_sub(1);
    if n_seg == 0 || m == 0 {
        return Err(CoreError::invalid("bounds", "needs at least one segment (two bounds) and one axis"));
    }
    let lengths = [
        ("torques", torques.len(), n_seg * m),
        ("bound_attitude", bound_attitude.len(), bounds.len() * m),
        ("attitude", attitude.len(), t_eval.len() * m),
    ];
    for (name, got, want) in lengths {
        if got != want {
            return Err(CoreError::invalid(name, format!("must have {want} values, got {got}")));
        }
    }
    if t_eval.windows(2).any(|w| w[1] < w[0]) {
        return Err(CoreError::invalid("t_eval", "must be sorted in increasing order"));
    }
    // Work up to every bound.
    let mut done = Vec::with_capacity(bounds.len());
    done.push(0.0);
    for k in 0..n_seg {
        let seg = &torques[k * m..(k + 1) * m];
        let step: f64 =
            (0..m).map(|a| seg[a] * (bound_attitude[(k + 1) * m + a] - bound_attitude[k * m + a])).sum::<f64>();
        done.push(done[k] + step);
    }
    let mut out = Work {
        torque: Vec::with_capacity(t_eval.len() * m),
        work: Vec::with_capacity(t_eval.len()),
        impulse: vec![0.0; m],
    };
    // Segment of every sample: the last k < n_seg with bounds[k] ≤ t.
    let mut k = 0;
    for (j, &t) in t_eval.iter().enumerate() {
        while k + 1 < n_seg && bounds[k + 1] <= t {
            k += 1;
        }
        let seg = &torques[k * m..(k + 1) * m];
        let partial: f64 = (0..m).map(|a| seg[a] * (attitude[j * m + a] - bound_attitude[k * m + a])).sum::<f64>();
        out.torque.extend_from_slice(seg);
        out.work.push(done[k] + partial);
    }
    for (w, seg) in bounds.windows(2).zip(torques.chunks_exact(m)) {
        for (total, tq) in out.impulse.iter_mut().zip(seg) {
            *total += tq.abs() * (w[1] - w[0]);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One axis, one mode: the energy of a state by hand, and the modal
    /// deflection c·η; a singular compliance is an error.
    #[test]
    fn energy_and_sensor_by_hand() {
        let (j, w, c) = (400.0, 1.5, 0.05);
        let p = Plant::new(1, vec![1.0 / j], vec![w], vec![0.0], vec![c], vec![c]).unwrap();
        let x = [0.1, 0.02, 0.3, -0.4];
        let o = sample_outputs(&p, &x).unwrap();
        assert_eq!(o.attitude, vec![0.1 + c * 0.3]);
        assert_eq!(o.rate, vec![0.02 - c * 0.4]);
        assert_eq!((o.modal[0], o.modal_rate[0]), (c * 0.3, -c * 0.4));
        let want = 0.5 * j * 0.02 * 0.02 + 0.5 * (0.16 + w * w * 0.09);
        assert!((o.energy[0] - want).abs() <= 1e-15 * want);
        let singular = Plant::new(3, vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], vec![], vec![], vec![], vec![]);
        assert!(sample_outputs(&singular.unwrap(), &[0.0; 6]).is_err());
        assert!(sample_outputs(&p, &x[..3]).is_err());
    }

    /// Three axes: the kinetic energy uses R⁻¹ (½θ̇ᵀJθ̇ for R = J⁻¹), not the diagonal.
    #[test]
    fn three_axis_energy_inverts_the_compliance() {
        // J = [[2, 1, 0], [1, 2, 0], [0, 0, 4]], R = J⁻¹.
        let r = vec![2.0 / 3.0, -1.0 / 3.0, 0.0, -1.0 / 3.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.25];
        let p = Plant::new(3, r, vec![], vec![], vec![], vec![]).unwrap();
        let x = [0.0, 0.0, 0.0, 1.0, -2.0, 0.5];
        let want = 0.5 * (2.0 * 1.0 + 2.0 * 1.0 * -2.0 + 2.0 * 4.0 + 4.0 * 0.25);
        let e = sample_outputs(&p, &x).unwrap().energy[0];
        assert!((e - want).abs() <= 1e-14, "{e} vs {want}");
    }

    /// Two segments of torque ±2 over attitude steps: the work and impulse by hand,
    /// samples on a bound taking the segment that starts there.
    #[test]
    fn work_and_impulse_by_hand() {
        let bounds = [0.0, 1.0, 3.0];
        let torques = [2.0, -2.0];
        let att_b = [0.0, 0.5, 0.2];
        let t_eval = [0.0, 0.5, 1.0, 3.0];
        let att = [0.0, 0.1, 0.5, 0.2];
        let w = segment_work(1, &bounds, &torques, &att_b, &t_eval, &att).unwrap();
        assert_eq!(w.torque, vec![2.0, 2.0, -2.0, -2.0]);
        let want = [0.0, 2.0 * 0.1, 2.0 * 0.5, 2.0 * 0.5 - 2.0 * (0.2 - 0.5)];
        for (got, want) in w.work.iter().zip(want) {
            assert!((got - want).abs() <= 1e-15, "{got} vs {want}");
        }
        assert_eq!(w.impulse, vec![2.0 * 1.0 + 2.0 * 2.0]);
        assert!(segment_work(1, &[0.0], &[], &[0.0], &[], &[]).is_err());
        assert!(segment_work(1, &bounds, &torques[..1], &att_b, &t_eval, &att).is_err());
        assert!(segment_work(1, &bounds, &torques, &att_b, &[1.0, 0.5, 0.0, 3.0], &att).is_err());
    }
}
