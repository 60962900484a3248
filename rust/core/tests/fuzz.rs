//! Bounded fuzzing of the core entry points (proptest, fixed seed).
//!
//! Every entry point reachable from Python takes arbitrary numbers: element
//! kinds, offsets and parameters (NaN, ±inf, zero, negative, 1e±300, mismatched
//! lengths), sweep targets and grids, polynomial coefficients, plants and laws.
//! Each call must return `Ok` or `Err`, never panic (proptest turns a panic
//! into a failing case) and never loop without bound; when it returns `Ok`,
//! every number it returns must be finite (no silent NaN).
//!
//! Inputs are valid spacecraft with a few parameters replaced by hostile
//! values, so that most cases get past the first check and reach the solvers.
//! The seed is fixed and the case counts small: the whole file runs in
//! seconds and is part of the ordinary `cargo test`. For a long run,
//! `FLEXCRAFT_FUZZ_SCALE=k` multiplies every case count by k and
//! `FLEXCRAFT_FUZZ_SEED=n` draws from another seed.

use flexcraft_core::assembly::{condensed_model, lagrange_model};
use flexcraft_core::control::{run, AxisLaw, RunOptions};
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::phase::{propagate, sample, Plant};
use flexcraft_core::portrait::{Carry, Grid, PortraitOptions, Sweep, Target};
use flexcraft_core::structured::{self, ElementCache, StructuredOptions};
use flexcraft_core::transfer::structure::structure_polynomials;
use flexcraft_core::transfer::{from_transfer_function, in_s, partial_fractions, polynomials, Options};
use flexcraft_core::{Description, ElementKind, Translation};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

// -- generators --------------------------------------------------------------------

/// A valid parameter block of each kind (the README's example file).
fn base(kind: ElementKind) -> Vec<f64> {
    match kind {
        ElementKind::Hub => vec![1000.0, 900.0, 0.0, 0.0, 0.0, 800.0, 0.0, 0.0, 0.0, 600.0],
        ElementKind::SolarPanel => vec![
            0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 20.0, 20.0, 10.0, 10.0, 2.5, 2.5, 1.0, -1.0, 2000.0,
            2000.0, 500.0, 500.0, 300.0,
        ],
        ElementKind::Platform => vec![
            0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.5, 5000.0, 3000.0, 50.0, 5.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 8.0, 0.0,
            0.0, 0.0,
        ],
        ElementKind::HingedPanel => vec![
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.5, 0.0, 0.0, 100.0, 33.3, 0.0, 0.0, 0.0, 75.0, 0.0, 0.0, 0.0, 108.3, 300.0,
        ],
        // Four elements, second plane and torsion, a tip body.
        ElementKind::Beam => vec![
            0.0, 0.0, -1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, 5.0, 2.0, 1e4, 2e4, 500.0, 0.1, 3.0, 0.2, 0.0, 0.0, 0.0,
            0.2, 0.0, 0.0, 0.0, 0.3, 4.0,
        ],
        // Two cantilever modes (0.5 Hz and 2 Hz) of a 100 kg appendage.
        ElementKind::ModalAppendage => vec![
            -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 100.0, -2.0, 0.0, 0.0, 50.0, 0.0, 0.0, 0.0,
            50.0, 0.0, 0.0, 0.0, 10.0, 0.5, 2.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0,
        ],
    }
}

/// Number of parameters of `base(kind)`.
fn n_params(kind: ElementKind) -> usize {
    kind.n_params(kind.modes(base(kind).len()).unwrap_or(0))
}

/// The hostile values: non-finite, signed zeros, extremes of the range.
const SPECIAL: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    -1.0,
    1e300,
    -1e300,
    1e-300,
    -1e-300,
    f64::MAX,
    f64::MIN_POSITIVE,
    1e-12,
    1e12,
];

/// A replacement for one value: mostly kept, else special, scaled by 10^±12
/// or arbitrary.
fn mutate(x: f64, choice: u8, special: usize, exponent: i32, arbitrary: f64) -> f64 {
    match choice {
        0..=11 => x,
        12 | 13 => SPECIAL[special % SPECIAL.len()],
        14 => x * 10f64.powi(exponent),
        _ => arbitrary,
    }
}

fn mutation() -> impl Strategy<Value = (u8, usize, i32, f64)> {
    (0u8..16, 0usize..SPECIAL.len(), -12i32..=12, -1e3f64..1e3)
}

