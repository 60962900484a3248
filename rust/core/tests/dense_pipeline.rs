//! The dense route's per-point pipeline gives the general modal solution at
//! every point, to the dense solve's own rounding: every bundled example, the
//! bench craft and random craft, lines of every kind of swept parameter and a
//! 2-D grid, frequency order and tracked order (labels as the MAC tracker gives
//! them on the general solution's shapes); points it cannot take (soft modes)
//! go to the general solution and agree as well.

use flexcraft_core::modal::{AxisModel, ModalOptions, ModalSolution};
use flexcraft_core::portrait::tracking::{match_modes, DEFAULT_MAC_MIN};
use flexcraft_core::portrait::{Carry, Grid, PortraitOptions, Sweep, SweepStats, Target, Workers};
use flexcraft_core::structured::Solver;
use flexcraft_core::{Description, ElementKind, Translation};

mod common;
#[path = "../../../benches/flat.rs"]
mod flat;

use common::{every, run_chunks};

/// Relative agreement asked of ω, and of k normwise per mode.
const TOL: f64 = 1e-12;

/// Points of the loop models' lines.
const LOOP_POINTS: usize = 7;

/// Backward error of a dense symmetric solve, in units of the largest ω².
const ROUNDING: f64 = 64.0 * f64::EPSILON;

/// The values a test sweeps a parameter over: a drive angle's degrees, or
/// factors of its base value (kept inside the physical range: an inertia
/// entry moves only the way its triangle inequality allows).
#[derive(Debug, Clone, Copy)]
enum Span {
    Angle,
    Factor(f64, f64),
}

impl Span {
    /// The value at `t` in [0, 1] for a base value `v0`.
    fn at(self, v0: f64, t: f64) -> f64 {
        match self {
            Span::Angle => 180.0 * t,
            Span::Factor(lo, hi) => v0 * (lo + (hi - lo) * t),
        }
    }
}

/// The parameters a test sweeps on `desc`: (target, base value, span, whether
/// the dense route updates the swept elements from terms instead of
/// rebuilding them; `None` where that depends on the craft).
fn parameters(desc: &Description) -> Vec<(Target, f64, Span, Option<bool>)> {
    let wide = Span::Factor(0.6, 1.4);
    let slots = [
        (ElementKind::Hub, 0, wide, Some(true)),
        (ElementKind::Hub, 9, wide, Some(true)),
        (ElementKind::SolarPanel, 9, Span::Angle, Some(true)),
        // A solar panel's massless combination: its masses are updated in the
        // base's condensed coordinates, its springs (which move it) rebuilt.
        (ElementKind::SolarPanel, 10, wide, Some(true)),
        (ElementKind::SolarPanel, 20, wide, Some(false)),
        (ElementKind::SolarPanel, 22, wide, Some(false)),
        (ElementKind::SolarPanel, 14, Span::Factor(0.9, 1.1), Some(false)),
        (ElementKind::Platform, 6, Span::Factor(0.8, 1.2), Some(false)),
        (ElementKind::Platform, 7, wide, Some(true)),
        (ElementKind::Platform, 8, wide, Some(true)),
        (ElementKind::Platform, 9, wide, Some(true)),
        (ElementKind::Platform, 10, Span::Factor(0.98, 1.0), None),
        (ElementKind::HingedPanel, 6, Span::Factor(0.9, 1.1), Some(false)),
        (ElementKind::HingedPanel, 9, wide, Some(true)),
        (ElementKind::HingedPanel, 10, Span::Factor(1.0, 1.02), None),
        (ElementKind::HingedPanel, 19, wide, Some(true)),
    ];
    slots.iter().filter_map(|&(k, s, span, up)| every(desc, k, s).map(|(t, v)| (t, v, span, up))).collect()
}

/// The cold dense solution at `values` of `targets`.
fn cold(base: &Description, targets: &[Target], values: &[f64]) -> ModalSolution {
    let mut d = base.clone();
    for (t, v) in targets.iter().zip(values) {
        for (&i, &s) in t.indices.iter().zip(&t.scales) {
            d.set(i, s * v).unwrap();
        }
    }
    ModalSolution::compute(&d, &ModalOptions::default()).expect("cold solution")
}

