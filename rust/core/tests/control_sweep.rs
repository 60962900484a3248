//! Batched closed-loop runs: run_many against single runs, the summary's totals
//! by hand, settling on a sample grid, and plants over a portrait grid against
//! the closed form of a hub with one hinged panel.

use approx::assert_relative_eq;
use flexcraft_core::control::{axis_plant, grid_plants, run, run_many, AxisLaw, RunOptions, Settle, Summary};
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::phase::Plant;
use flexcraft_core::portrait::{Grid, Target, Workers};
use flexcraft_core::{Description, ElementKind, Translation};

fn plant(j: f64, modes: &[(f64, f64)]) -> Plant {
    let c: Vec<f64> = modes.iter().map(|m| (m.1 / j).sqrt()).collect();
    Plant::new(1, vec![1.0 / j], modes.iter().map(|m| m.0).collect(), vec![0.0; modes.len()], c.clone(), c).unwrap()
}

fn relay(torque: f64, deadband: f64) -> AxisLaw {
    AxisLaw::Relay { torque, deadband, hysteresis: 0.3 * deadband, lead: 2.0, min_on: 0.05 }
}

fn rest(p: &Plant, a0: f64, r0: f64) -> Vec<f64> {
    let mut x = vec![0.0; p.state_len()];
    x[0] = a0;
    x[1] = r0;
    x
}

#[test]
fn run_many_equals_single_runs_in_order_and_counts_by_hand() {
    let plants = vec![plant(100.0, &[(0.6, 2.0)]), plant(150.0, &[(0.9, 1.0), (3.0, 0.2)]), plant(80.0, &[])];
    let law = [relay(1.0, 0.01)];
    let x0: Vec<Vec<f64>> = plants.iter().map(|p| rest(p, 0.05, 0.0)).collect();
    let opts = RunOptions::default();
    let many = run_many(&plants, &law, &x0, 120.0, &opts, None).unwrap();
    for ((p, x), got) in plants.iter().zip(&x0).zip(many) {
        let r = run(p, &law, x, 120.0, &opts).unwrap();
        let s = got.unwrap();
        // Debug text, since the NaN settling time is unequal to itself.
        assert_eq!(format!("{s:?}"), format!("{:?}", Summary::of(p, x, &r, None).unwrap()));
        // Totals by hand from the run's own segments and switches.
        let on: f64 = r.bounds.windows(2).zip(&r.torques).map(|(w, t)| t.abs() * (w[1] - w[0])).sum();
        assert_relative_eq!(s.impulse[0], on, max_relative = 1e-14);
        let fired = r.switches.iter().filter(|w| w.state != 0).count();
        assert!(fired > 1 && s.firings == fired);
        assert_eq!(s.last_switch, r.switches.last().unwrap().time);
        for (i, e) in s.modal_energy.iter().enumerate() {
            let (q, v) = (r.state[2 + 2 * i], r.state[3 + 2 * i]);
            assert_relative_eq!(*e, 0.5 * (v * v + p.omega[i].powi(2) * q * q), max_relative = 1e-14);
        }
        assert!(s.settling.is_nan());
    }
}

#[test]
fn settling_is_the_first_sample_after_which_the_attitude_stays_in_the_band() {
    // A drift from −0.5 rad at 0.01 rad/s inside a 1 rad dead band (no firing):
    // α(t) = −0.5 + 0.01t enters |α| ≤ 0.2035 at t = 29.65 s, so the first
    // sample of the 0.5 s grid inside it is t = 30 s.
    let p = plant(100.0, &[]);
    let law = [relay(1.0, 1.0)];
    let x0 = vec![rest(&p, -0.5, 0.01)];
    let settle = Settle { band: 0.2035, samples: 81 };
    let s = run_many(std::slice::from_ref(&p), &law, &x0, 40.0, &RunOptions::default(), Some(&settle)).unwrap();
    let s = s.into_iter().next().unwrap().unwrap();
    assert_eq!(s.firings, 0);
    assert_relative_eq!(s.settling, 30.0, max_relative = 1e-14);
    // Already inside: 0; never inside by the end: NaN.
    let inside = Settle { band: 0.6, samples: 81 };
    let s = run_many(std::slice::from_ref(&p), &law, &x0, 40.0, &RunOptions::default(), Some(&inside)).unwrap();
    assert_eq!(s[0].as_ref().unwrap().settling, 0.0);
    let never = Settle { band: 0.05, samples: 81 };
    let s = run_many(std::slice::from_ref(&p), &law, &x0, 40.0, &RunOptions::default(), Some(&never)).unwrap();
    assert!(s[0].as_ref().unwrap().settling.is_nan());
    // A relay capture settles into its dead band.
    let flex = plant(100.0, &[(1.5, 0.5)]);
    let cap = run_many(
        std::slice::from_ref(&flex),
        &[relay(1.0, 0.01)],
        &[rest(&flex, 0.2, 0.0)],
        200.0,
        &RunOptions::default(),
        Some(&Settle { band: 0.012, samples: 2001 }),
    )
    .unwrap();
    let s = cap[0].as_ref().unwrap();
    assert!(s.settling > 5.0 && s.settling < 200.0, "settling {}", s.settling);
    let bad = Settle { band: 0.0, samples: 10 };
    assert!(run_many(&[p], &law, &x0, 40.0, &RunOptions::default(), Some(&bad)).unwrap()[0].is_err());
}