fn hostile() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1e3f64..1e3,
        1 => (0usize..SPECIAL.len()).prop_map(|i| SPECIAL[i]),
        1 => (-300i32..=300).prop_map(|e| 10f64.powi(e)),
    ]
}

fn kind() -> impl Strategy<Value = ElementKind> {
    prop_oneof![
        Just(ElementKind::SolarPanel),
        Just(ElementKind::Platform),
        Just(ElementKind::HingedPanel),
        Just(ElementKind::Beam),
        Just(ElementKind::ModalAppendage),
    ]
}

fn translation() -> impl Strategy<Value = Translation> {
    prop_oneof![Just(Translation::Free), Just(Translation::Locked)]
}

/// A spacecraft of up to six appendages with some parameters mutated, as
/// (translation, kinds, per-element parameters).
fn spacecraft() -> impl Strategy<Value = (Translation, Vec<ElementKind>, Vec<Vec<f64>>)> {
    (translation(), prop::collection::vec(kind(), 0..6))
        .prop_flat_map(|(t, rest)| {
            let mut kinds = vec![ElementKind::Hub];
            kinds.extend(rest);
            let sizes: Vec<usize> = kinds.iter().map(|&k| n_params(k)).collect();
            let muts = sizes.iter().map(|&n| prop::collection::vec(mutation(), n)).collect::<Vec<_>>();
            (Just(t), Just(kinds), muts)
        })
        .prop_map(|(t, kinds, muts)| {
            let params = kinds
                .iter()
                .zip(&muts)
                .map(|(k, m)| base(*k).iter().zip(m).map(|(&x, &(c, s, e, a))| mutate(x, c, s, e, a)).collect())
                .collect();
            (t, kinds, params)
        })
}

fn description(t: Translation, kinds: &[ElementKind], params: &[Vec<f64>]) -> flexcraft_core::Result<Description> {
    let parts: Vec<&[f64]> = params.iter().map(Vec::as_slice).collect();
    Description::from_parts(t, kinds.to_vec(), &parts)
}

// -- checks --------------------------------------------------------------------------

fn finite(what: &str, values: impl IntoIterator<Item = f64>) -> Result<(), TestCaseError> {
    for (i, v) in values.into_iter().enumerate() {
        prop_assert!(v.is_finite(), "{what}[{i}] = {v} returned inside Ok");
    }
    Ok(())
}

/// A positive integer from the environment variable `name`.
fn env_number(name: &str) -> Option<u64> {
    std::env::var(name)
        .ok()
        .map(|v| v.trim().parse().unwrap_or_else(|_| panic!("{name} must be an integer, got {v:?}")))
}

/// Run `cases` cases of `strategy` through `test` from a fixed seed (see the
/// module notes for a longer run).
fn fuzz<S: Strategy>(cases: u32, strategy: S, test: impl Fn(S::Value) -> Result<(), TestCaseError>)
where
    S::Value: std::fmt::Debug,
{
    let scale = env_number("FLEXCRAFT_FUZZ_SCALE").unwrap_or(1);
    let cases = u32::try_from(u64::from(cases) * scale).unwrap_or(u32::MAX);
    let rng = match env_number("FLEXCRAFT_FUZZ_SEED") {
        Some(seed) => {
            let mut bytes = [0u8; 32];
            bytes[..8].copy_from_slice(&seed.to_le_bytes());
            TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
        }
        None => TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    };
    let config = Config { cases, failure_persistence: None, max_shrink_iters: 2000, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, rng);
    if let Err(e) = runner.run(&strategy, test) {
        panic!("{e}");
    }
}

fn check_modal(desc: &Description, opts: &ModalOptions) -> Result<(), TestCaseError> {
    let structured_opts = StructuredOptions { modal: *opts, ..StructuredOptions::default() };
    let dense = ModalSolution::compute(desc, opts);
    let structured = structured::compute(desc, &structured_opts, &mut ElementCache::new());
    for sol in [dense, structured].into_iter().flatten() {
        finite("omega", sol.omega.iter().copied())?;
        prop_assert!(sol.omega.windows(2).all(|w| w[0] <= w[1]), "omega not ascending: {:?}", sol.omega);
        finite("participation", sol.participation.iter().copied())?;
        finite("mechanisms", sol.mechanisms.iter().copied())?;
        finite("inertia", sol.inertia.iter().copied())?;
        finite("shapes", sol.shapes.iter().copied())?;
        for a in 0..3 {
            let ax = sol.axis(a);
            prop_assert!(ax.inertia.is_finite() && ax.inertia > 0.0, "J_{a} = {}", ax.inertia);
            finite("k", ax.k.iter().copied())?;
            finite("mechanism_k", ax.mechanism_k.iter().copied())?;
            prop_assert!(ax.k.iter().all(|&k| k >= 0.0), "negative k {:?}", ax.k);
        }
    }
    Ok(())
}

