//! Closed-form checks of the exact propagation, the event search and the relay.

use approx::assert_relative_eq;
use flexcraft_core::control::{run, AxisLaw, RunOptions};
use flexcraft_core::phase::{first_event, propagate, sample, EventOptions, Oscillation, Plant, Signal};

/// Single-axis plant with J, g = 1, modes (ω_i, k_i, ζ_i).
fn axis_plant(j: f64, modes: &[(f64, f64, f64)]) -> Plant {
    let c: Vec<f64> = modes.iter().map(|m| (m.1 / j).sqrt()).collect();
    Plant::new(1, vec![1.0 / j], modes.iter().map(|m| m.0).collect(), modes.iter().map(|m| m.2).collect(), c.clone(), c)
        .unwrap()
}

#[test]
fn step_from_rest_matches_eq_22_23() {
    let (j, torque) = (500.0, 2.0);
    let modes = [(0.7, 3.0, 0.0), (2.3, 0.4, 0.0)];
    let p = axis_plant(j, &modes);
    let f = torque / j;
    for &t in &[0.3, 1.7, 12.5] {
        let mut s = vec![0.0; p.state_len()];
        p.step(&mut s, &[torque], t);
        assert_relative_eq!(s[0], 0.5 * f * t * t, max_relative = 1e-14);
        assert_relative_eq!(s[1], f * t, max_relative = 1e-14);
        for (i, &(w, k, _)) in modes.iter().enumerate() {
            let c = (k / j).sqrt();
            let ac = f * k / (w * w);
            assert_relative_eq!(c * s[2 + 2 * i], ac * (1.0 - (w * t).cos()), epsilon = 1e-15, max_relative = 1e-12);
            assert_relative_eq!(c * s[3 + 2 * i], w * ac * (w * t).sin(), epsilon = 1e-15, max_relative = 1e-12);
        }
    }
}

#[test]
fn damped_step_matches_closed_form() {
    let (w, k, z) = (1.3, 2.0, 0.05);
    let p = axis_plant(1.0, &[(w, k, z)]);
    let (sg, wd) = (z * w, w * (1.0 - z * z).sqrt());
    let s = k.sqrt() / (w * w); // static η with b = √k, Γ = 1
    for &t in &[0.5, 4.0, 40.0] {
        let mut x = vec![0.0; 4];
        p.step(&mut x, &[1.0], t);
        let eta = s * (1.0 - (-sg * t).exp() * ((wd * t).cos() + sg / wd * (wd * t).sin()));
        assert_relative_eq!(x[2] * k.sqrt(), eta * k.sqrt(), max_relative = 1e-12);
    }
}