/// Run `grid` over `targets` on the dense route (tracked along the last axis
/// when `track`) and compare every point with the cold solution; the counts.
fn check(name: &str, base: &Description, targets: Vec<Target>, grid: Grid, track: bool) -> SweepStats {
    let n_axes = match &grid {
        Grid::Product(l) => l.len(),
        Grid::Points(_) => 1,
    };
    let opts =
        PortraitOptions { track: track.then_some(n_axes - 1), solver: Solver::Dense, ..PortraitOptions::default() };
    let sweep = Sweep::new(base.clone(), targets.clone(), grid, opts).expect("sweep");
    let mut carry = Carry::default();
    let out = Workers::new(Some(1)).unwrap().install(|| sweep.run(0..sweep.n_points(), &mut carry)).expect("run");
    let (n, na) = (sweep.n_modes(), 3);
    let line = *sweep.shape().last().unwrap();
    let mut labels: Vec<usize> = (0..n).collect();
    let mut prev: Option<ModalSolution> = None;
    for (p, &g) in out.index.iter().enumerate() {
        let sol = cold(base, &targets, &sweep.values(g));
        // The cold tracked order: the MAC rule on the cold shapes.
        if track {
            labels = match (&prev, p % line) {
                (Some(before), r) if r > 0 => {
                    let (from, _) = match_modes(&before.shapes, &sol.shapes, DEFAULT_MAC_MIN);
                    from.iter().map(|&f| labels[f]).collect()
                }
                _ => (0..n).collect(),
            };
        }
        let axes: Vec<_> = (0..na).map(|a| sol.axis(a)).collect();
        for (j, &slot) in labels.iter().enumerate() {
            let k = &out.k[(p * n + slot) * na..(p * n + slot + 1) * na];
            assert_mode(&format!("{name}, point {p}, mode {j}"), out.omega[p * n + slot], k, &sol, &axes, j);
        }
        prev = Some(sol);
    }
    carry.stats()
}

/// Mode `j` of a pipeline's point, ω and its k about each of `axes`, against the
/// cold solution `sol` at that point.
fn assert_mode(what: &str, w: f64, k: &[f64], sol: &ModalSolution, axes: &[AxisModel], j: usize) {
    let lam: Vec<f64> = sol.omega.iter().map(|w| w * w).collect();
    let lam_max = lam.last().copied().unwrap_or(0.0);
    // Both routes are backward stable: each ω² is off by ~ε·ω²_max, each
    // mode's vector by ~ε·ω²_max over its gap to the others.
    let tol_lam = TOL * lam[j] + ROUNDING * lam_max;
    assert!((w * w - lam[j]).abs() <= tol_lam, "{what}: ω {w} vs cold {}", sol.omega[j]);
    let gap =
        lam.iter().enumerate().filter(|&(i, _)| i != j).map(|(_, l)| (l - lam[j]).abs()).fold(f64::INFINITY, f64::min);
    // k = J L², L linear in the mode's vector: compare √k per axis with
    // the whole participation's scale √(1 + Σk) = √(J/J_hf).
    let tol_vec = TOL + ROUNDING * lam_max / gap;
    for (axis, &k) in axes.iter().zip(k) {
        let (err, k_ref) = ((k.sqrt() - axis.k[j].sqrt()).abs(), axis.k[j]);
        let tol = tol_vec * (1.0 + axis.k.iter().sum::<f64>()).sqrt();
        assert!(err <= tol, "{what}, axis {}: k {k} vs cold {k_ref}", axis.axis);
    }
}