// -- the entry points ------------------------------------------------------------------

#[test]
fn description_takes_any_offsets_and_lengths() {
    let strategy = (
        translation(),
        (0usize..6, prop::collection::vec(kind(), 0..5)),
        (
            prop_oneof![3 => Just(0i64), 1 => -1i64..=1],
            prop::collection::vec(prop_oneof![2 => Just(0i64), 1 => -40i64..40], 7),
        ),
        (any::<bool>(), any::<bool>()),
        prop::collection::vec(hostile(), 0..80),
    );
    fuzz(1024, strategy, |(t, (hub_at, mut kinds), (extra, deltas), (cumulative, fit), mut params)| {
        // The hub mostly first, sometimes last, sometimes missing.
        match hub_at {
            0..=3 => kinds.insert(0, ElementKind::Hub),
            4 => kinds.push(ElementKind::Hub),
            _ => {}
        }
        // Offsets near the right ones (cumulative block sizes, each off by a
        // delta) or near the right block sizes without accumulating; one entry
        // per element and one more, give or take one.
        let n_offsets = (kinds.len() as i64 + 1 + extra).max(0) as usize;
        let mut offsets = Vec::with_capacity(n_offsets);
        let mut at = 0i64;
        for (j, d) in deltas.iter().cycle().take(n_offsets).enumerate() {
            let size = kinds.get(j.wrapping_sub(1)).map_or(0, |&k| n_params(k) as i64);
            at = if cumulative { at + size + d } else { size + d };
            offsets.push(at.max(0) as usize);
        }
        if fit {
            // Make the last offset match, so the checks after that one run.
            params.resize(offsets.last().copied().unwrap_or(0), 1.0);
        }
        if let Ok(desc) = Description::new(t, kinds, offsets, params) {
            let _ = lagrange_model(&desc);
            check_modal(&desc, &ModalOptions::default())?;
        }
        Ok(())
    });
}

#[test]
fn lagrange_and_modal_models_take_hostile_parameters() {
    let strategy = (spacecraft(), hostile());
    fuzz(384, strategy, |((t, kinds, params), cluster_tol)| {
        let Ok(desc) = description(t, &kinds, &params) else { return Ok(()) };
        for model in [lagrange_model(&desc), condensed_model(&desc)].into_iter().flatten() {
            finite("mass", model.mass.iter().copied())?;
            finite("stiffness", model.stiffness.iter().copied())?;
        }
        check_modal(&desc, &ModalOptions::default())?;
        check_modal(&desc, &ModalOptions { cluster_tol })
    });
}

/// The hub of the minimal cases the 40× runs found (seeds 11 and 12).
const FOUND_HUB: [f64; 10] = [1000.0, 900.0, 0.0, 0.0, 0.0, 800.0, 0.0, 0.0, 0.0, 600.0];

#[test]
fn a_condensation_that_overflows_is_an_error_naming_the_element() {
    // A hinged panel of stiffness 1.8e308: its blocks are finite, its condensed
    // stiffness was ∞ inside Ok (seed 12 at 40×).
    let panel =
        [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.5, 0.0, 0.0, 100.0, 33.3, 0.0, 0.0, 0.0, 75.0, 0.0, 0.0, 0.0, 108.3, f64::MAX];
    let desc = description(
        Translation::Free,
        &[ElementKind::Hub, ElementKind::HingedPanel],
        &[FOUND_HUB.to_vec(), panel.to_vec()],
    )
    .expect("finite parameters");
    let err = condensed_model(&desc).expect_err("an overflowing condensation").to_string();
    assert!(err.contains("hinged_panel[0]") && err.contains("overflows"), "{err}");
}

