//! Closed-form cases of the attitude loop.

use flexcraft_core::loop_analysis::{analyse, AxisModel, Controller, LoopOptions, ModeClass, Sampling, C64};

fn pd(kp: f64, kd: f64) -> Controller {
    Controller::new(kd, vec![C64::new(-kp / kd, 0.0)], vec![]).unwrap()
}

#[test]
fn rigid_pd_margins_and_poles_in_closed_form() {
    let (j, kp, kd) = (500.0, 20.0, 300.0);
    let model = AxisModel { inertia: j, rigid_gain: 1.0, omega: &[], k: &[], damping: &[] };
    let r = analyse(&model, &pd(kp, kd), &LoopOptions::default()).unwrap();
    let wc = ((kd * kd + (kd.powi(4) + 4.0 * j * j * kp * kp).sqrt()) / (2.0 * j * j)).sqrt();
    let pm = (kd * wc / kp).atan();
    assert!(r.stable);
    assert_eq!(r.phase_margins.len(), 1);
    let (m, w) = r.phase_margins[0];
    assert!((w / wc - 1.0).abs() < 1e-12 && (m / pm.to_degrees() - 1.0).abs() < 1e-12);
    assert!((r.delay_margin * wc / pm - 1.0).abs() < 1e-12);
    assert!(r.gain_margins.is_empty());
    // J s² + kd s + kp = 0
    let disc = C64::new(kd * kd - 4.0 * j * kp, 0.0).sqrt();
    for root in [(-kd + disc) / (2.0 * j), (-kd - disc) / (2.0 * j)] {
        assert!(r.poles.iter().any(|p| (p - root).norm() < 1e-12 * root.norm()));
    }
}

#[test]
fn a_collocated_pd_phase_stabilises_a_mode_and_a_mode_without_k_keeps_its_poles() {
    let (j, w, z) = (100.0, 1.0, 0.01);
    let model = AxisModel { inertia: j, rigid_gain: 1.0, omega: &[w, 2.0], k: &[0.5, 0.0], damping: &[z, z] };
    let r = analyse(&model, &pd(100.0, 140.0), &LoopOptions::default()).unwrap();
    assert!(r.stable);
    assert_eq!(r.modes[0].class, ModeClass::Phase);
    assert!(r.modes[0].peak_gain_db > 0.0);
    // k = 0: not in the loop, its open-loop pole is a closed-loop pole.
    let ol = C64::new(-z * 2.0, 2.0 * (1.0 - z * z).sqrt());
    assert_eq!(r.modes[1].pole, ol);
    assert_eq!(r.poles.len(), 6);
    assert_eq!(r.modes[1].peak_gain_db, f64::NEG_INFINITY);
}

#[test]
fn the_sampled_double_integrator_has_the_zoh_closed_form() {
    // P(z) = T²(z + 1)/(2J(z − 1)²); with C = K the characteristic polynomial is
    // (z − 1)² + K T²(z + 1)/(2J).
    let (j, t, k) = (10.0, 0.5, 4.0);
    let model = AxisModel { inertia: j, rigid_gain: 1.0, omega: &[], k: &[], damping: &[] };
    let opts = LoopOptions { sampling: Some(Sampling::new(t, 0.0).unwrap()), ..LoopOptions::default() };
    let r = analyse(&model, &Controller::new(k, vec![], vec![]).unwrap(), &opts).unwrap();
    let c = k * t * t / (2.0 * j);
    let (b, c0) = (c - 2.0, 1.0 + c);
    let disc = C64::new(b * b - 4.0 * c0, 0.0).sqrt();
    for root in [(-b + disc) / 2.0, (-b - disc) / 2.0] {
        assert!(r.poles.iter().any(|p| (p - root).norm() < 1e-12));
    }
    // |roots|² = 1 + c > 1: a P controller cannot stabilise it.
    assert!(!r.stable);
}

#[test]
fn a_fractional_delay_is_split_into_whole_periods_and_a_fraction() {
    let s = Sampling::new(0.1, 0.25).unwrap();
    assert_eq!(s.whole, 2);
    assert!((s.fraction - 0.5).abs() < 1e-12);
    assert_eq!(s.delay_poles(), 3);
    assert_eq!(Sampling::new(0.1, 0.3).unwrap().delay_poles(), 3);
    assert!(Sampling::new(0.0, 0.0).is_err());
}

#[test]
fn undamped_modes_and_improper_loops_are_refused() {
    let model = AxisModel { inertia: 1.0, rigid_gain: 1.0, omega: &[1.0], k: &[0.1], damping: &[0.0] };
    assert!(analyse(&model, &pd(1.0, 1.0), &LoopOptions::default()).is_err());
    let model = AxisModel { inertia: 1.0, rigid_gain: 1.0, omega: &[], k: &[], damping: &[] };
    let s2 = Controller::new(1.0, vec![C64::new(0.0, 0.0); 2], vec![]).unwrap();
    assert!(analyse(&model, &s2, &LoopOptions::default()).is_err());
}