/// The single-axis model a loop takes at each point of a line of `target`
/// ([`Sweep::axis_model`]) against the cold solution's `axis(a)`, about every
/// axis: J, the rigid gain 1 + Σ mechanism k, ω and k. The number of points
/// the pipeline served.
fn axis_models_agree(name: &str, base: &Description, target: &Target, values: &[f64]) -> usize {
    let mut served = 0;
    for a in 0..3 {
        let opts = PortraitOptions { axes: vec![a], solver: Solver::Dense, ..PortraitOptions::default() };
        let grid = Grid::Product(vec![values.to_vec()]);
        let sweep = Sweep::new(base.clone(), vec![target.clone()], grid, opts).expect("sweep");
        let mut scratch = sweep.point_scratch();
        // Visited backwards: a point must not depend on the one the scratch served before.
        for g in (0..values.len()).rev() {
            let Some(m) = sweep.axis_model(g, a, &mut scratch) else { continue };
            served += 1;
            let sol = cold(base, std::slice::from_ref(target), &sweep.values(g));
            let axis = sol.axis(a);
            let what = format!("{name} {} = {}, axis {a}", target.name, values[g]);
            let gain = 1.0 + axis.mechanism_k.iter().sum::<f64>();
            assert!(
                (m.inertia - axis.inertia).abs() <= TOL * axis.inertia,
                "{what}: J {} vs {}",
                m.inertia,
                axis.inertia
            );
            assert!((m.rigid_gain - gain).abs() <= TOL * gain, "{what}: rigid gain {} vs {gain}", m.rigid_gain);
            assert_eq!(m.omega.len(), sol.n_modes(), "{what}");
            for j in 0..m.omega.len() {
                assert_mode(&format!("{what}, mode {j}"), m.omega[j], &[m.k[j]], &sol, std::slice::from_ref(&axis), j);
            }
        }
    }
    served
}

/// Every swept parameter of `desc` at `LOOP_POINTS` points of its range: the loop's models.
fn axis_models_of(name: &str, desc: &Description) -> usize {
    let mut served = 0;
    for (target, v0, span, _) in parameters(desc) {
        let values: Vec<f64> = (0..LOOP_POINTS).map(|i| span.at(v0, i as f64 / (LOOP_POINTS - 1) as f64)).collect();
        served += axis_models_agree(name, desc, &target, &values);
    }
    served
}

#[test]
fn the_loop_models_of_every_example_equal_the_cold_solution() {
    for (name, desc) in bench_craft() {
        let n = parameters(&desc).len() * LOOP_POINTS * 3;
        assert_eq!(axis_models_of(name, &desc), n, "{name}: every point by the pipeline");
    }
}

#[test]
fn the_loop_models_of_a_craft_with_a_free_hinge_equal_the_cold_solution() {
    // A hinged panel of zero stiffness: a zero-frequency mechanism, whose k
    // raises the rigid gain above 1 about the hinge axis.
    let mut desc = flat::load("panels_platforms");
    let (hinge, _) = every(&desc, ElementKind::HingedPanel, 19).expect("a hinged panel");
    desc.set(hinge.indices[0], 0.0).unwrap();
    let sol = ModalSolution::compute(&desc, &ModalOptions::default()).expect("modes");
    assert_eq!(sol.mechanisms.ncols(), 1);
    assert!((0..3).any(|a| sol.axis(a).mechanism_k[0] > 1e-3), "the mechanism reaches the hub");
    let others: Vec<_> = parameters(&desc).into_iter().filter(|p| p.0.name != hinge.name).collect();
    assert!(!others.is_empty());
    for (target, v0, span, _) in others {
        let values: Vec<f64> = (0..LOOP_POINTS).map(|i| span.at(v0, i as f64 / (LOOP_POINTS - 1) as f64)).collect();
        assert_eq!(axis_models_agree("free hinge", &desc, &target, &values), LOOP_POINTS * 3, "{}", target.name);
    }
}

/// Every swept parameter of `desc` along a fine line, both orders; the swept
/// elements updated from terms where expected.
fn fine_lines(name: &str, desc: &Description, points: usize) {
    for (target, v0, span, updated) in parameters(desc) {
        let values: Vec<f64> = (0..points).map(|i| span.at(v0, i as f64 / (points - 1) as f64)).collect();
        let grid = Grid::Product(vec![values.clone()]);
        if let Some(updated) = updated {
            let sweep = Sweep::new(desc.clone(), vec![target.clone()], grid.clone(), dense()).expect("sweep");
            assert_eq!(sweep.rebuilt_elements().is_empty(), updated, "{name} {}", target.name);
        }
        for track in [false, true] {
            let what = format!("{name} {} track={track}", target.name);
            let stats = check(&what, desc, vec![target.clone()], grid.clone(), track);
            assert_eq!(stats.points(), points, "{what}");
            assert_eq!(stats.dense, points, "{what}: every point by the pipeline, {stats:?}");
        }
    }
}