#[test]
fn overflowing_transfer_polynomials_are_an_error() {
    // A 4-element beam 5e-7 m long: its frequencies span so far that the
    // polynomials' coefficients were NaN inside Ok (seed 11 at 40×).
    let beam = [
        0.0, 0.0, -1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, 5e-7, 2.0, 10000.0, 20000.0, 500.0, 0.1, 3.0, 0.2, 0.0, 0.0,
        0.0, 0.2, 0.0, 0.0, 0.0, 0.3, 4.0,
    ];
    let desc =
        description(Translation::Locked, &[ElementKind::Hub, ElementKind::Beam], &[FOUND_HUB.to_vec(), beam.to_vec()])
            .expect("finite parameters");
    let err = structure_polynomials(&desc, 0).expect_err("overflowing coefficients").to_string();
    assert!(err.contains("overflow") && err.contains("partial-fraction"), "{err}");
}

#[test]
fn description_set_rejects_what_new_rejects() {
    fuzz(256, (spacecraft(), 0usize..200, hostile()), |((t, kinds, params), index, value)| {
        let Ok(mut desc) = description(t, &kinds, &params) else { return Ok(()) };
        if desc.set(index, value).is_ok() {
            prop_assert!(value.is_finite());
            check_modal(&desc, &ModalOptions::default())?;
        }
        Ok(())
    });
}

#[test]
fn portrait_sweeps_take_hostile_targets_grids_and_options() {
    let target = (
        prop::collection::vec(0usize..120, 0..3),
        prop::collection::vec(prop_oneof![Just(1.0), Just(-1.0), hostile()], 0..3),
        prop::collection::vec(hostile(), 0..4),
    );
    let opts = (prop::collection::vec(0usize..4, 0..4), hostile(), hostile(), prop::option::of(0usize..3), hostile());
    let strategy = (spacecraft(), prop::collection::vec(target, 0..3), any::<bool>(), opts);
    fuzz(192, strategy, |((t, kinds, params), targets, points, (axes, f, t_ref, track, mac_min))| {
        let Ok(base) = description(t, &kinds, &params) else { return Ok(()) };
        let (targets, columns): (Vec<Target>, Vec<Vec<f64>>) = targets
            .into_iter()
            .enumerate()
            .map(|(i, (indices, scales, values))| (Target { name: format!("p{i}"), indices, scales }, values))
            .unzip();
        let grid = if points { Grid::Points(columns) } else { Grid::Product(columns) };
        let opts = PortraitOptions { axes, f, reference_time: t_ref, track, mac_min, ..PortraitOptions::default() };
        let Ok(sweep) = Sweep::new(base, targets, grid, opts) else { return Ok(()) };
        let n = sweep.n_points();
        let mut carry = Carry::default();
        if let Ok(chunk) = sweep.run(0..n, &mut carry) {
            prop_assert_eq!(chunk.index.len(), n);
            finite("portrait omega", chunk.omega.iter().copied())?;
            finite("portrait k", chunk.k.iter().copied())?;
            finite("portrait alpha_c", chunk.alpha_c.iter().copied())?;
        }
        // Ranges outside the grid are errors, not panics.
        let _ = sweep.run(n..n + 1, &mut Carry::default());
        #[allow(clippy::reversed_empty_ranges)]
        let _ = sweep.run(1..0, &mut Carry::default());
        Ok(())
    });
}

#[test]
fn transfer_route_takes_hostile_coefficients() {
    let coeffs = || prop::collection::vec(hostile(), 0..8);
    let opts = (hostile(), hostile(), hostile(), hostile());
    let strategy = (coeffs(), coeffs(), hostile(), opts);
    fuzz(512, strategy, |(a, b, g, (cluster_tol, precision, rtol, k_tol))| {
        let opts = Options { cluster_tol, precision, rtol, k_tol };
        let n = a.len().min(b.len());
        if let Ok(p) = polynomials(&a[..n], &b[..n], g) {
            finite("C", p.c.iter().copied())?;
            finite("D", p.d.iter().copied())?;
            let (num, den) = in_s(&p);
            let _ = from_transfer_function(&num, &den, 1e-12, &opts);
            let _ = partial_fractions(&p.c, &p.d, &Options::default());
        }
        for pf in
            [partial_fractions(&a, &b, &opts), from_transfer_function(&a, &b, g.abs(), &opts)].into_iter().flatten()
        {
            finite("omega", pf.omega.iter().copied())?;
            finite("k", pf.k.iter().copied())?;
            prop_assert!(pf.rigid_gain.is_finite(), "rigid gain {}", pf.rigid_gain);
        }
        Ok(())
    });
}