#[test]
fn a_failing_point_does_not_stop_the_others_and_threads_do_not_matter() {
    let plants = vec![plant(100.0, &[(0.6, 2.0)]), plant(100.0, &[(0.7, 2.0)]), plant(100.0, &[(0.8, 2.0)])];
    let mut x0: Vec<Vec<f64>> = plants.iter().map(|p| rest(p, 0.05, 0.0)).collect();
    x0[1].push(0.0); // wrong length for point 1 only
    let law = [relay(1.0, 0.01)];
    let opts = RunOptions::default();
    let out = run_many(&plants, &law, &x0, 60.0, &opts, None).unwrap();
    assert!(out[0].is_ok() && out[1].is_err() && out[2].is_ok());
    assert!(run_many(&plants, &law, &x0[..2], 60.0, &opts, None).is_err());
    let one = Workers::new(Some(1)).unwrap().install(|| run_many(&plants, &law, &x0, 60.0, &opts, None).unwrap());
    let two = Workers::new(Some(2)).unwrap().install(|| run_many(&plants, &law, &x0, 60.0, &opts, None).unwrap());
    assert_eq!(format!("{one:?}"), format!("{two:?}"));
}

/// Hub (J0 about z) with a point-like hinged panel: hinge 1 m out, CoM 1 m past
/// it, mass 2 kg, stiffness κ, hinge axis z, hub pinned. By hand (M = [[J, δ],
/// [δ, μ]], J = J0 + 8, δ = 4, μ = 2): ω² = κJ/(Jμ − δ²) = κ(J0 + 8)/(2J0),
/// k = δ²/(Jμ − δ²) = 8/J0.
fn hub_panel(j0: f64, kappa: f64) -> Description {
    let hub = [100.0, 10.0, 0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0, j0];
    let panel = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, kappa];
    Description::from_parts(
        Translation::Locked,
        vec![ElementKind::Hub, ElementKind::HingedPanel],
        &[&hub[..], &panel[..]],
    )
    .unwrap()
}

#[test]
fn grid_plants_follow_the_portrait_grid_and_the_closed_form() {
    let base = hub_panel(10.0, 50.0);
    let targets = vec![
        Target { name: "hub.inertia[2][2]".into(), indices: vec![9], scales: vec![1.0] },
        Target { name: "hinged_panel[0].stiffness".into(), indices: vec![29], scales: vec![1.0] },
    ];
    let (j0s, kappas) = (vec![10.0, 20.0], vec![30.0, 50.0, 80.0]);
    let grid = Grid::Product(vec![j0s.clone(), kappas.clone()]);
    let plants = grid_plants(&base, &targets, &grid, 2, 0.0, &ModalOptions::default()).unwrap();
    assert_eq!(plants.len(), 6);
    for (g, p) in plants.iter().enumerate() {
        let p = p.as_ref().unwrap();
        let (j0, kappa) = (j0s[g / 3], kappas[g % 3]);
        let j = j0 + 8.0;
        assert_relative_eq!(p.rigid[0], 1.0 / j, max_relative = 1e-12);
        assert_relative_eq!(p.omega[0].powi(2), kappa * j / (2.0 * j0), max_relative = 1e-12);
        assert_relative_eq!(p.input[0].powi(2) * j, 8.0 / j0, max_relative = 1e-12);
        assert_eq!(p.input, p.output);
        // The same as the modal solution of the description built at that point.
        let direct =
            axis_plant(&ModalSolution::compute(&hub_panel(j0, kappa), &ModalOptions::default()).unwrap().axis(2), 0.0)
                .unwrap();
        assert_eq!(*p, direct);
    }
    // No target: the base alone; a bad axis and damping are errors.
    let alone = grid_plants(&base, &[], &grid, 2, 0.0, &ModalOptions::default()).unwrap();
    assert_eq!(alone.len(), 1);
    assert!(grid_plants(&base, &[], &grid, 5, 0.0, &ModalOptions::default()).is_err());
    let damped = grid_plants(&base, &targets, &grid, 2, 1.5, &ModalOptions::default()).unwrap();
    assert!(damped.iter().all(|p| p.is_err()));
}