/// Options of a portrait on the dense route.
fn dense() -> PortraitOptions {
    PortraitOptions { solver: Solver::Dense, ..PortraitOptions::default() }
}

fn bench_craft() -> Vec<(&'static str, Description)> {
    ["eo_smallsat", "geo_comsat", "panels_platforms"].into_iter().map(|n| (n, flat::load(n))).collect()
}

#[test]
fn fine_lines_of_every_example_equal_the_cold_solution() {
    for (name, desc) in bench_craft() {
        fine_lines(name, &desc, 120);
    }
}

#[test]
fn a_two_dimensional_grid_equals_the_cold_solution() {
    let desc = flat::load("panels_platforms");
    let params = parameters(&desc);
    let (a, a0, ..) = params.iter().find(|p| p.0.name.starts_with("hinged_panel[*].19")).unwrap().clone();
    let (b, b0, ..) = params.iter().find(|p| p.0.name.starts_with("platform[*].9")).unwrap().clone();
    let grid = Grid::Product(vec![
        (0..12).map(|i| b0 * (0.8 + 0.04 * i as f64)).collect(),
        (0..40).map(|i| a0 * (0.5 + 0.025 * i as f64)).collect(),
    ]);
    for track in [false, true] {
        let stats = check("2-D", &desc, vec![b.clone(), a.clone()], grid.clone(), track);
        assert_eq!(stats.dense, 12 * 40, "{stats:?}");
    }
}

#[test]
fn soft_points_go_to_the_general_solution_and_agree() {
    // Hinge stiffness over six decades: at the soft end the dense pipeline's
    // ω² would carry ε·ω²_max, so those points take the general solution,
    // which refines them; the others stay on the pipeline.
    let desc = flat::load("panels_platforms");
    let (target, v0, ..) = parameters(&desc).into_iter().find(|p| p.0.name.starts_with("hinged_panel[*].19")).unwrap();
    let jumps: Vec<f64> = (0..7).map(|i| v0 * 10f64.powi(i - 3)).collect();
    for track in [false, true] {
        let stats = check("jumps", &desc, vec![target.clone()], Grid::Product(vec![jumps.clone()]), track);
        assert!(stats.general >= 1 && stats.dense >= 1, "{stats:?}");
    }
}