#[test]
fn structure_polynomials_take_hostile_spacecraft() {
    fuzz(192, (spacecraft(), 0usize..5), |((t, kinds, params), axis)| {
        let Ok(desc) = description(t, &kinds, &params) else { return Ok(()) };
        if let Ok((p, inertia)) = structure_polynomials(&desc, axis) {
            prop_assert!(axis < 3);
            finite("C", p.c.iter().copied())?;
            finite("D", p.d.iter().copied())?;
            prop_assert!(inertia.is_finite() && inertia > 0.0, "J = {inertia}");
        }
        Ok(())
    });
}

#[test]
fn propagation_and_closed_loop_take_hostile_plants() {
    let vals = |n: usize| prop::collection::vec(hostile(), 0..n);
    let plant = (1usize..4, vals(10), prop::collection::vec(0.01f64..100.0, 0..4), vals(4), vals(12), vals(12));
    let law = (0u8..2, prop::collection::vec(hostile(), 7));
    let strategy = (plant, vals(12), vals(8), vals(6), prop::collection::vec(law, 0..4), 0.0f64..50.0);
    fuzz(384, strategy, |((axes, rigid, omega, zeta, input, output), x0, torques, dt, laws, t_end)| {
        // Lengths drawn freely are almost never consistent: also try the
        // consistent ones, keeping the drawn values where they fit.
        let n = omega.len();
        let fit = |v: &[f64], len: usize| (0..len).map(|i| v.get(i).copied().unwrap_or(0.5)).collect::<Vec<_>>();
        let plants = [
            Plant::new(axes, rigid.clone(), omega.clone(), zeta.clone(), input.clone(), output.clone()),
            Plant::new(
                axes,
                fit(&rigid, axes * axes),
                omega.clone(),
                fit(&zeta, n).iter().map(|z| z.abs().fract()).collect(),
                fit(&input, n * axes),
                fit(&output, n * axes),
            ),
        ];
        for plant in plants.iter().flatten() {
            let s = plant.state_len();
            for state in [x0.clone(), fit(&x0, s)] {
                if let Ok(p) = propagate(plant, &state, &torques, &dt) {
                    finite("attitude", p.attitude)?;
                    finite("state", p.state)?;
                }
                let steps = dt.len();
                let tq = fit(&torques, steps * plant.axes);
                let _ = propagate(plant, &state, &tq, &dt.iter().map(|h| h.abs().min(1e3)).collect::<Vec<_>>());
                let mut bounds = vec![0.0];
                bounds.extend(dt.iter().scan(0.0, |acc, h| {
                    *acc += h.abs().min(10.0);
                    Some(*acc)
                }));
                let _ = sample(plant, &state, &bounds, &tq, &[0.0, bounds[bounds.len() - 1]]);
                let laws: Vec<AxisLaw> = laws
                    .iter()
                    .map(|(kind, p)| match kind {
                        0 => {
                            AxisLaw::Relay { torque: p[0], deadband: p[1], hysteresis: p[2], lead: p[3], min_on: p[4] }
                        }
                        _ => AxisLaw::Pwpf {
                            torque: p[0],
                            kp: p[1],
                            kd: p[2],
                            gain: p[3],
                            time_constant: p[4],
                            on: p[5],
                            off: p[6],
                        },
                    })
                    .collect();
                let opts = RunOptions { max_switches: 200, ..RunOptions::default() };
                if let Ok(r) = run(plant, &laws, &state, t_end, &opts) {
                    finite("bounds", r.bounds)?;
                    finite("run state", r.state)?;
                }
            }
        }
        Ok(())
    });
}

#[test]
fn the_unmutated_spacecraft_solve() {
    // Otherwise the mutations above would explore nothing past the first check.
    for kind in [
        ElementKind::SolarPanel,
        ElementKind::Platform,
        ElementKind::HingedPanel,
        ElementKind::Beam,
        ElementKind::ModalAppendage,
    ] {
        let desc =
            description(Translation::Free, &[ElementKind::Hub, kind], &[base(ElementKind::Hub), base(kind)]).unwrap();
        let sol = ModalSolution::compute(&desc, &ModalOptions::default()).unwrap();
        assert!(sol.n_modes() > 0, "{kind:?}");
    }
}

#[test]
fn offsets_beyond_the_parameters_are_an_error() {
    // Hub block [0, 10) passes its length check, but only 5 values exist.
    let kinds = vec![ElementKind::Hub, ElementKind::HingedPanel];
    let r = Description::new(Translation::Free, kinds, vec![0, 10, 5], vec![1.0; 5]);
    assert!(r.is_err());
}