#[test]
fn propagation_composes_over_many_intervals() {
    let p = axis_plant(80.0, &[(0.4, 1.5, 0.01), (3.1, 0.2, 0.0), (11.0, 0.05, 0.002)]);
    let n = 400;
    let dt: Vec<f64> = (0..n).map(|k| 0.01 + 0.07 * ((k * 37 % 11) as f64)).collect();
    let tq: Vec<f64> = (0..n).map(|k| [1.0, 0.0, -1.0, 0.5][k % 4]).collect();
    let x0 = vec![0.01, -0.002, 0.003, 0.0, -0.001, 0.02, 0.0, 0.0];
    let prop = propagate(&p, &x0, &tq, &dt).unwrap();
    // Step by step through halves of each interval: the same states.
    let mut s = x0.clone();
    for k in 0..n {
        p.step(&mut s, &[tq[k]], dt[k] / 2.0);
        p.step(&mut s, &[tq[k]], dt[k] / 2.0);
        let (att, rate) = p.sensor(&s);
        assert_relative_eq!(prop.attitude[k + 1], att[0], epsilon = 1e-13, max_relative = 1e-11);
        assert_relative_eq!(prop.rate[k + 1], rate[0], epsilon = 1e-13, max_relative = 1e-11);
    }
    for (a, b) in prop.state.iter().zip(&s) {
        assert_relative_eq!(*a, *b, epsilon = 1e-13, max_relative = 1e-11);
    }
    // sample() at the boundaries gives the same sensor values.
    let mut bounds = vec![0.0];
    for h in &dt {
        bounds.push(bounds.last().unwrap() + h);
    }
    let t_eval: Vec<f64> = bounds.iter().step_by(7).copied().collect();
    let states = sample(&p, &x0, &bounds, &tq, &t_eval).unwrap();
    for (j, row) in states.chunks(p.state_len()).enumerate() {
        let (att, _) = p.sensor(row);
        assert_relative_eq!(att[0], prop.attitude[7 * j], epsilon = 1e-12, max_relative = 1e-10);
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    assert!(Plant::new(1, vec![1.0], vec![0.0], vec![0.0], vec![1.0], vec![1.0]).is_err());
    assert!(Plant::new(1, vec![1.0], vec![1.0], vec![1.0], vec![1.0], vec![1.0]).is_err());
    assert!(Plant::new(4, vec![1.0; 16], vec![], vec![], vec![], vec![]).is_err());
    let p = axis_plant(1.0, &[(1.0, 1.0, 0.0)]);
    assert!(propagate(&p, &[0.0; 3], &[1.0], &[1.0]).is_err());
    assert!(propagate(&p, &[0.0; 4], &[1.0], &[-1.0]).is_err());
    assert!(sample(&p, &[0.0; 4], &[0.0, 1.0], &[1.0], &[0.5, 0.2]).is_err());
    assert!(sample(&p, &[0.0; 4], &[0.0, 1.0], &[1.0], &[2.0]).is_err());
}

#[test]
fn event_search_finds_a_narrow_dip_first() {
    // S = 0.4999 + 0.5 cos 50t dips below zero only where cos 50t < −0.9998.
    let s = Signal {
        poly: [0.4999, 0.0, 0.0],
        osc: vec![Oscillation { a: 0.5, b: 0.0, sigma: 0.0, wd: 50.0 }],
        ..Signal::default()
    };
    let (t, idx) = first_event(&[s], 1.0, &EventOptions::default()).unwrap().unwrap();
    let want = (std::f64::consts::PI - (0.9998f64).acos()) / 50.0;
    assert_eq!(idx, 0);
    assert_relative_eq!(t, want, max_relative = 1e-9);
    // A signal that stays positive has no event.
    let far = Signal {
        poly: [0.51, 0.0, 0.0],
        osc: vec![Oscillation { a: 0.5, b: 0.0, sigma: 0.0, wd: 50.0 }],
        ..Signal::default()
    };
    assert!(first_event(&[far], 10.0, &EventOptions::default()).unwrap().is_none());
    // The earlier of two signals wins: 1 − t² (root 1) and 2 − t (root 2).
    let a = Signal { poly: [1.0, 0.0, -1.0], ..Signal::default() };
    let b = Signal { poly: [2.0, -1.0, 0.0], ..Signal::default() };
    let (t, idx) = first_event(&[b, a], 5.0, &EventOptions::default()).unwrap().unwrap();
    assert_eq!(idx, 1);
    assert_relative_eq!(t, 1.0, max_relative = 1e-11);
}

/// Classic rigid-body relay limit cycle with lead τ and hysteresis h: rate
/// ω = h/(2τ), pulse t_p = h/(fτ), period 2t_p + 4(δ − τω)/ω.
#[test]
fn rigid_relay_limit_cycle_period() {
    let (j, torque, db, hy, tau) = (100.0, 1.0, 0.01, 0.004, 2.0);
    let f = torque / j;
    let p = Plant::new(1, vec![1.0 / j], vec![], vec![], vec![], vec![]).unwrap();
    let law = AxisLaw::Relay { torque, deadband: db, hysteresis: hy, lead: tau, min_on: 0.0 };
    let w = hy / (2.0 * tau);
    let tp = hy / (f * tau);
    let period = 2.0 * tp + 4.0 * (db - tau * w) / w;
    let r = run(&p, &[law], &[0.0, 1.05 * w], 200.0 * period, &RunOptions::default()).unwrap();
    let ons: Vec<f64> = r.switches.iter().filter(|s| s.state != 0).map(|s| s.time).collect();
    let offs: Vec<f64> = r.switches.iter().filter(|s| s.state == 0).map(|s| s.time).collect();
    let n = ons.len();
    assert!(n > 60);
    assert_relative_eq!(ons[n - 1] - ons[n - 3], period, max_relative = 1e-6);
    let last_off = offs.iter().rev().find(|&&t| t > ons[n - 2] && t < ons[n - 1]).unwrap();
    assert_relative_eq!(last_off - ons[n - 2], tp, max_relative = 1e-6);
}

/// Minimum impulse bit cycle: every pulse lasts the minimum on-time t_m and
/// reverses the drift rate ω = f t_m/2; the period is 2t_m + 4(δ − τω)/ω.
#[test]
fn minimum_impulse_limit_cycle_is_exact() {
    let (j, torque, db, tau, tm) = (50.0, 0.5, 0.02, 1.0, 0.4);
    let f = torque / j;
    let w = f * tm / 2.0;
    let p = Plant::new(1, vec![1.0 / j], vec![], vec![], vec![], vec![]).unwrap();
    let law = AxisLaw::Relay { torque, deadband: db, hysteresis: 0.0, lead: tau, min_on: tm };
    let r = run(&p, &[law], &[0.0, w], 2000.0, &RunOptions::default()).unwrap();
    let t1 = (db - tau * w) / w;
    let coast = 2.0 * (db - tau * w) / w;
    for (k, s) in r.switches.iter().take(20).enumerate() {
        let cycle = (k / 2) as f64;
        let want = t1 + cycle * (tm + coast) + if k % 2 == 1 { tm } else { 0.0 };
        assert_relative_eq!(s.time, want, max_relative = 1e-10);
        assert_eq!(
            s.state,
            if k % 2 == 1 {
                0
            } else if k % 4 == 0 {
                -1
            } else {
                1
            }
        );
    }
}