/// A seeded xorshift stream in [0, 1).
fn stream(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random craft of a hub and 2–6 appendages (hinged panels, platforms, solar panels).
fn random_craft(seed: u64) -> Description {
    let mut r = stream(seed);
    let mut u = move |lo: f64, hi: f64| lo + (hi - lo) * r();
    let translation = if u(0.0, 1.0) < 0.5 { Translation::Free } else { Translation::Locked };
    let j = [u(700.0, 900.0), u(700.0, 900.0), u(700.0, 900.0)];
    let mut kinds = vec![ElementKind::Hub];
    let mut parts = vec![vec![u(500.0, 2000.0), j[0], 3.0, 0.0, 3.0, j[1], 0.0, 0.0, 0.0, j[2]]];
    let (n_panels, n_platforms, n_hinged) = (u(0.0, 2.99) as usize, u(0.0, 2.99) as usize, u(1.0, 3.99) as usize);
    for i in 0..n_panels {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        kinds.push(ElementKind::SolarPanel);
        let (m, b) = (u(10.0, 30.0), u(1000.0, 3000.0));
        parts.push(vec![
            0.0,
            s * u(0.8, 1.5),
            0.1,
            0.0,
            s,
            0.0,
            1.0,
            0.0,
            0.0,
            u(-40.0, 40.0),
            m,
            m * 0.9,
            m * 0.4,
            m * 0.45,
            u(2.0, 3.0),
            u(2.0, 3.0),
            u(0.8, 1.2),
            -u(0.8, 1.2),
            b,
            b * 0.9,
            b * 0.25,
            b * 0.2,
            u(100.0, 400.0),
        ]);
    }
    for _ in 0..n_platforms {
        kinds.push(ElementKind::Platform);
        parts.push(vec![
            u(-0.5, 0.5),
            u(-0.5, 0.5),
            u(0.8, 1.2),
            u(-0.3, 0.3),
            u(-0.3, 0.3),
            1.0,
            u(1.0, 2.5),
            u(2e3, 9e3),
            u(1e3, 5e3),
            u(20.0, 80.0),
            u(3.0, 6.0),
            0.0,
            0.0,
            0.0,
            u(3.0, 6.0),
            0.0,
            0.0,
            0.0,
            u(4.0, 6.0),
            u(-0.2, 0.2),
            0.0,
            u(0.0, 0.4),
        ]);
    }
    for _ in 0..n_hinged {
        let a = u(0.0, std::f64::consts::TAU);
        let (c, s) = (a.cos(), a.sin());
        kinds.push(ElementKind::HingedPanel);
        parts.push(vec![
            c,
            s,
            u(-0.4, 0.4),
            -s,
            c,
            0.0,
            1.5 * c,
            1.5 * s,
            u(-0.2, 0.2),
            u(20.0, 60.0),
            3.0,
            0.0,
            0.0,
            0.0,
            7.0,
            0.0,
            0.0,
            0.0,
            9.0,
            u(150.0, 450.0),
        ]);
    }
    let slices: Vec<&[f64]> = parts.iter().map(Vec::as_slice).collect();
    Description::from_parts(translation, kinds, &slices).expect("random craft")
}

#[test]
fn random_craft_equal_the_cold_solution() {
    for seed in 0..12 {
        fine_lines(&format!("random craft {seed}"), &random_craft(seed), 40);
    }
}

/// The first grid point of a line of `target` over `values` whose cold
/// solution fails, and its error.
fn first_failure(base: &Description, target: &Target, values: &[f64]) -> Option<(usize, String)> {
    values.iter().enumerate().find_map(|(g, &v)| {
        let mut d = base.clone();
        for (&i, &s) in target.indices.iter().zip(&target.scales) {
            d.set(i, s * v).ok()?;
        }
        ModalSolution::compute(&d, &ModalOptions::default()).err().map(|e| (g, e.to_string()))
    })
}

#[test]
fn checks_proved_over_the_sweep_leave_no_rebuild_and_unproved_ones_fail_as_before() {
    let one = Workers::new(Some(1)).unwrap();
    let panels = flat::load("panels_platforms");
    let (hinges, c0) = every(&panels, ElementKind::HingedPanel, 19).unwrap();
    let geo = flat::load("geo_comsat");
    let (yaw, _) = every(&geo, ElementKind::Hub, 9).unwrap();
    // Inside the physical range: no element rebuilt per point.
    let inside: Vec<f64> = (0..31).map(|i| c0 * (0.5 + i as f64 / 30.0)).collect();
    let sweep = Sweep::new(panels.clone(), vec![hinges.clone()], Grid::Product(vec![inside]), dense()).unwrap();
    assert!(sweep.rebuilt_elements().is_empty(), "{:?}", sweep.rebuilt_elements());
    // A stiffness turning negative, an inertia through its triangle inequality
    // (3300 + 3500 < I_zz): rebuilt and checked at every point, the error that
    // of the first failing point, with its index and value.
    let negative: Vec<f64> = (0..31).map(|i| c0 * (1.0 - 1.45 * i as f64 / 30.0)).collect();
    let beyond: Vec<f64> = (0..31).map(|i| 2300.0 + 200.0 * i as f64).collect();
    for (base, target, values, kind) in [(&panels, &hinges, negative, "hinged_panel"), (&geo, &yaw, beyond, "hub")] {
        let grid = Grid::Product(vec![values.clone()]);
        for track in [false, true] {
            let opts = PortraitOptions { track: track.then_some(0), ..dense() };
            let sweep = Sweep::new(base.clone(), vec![target.clone()], grid.clone(), opts).unwrap();
            assert!(sweep.rebuilt_elements().iter().all(|p| p.starts_with(kind)), "{:?}", sweep.rebuilt_elements());
            assert!(!sweep.rebuilt_elements().is_empty());
            let (g, message) = first_failure(base, target, &values).expect("a point out of range");
            let err = one.install(|| sweep.run(0..sweep.n_points(), &mut Carry::default())).unwrap_err();
            let expected = format!("{message} at grid point {g} ({} = {})", target.name, values[g]);
            assert_eq!(err.to_string(), expected);
        }
    }
}

/// Every number of a chunk's rows, as bits (NaN MACs compare equal).
fn bits(c: &flexcraft_core::portrait::Chunk) -> Vec<u64> {
    let floats = c.omega.iter().chain(&c.k).chain(&c.alpha_c).chain(&c.mac).map(|v| v.to_bits());
    let ints = c.lfs.iter().map(|&b| b as u64).chain(c.dominant.iter().map(|&d| d as u64));
    c.index.iter().map(|&i| i as u64).chain(floats).chain(ints).collect()
}

/// `a` and `b` equal, or the first entry where they differ.
fn assert_same(a: Result<Vec<u64>, String>, b: Result<Vec<u64>, String>, what: &str) {
    let (a, b) = (a.expect(what), b.expect(what));
    assert_eq!(a.len(), b.len(), "{what}");
    if let Some(i) = (0..a.len()).find(|&i| a[i] != b[i]) {
        let (x, y) = (f64::from_bits(a[i]), f64::from_bits(b[i]));
        panic!("{what}: entry {i} of {} differs: {x:e} ({}) against {y:e} ({})", a.len(), a[i], b[i]);
    }
}

/// `sweep` on one thread in one chunk (its segments solved in groups of
/// points, one per lane), and point by point (chunks of one, each a single
/// point through the one-lane kernels, the carry tracking across them).
fn grouped_and_one_by_one(sweep: &Sweep) -> (Result<Vec<u64>, String>, Result<Vec<u64>, String>) {
    let one = Workers::new(Some(1)).unwrap();
    let run = |chunk| run_chunks(sweep, &one, chunk).map(|c| bits(&c)).map_err(|e| e.to_string());
    (run(sweep.n_points()), run(1))
}

/// A sweep of `panels_platforms` over hinge stiffness (× platform mass).
fn panels_sweep(grid: Grid, two_d: bool, track: bool) -> Sweep {
    let desc = flat::load("panels_platforms");
    let params = parameters(&desc);
    let find = |p: &str| params.iter().find(|x| x.0.name.starts_with(p)).unwrap().0.clone();
    let targets =
        if two_d { vec![find("platform[*].9"), find("hinged_panel[*].19")] } else { vec![find("hinged_panel[*].19")] };
    let axes = if two_d { 2 } else { 1 };
    let opts =
        PortraitOptions { track: track.then_some(axes - 1), solver: Solver::Dense, ..PortraitOptions::default() };
    Sweep::new(desc, targets, grid, opts).expect("sweep")
}

#[test]
fn grouped_points_equal_the_points_solved_one_by_one_bit_for_bit() {
    // Lines of odd lengths (segments end in partial groups), a 2-D grid, both
    // orders, on both bench craft.
    for (name, desc) in bench_craft().into_iter().skip(1) {
        for (target, v0, span, _) in parameters(&desc).into_iter().take(2) {
            for (points, track) in [(23, false), (37, true)] {
                let values: Vec<f64> = (0..points).map(|i| span.at(v0, i as f64 / (points - 1) as f64)).collect();
                let opts = PortraitOptions { track: track.then_some(0), solver: Solver::Dense, ..Default::default() };
                let sweep = Sweep::new(desc.clone(), vec![target.clone()], Grid::Product(vec![values]), opts).unwrap();
                let (grouped, singles) = grouped_and_one_by_one(&sweep);
                assert_same(grouped, singles, &format!("{name} {} track={track}", target.name));
            }
        }
    }
    let params = parameters(&flat::load("panels_platforms"));
    let base = |p: &str| params.iter().find(|x| x.0.name.starts_with(p)).unwrap().1;
    let (a0, b0) = (base("hinged_panel[*].19"), base("platform[*].9"));
    let grid = Grid::Product(vec![
        (0..5).map(|i| b0 * (0.8 + 0.1 * i as f64)).collect(),
        (0..7).map(|i| a0 * (0.5 + 0.15 * i as f64)).collect(),
    ]);
    for track in [false, true] {
        let (grouped, singles) = grouped_and_one_by_one(&panels_sweep(grid.clone(), true, track));
        assert_same(grouped, singles, &format!("2-D track={track}"));
    }
}

#[test]
fn a_point_that_falls_back_or_fails_inside_a_group_changes_no_other() {
    // Soft points (a hinge stiffness 10⁻³ of its base: the general route
    // refines them) between ordinary ones, inside groups of four.
    let desc = flat::load("panels_platforms");
    let (_, v0, ..) = parameters(&desc).into_iter().find(|p| p.0.name.starts_with("hinged_panel[*].19")).unwrap();
    let scales = [1.0, 1e-3, 1.1, 0.9, 1.2, 1.3, 1e-3, 0.8, 1e-3, 1.05, 0.95, 1.15, 0.7, 1.25, 1e-3, 0.85, 1.4];
    let values: Vec<f64> = scales.iter().map(|s| s * v0).collect();
    for track in [false, true] {
        let sweep = panels_sweep(Grid::Points(vec![values.clone()]), false, track);
        let (grouped, singles) = grouped_and_one_by_one(&sweep);
        assert_same(grouped, singles, &format!("soft points, track={track}"));
        let mut carry = Carry::default();
        Workers::new(Some(1)).unwrap().install(|| sweep.run(0..sweep.n_points(), &mut carry)).unwrap();
        assert_eq!(carry.stats(), SweepStats { dense: 13, general: 4 }, "track={track}");
    }
    // A point whose assembly fails (a negative stiffness) after one that
    // fails the same way later in its group: the error is the first one's,
    // as point by point.
    let mut bad = values.clone();
    bad[6] = -v0;
    bad[7] = -2.0 * v0;
    for track in [false, true] {
        let sweep = panels_sweep(Grid::Points(vec![bad.clone()]), false, track);
        let (grouped, singles) = grouped_and_one_by_one(&sweep);
        let (grouped, singles) = (grouped.expect_err("an error"), singles.expect_err("an error"));
        assert_eq!(grouped, singles);
        assert!(grouped.contains("at grid point 6 "), "{grouped}");
    }
}

#[test]
fn a_point_is_the_same_whatever_its_companions_in_the_group() {
    // One point at each lane of four groups of different companions, on one
    // thread: four segments of four points, each one group; every copy
    // equals the point solved alone (frequency order: the rows are the
    // point's own, whatever the line).
    let desc = flat::load("geo_comsat");
    let (target, ..) = parameters(&desc).into_iter().find(|p| matches!(p.2, Span::Angle)).unwrap();
    let p = 37.0;
    let values = [p, 10.0, 170.0, 95.0, 5.0, p, 60.0, 120.0, 33.0, 150.0, p, 81.0, 2.0, 44.0, 178.0, p];
    let opts = PortraitOptions { solver: Solver::Dense, ..Default::default() };
    let sweep =
        Sweep::new(desc.clone(), vec![target.clone()], Grid::Points(vec![values.to_vec()]), opts.clone()).unwrap();
    let one = Workers::new(Some(1)).unwrap();
    let all = one.install(|| sweep.run(0..16, &mut Carry::default())).unwrap();
    let alone = Sweep::new(desc, vec![target], Grid::Points(vec![vec![p]]), opts).unwrap();
    let alone = one.install(|| alone.run(0..1, &mut Carry::default())).unwrap();
    let (n, bits) = (sweep.n_modes(), |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    for at in [0, 5, 10, 15] {
        assert_eq!(bits(&all.omega[at * n..(at + 1) * n]), bits(&alone.omega), "ω at {at}");
        assert_eq!(bits(&all.k[at * n * 3..(at + 1) * n * 3]), bits(&alone.k), "k at {at}");
    }
}
