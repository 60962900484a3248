//! The Euler–Bernoulli beam element against closed forms.
//!
//! # The free hub–beam frequency equation
//! A rigid hub (inertia J0 about its centre, which stays fixed: pinned, or free
//! with N ≥ 2 beams placed symmetrically so the system CoM does not move in the
//! rotational modes) carries N identical cantilevers of length L, μ, EI, rooted
//! at radius R and bending in the plane of rotation. With θ the hub rotation and
//! Y(s) = (R + s)Θ + W(s) the absolute transverse deflection of a beam in a mode
//! of frequency ω, EI Y'''' = μω² Y, so
//! Y = A cosh βs + B sinh βs + C cos βs + D sin βs, β⁴ = μω²/EI, with
//! Y(0) = RΘ, Y'(0) = Θ, Y''(L) = Y'''(L) = 0, and the hub's equation
//! J0 ω² Θ = −N μω² ∫(R+s)Y ds = −N EI (Y''(0) − R Y'''(0)) (integrating by parts).
//! With x = βL, r = R/L, Θ̂ = LΘ, η = J0/(μL³) and the coefficients divided by L:
//! ```text
//! A + C − rΘ̂ = 0,  x(B + D) − Θ̂ = 0,
//! A ch + B sh − C c − D sn = 0,  A sh + B ch + C sn − D c = 0,
//! η x² Θ̂ + N[(A − C) − r x (B − D)] = 0,
//! ```
//! (ch = cosh x, c = cos x, ...). The roots x_i of its determinant give
//! ω_i = x_i² √(EI/μ)/L², and the mode's excitability is
//! k_i = J Θ_i² / (J0 Θ_i² + N μ ∫Y_i² ds), J = J0 + Nμ((R+L)³ − R³)/3.
//! Limits: η → ∞ gives the cantilever roots 1.8751, 4.6941; η → 0 with r = 0 the
//! pinned-free roots 3.9266, 7.0686 (the classical Euler–Bernoulli values).

mod common;

use common::{build, clamped_beam_modes, hub};
use flexcraft_core::elements::beam::Beam;
use flexcraft_core::elements::element_blocks;
use flexcraft_core::modal::{ModalOptions, ModalSolution};
use flexcraft_core::structured::{self, ElementCache, StructuredOptions};
use flexcraft_core::{Description, ElementKind, Translation};
use nalgebra::{Matrix4, Matrix5, Vector3, Vector4};

const L: f64 = 2.0;
const MU: f64 = 3.0;
const EI: f64 = 5.0;

/// Parameters of an in-plane beam along angle φ in the xy plane, rooted at radius
/// R, bending tangentially (normal ẑ × a).
fn beam_params(phi: f64, radius: f64, elements: usize) -> (ElementKind, Vec<f64>) {
    let a = [phi.cos(), phi.sin(), 0.0];
    let mut p = vec![radius * a[0], radius * a[1], 0.0];
    p.extend(a);
    p.extend([-a[1], a[0], 0.0]);
    p.extend([L, MU, EI, 0.0, 0.0, 0.0, 0.0]);
    p.extend([0.0; 9]);
    p.push(elements as f64);
    (ElementKind::Beam, p)
}

/// Hub (J0 about z) with `n` beams at equal angles.
fn craft(t: Translation, n: usize, j0: f64, radius: f64, elements: usize) -> Description {
    let mut parts = vec![hub(10.0, [j0, j0, j0])];
    for i in 0..n {
        parts.push(beam_params(std::f64::consts::TAU * i as f64 / n as f64, radius, elements));
    }
    build(t, parts)
}

/// The 5 × 5 matrix of the frequency equation at x = βL (rows as in the module
/// documentation).
#[rustfmt::skip]
fn system(x: f64, eta: f64, r: f64, n: f64) -> Matrix5<f64> {
    let (ch, sh, c, sn) = (x.cosh(), x.sinh(), x.cos(), x.sin());
    Matrix5::new(
        1.0, 0.0,         1.0, 0.0,        -r,
        0.0, x,           0.0, x,          -1.0,
        ch,  sh,          -c,  -sn,        0.0,
        sh,  ch,          sn,  -c,         0.0,
        n,   -n * r * x,  -n,  n * r * x,  eta * x * x,
    )
}

/// Roots βL of the frequency equation below `x_max`, by bisection of the
/// determinant (an entire function of x: no poles to mistake for roots).
fn exact_roots(eta: f64, r: f64, n: f64, x_max: f64) -> Vec<f64> {
    let det = |x: f64| system(x, eta, r, n).determinant() / x.cosh();
    let mut roots = Vec::new();
    let step = 1e-2;
    let mut x0 = 0.05;
    while x0 < x_max {
        let x1 = x0 + step;
        if det(x0).signum() != det(x1).signum() {
            let (mut lo, mut hi) = (x0, x1);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if det(lo).signum() == det(mid).signum() {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        x0 = x1;
    }
    roots
}

/// k of the exact mode at root x (module documentation), for L = 1, μ = 1 scaling.
fn exact_k(x: f64, eta: f64, r: f64, n: f64) -> f64 {
    let s = system(x, eta, r, n);
    // Θ̂ = 1: solve the four beam conditions for A..D.
    let a4 = Matrix4::from_fn(|i, j| s[(i, j)]);
    let rhs = Vector4::new(r, 1.0, 0.0, 0.0);
    let coef = a4.lu().solve(&rhs).expect("regular beam conditions off the cantilever roots");
    let y = |u: f64| {
        coef[0] * (x * u).cosh() + coef[1] * (x * u).sinh() + coef[2] * (x * u).cos() + coef[3] * (x * u).sin()
    };
    // ∫0^1 Y² du by 400 panels of 4-point Gauss–Legendre.
    let (gx, gw) = (
        [-0.861_136_311_594_052_6, -0.339_981_043_584_856_3, 0.339_981_043_584_856_3, 0.861_136_311_594_052_6],
        [0.347_854_845_137_453_9, 0.652_145_154_862_546_1, 0.652_145_154_862_546_1, 0.347_854_845_137_453_9],
    );
    let panels = 400;
    let mut int = 0.0;
    for p in 0..panels {
        for g in 0..4 {
            let u = (p as f64 + 0.5 * (gx[g] + 1.0)) / panels as f64;
            int += gw[g] * 0.5 / panels as f64 * y(u).powi(2);
        }
    }
    let j = eta + n * ((r + 1.0).powi(3) - r.powi(3)) / 3.0;
    j / (eta + n * int)
}

fn omega_scale() -> f64 {
    (EI / MU).sqrt() / (L * L)
}

/// (ω, k about z) of the modes that move the hub about z.
fn fe_modes(desc: &Description) -> Vec<(f64, f64)> {
    let sol = ModalSolution::compute(desc, &Default::default()).unwrap();
    let z = sol.axis(2);
    z.omega.iter().zip(&z.k).filter(|(_, k)| **k > 1e-9).map(|(w, k)| (*w, *k)).collect()
}

/// βL and k of the first three rotational modes, from the exact equation, for
/// hub-to-beams inertia ratios J0/(N μL³/3) and root radii R/L (any N).
const TABLE: [(f64, f64, [f64; 3], [f64; 3]); 6] = [
    (0.5, 0.0, [2.4314327684, 4.7532601177, 7.8672325161], [1.8201262316, 0.1520029433, 0.0191712973]),
    (2.0, 0.0, [2.0675283990, 4.7086714283, 7.8578585751], [0.4778677614, 0.0186759637, 0.0023724300]),
    (10.0, 0.0, [1.9189120677, 4.6969947691, 7.8553767207], [0.0967711683, 0.0027230000, 0.0003470086]),
    (2.0, 0.2, [2.1522659886, 4.7483352001, 7.8750087247], [0.7341570770, 0.0830105706, 0.0189541895]),
    (2.0, 1.0, [2.3654674780, 5.0246391566, 8.0509179356], [1.5064439918, 0.7995328011, 0.3522179076]),
    (10.0, 1.0, [2.0663011643, 4.7829391335, 7.9011146092], [0.4731998063, 0.1156929010, 0.0381397835]),
];

fn eta_of(ratio: f64, n: f64) -> f64 {
    ratio * n / 3.0
}

#[test]
fn the_exact_equation_has_the_cantilever_and_pinned_free_limits() {
    let cantilever = exact_roots(1e9, 0.3, 1.0, 5.0);
    assert!((cantilever[0] - 1.875_104_07).abs() < 1e-6 && (cantilever[1] - 4.694_091_13).abs() < 1e-6);
    let pinned = exact_roots(1e-12, 0.0, 1.0, 7.5);
    assert!((pinned[0] - 3.926_602_31).abs() < 1e-6 && (pinned[1] - 7.068_582_75).abs() < 1e-6);
}

#[test]
fn tabulated_roots_and_excitabilities_solve_the_exact_equation() {
    for (ratio, r, x, k) in TABLE {
        let eta = eta_of(ratio, 2.0);
        let roots = exact_roots(eta, r, 2.0, 10.0);
        for i in 0..3 {
            assert!((roots[i] - x[i]).abs() < 1e-7, "ratio {ratio} r {r}: {roots:?}");
            let ki = exact_k(roots[i], eta, r, 2.0);
            assert!((ki - k[i]).abs() < 1e-7 * k[i].max(1.0), "ratio {ratio} r {r}: k {ki}");
        }
    }
}

#[test]
fn hub_with_beams_matches_the_exact_frequency_equation_to_1e5() {
    // Dividing the hub's equation by N shows the table depends on J0/N only,
    // so one table serves any number of beams.
    let mu_l3 = MU * L.powi(3);
    for (row, (ratio, r, x, k)) in TABLE.into_iter().enumerate() {
        // Every row with one pinned beam; two and three free beams (whose
        // translation modes form an equal-frequency pair) on two rows.
        let mut configs = vec![(Translation::Locked, 1usize)];
        match row {
            1 => configs.push((Translation::Free, 2)),
            4 => configs.push((Translation::Free, 3)),
            _ => {}
        }
        for (t, n) in configs {
            let j0 = ratio * n as f64 * mu_l3 / 3.0;
            let fe = fe_modes(&craft(t, n, j0, r * L, 40));
            for i in 0..3 {
                let w = x[i] * x[i] * omega_scale();
                let (wf, kf) = fe[i];
                assert!((wf / w - 1.0).abs() < 1e-5, "{t:?} N={n} ratio {ratio} r {r} mode {i}: {wf} vs {w}");
                assert!((kf / k[i] - 1.0).abs() < 1e-5, "{t:?} N={n} ratio {ratio} r {r} mode {i}: k {kf} vs {}", k[i]);
            }
        }
    }
}

#[test]
fn frequencies_converge_as_h4() {
    let (ratio, r) = (2.0, 0.2);
    let j0 = ratio * 2.0 * MU * L.powi(3) / 3.0;
    let roots = exact_roots(j0 / (MU * L.powi(3)), r, 2.0, 10.0);
    let err = |ne: usize, i: usize| {
        let w = roots[i] * roots[i] * omega_scale();
        fe_modes(&craft(Translation::Free, 2, j0, r * L, ne))[i].0 / w - 1.0
    };
    for i in 0..3 {
        let (e1, e2, e3) = (err(4, i), err(8, i), err(16, i));
        // Consistent-mass Hermite elements overestimate (Rayleigh–Ritz).
        assert!(e1 > 0.0 && e2 > 0.0 && e3 > 0.0, "mode {i}: {e1} {e2} {e3}");
        let order = (e2 / e3).log2();
        assert!((3.8..4.2).contains(&order), "mode {i}: order {order} ({e1}, {e2}, {e3})");
    }
}

#[test]
fn sum_of_k_tends_to_total_over_hub_inertia_at_first_order() {
    // A continuous beam has no rotary inertia: what moves with the hub at
    // infinite frequency is the hub alone, so 1 + Σk = J/J0 (docs/theory.rst
    // section 5). The FE model keeps its first element's root slope clamped to
    // the hub, so J_hf exceeds J0 by an amount of order h: the deficit of
    // 1 + Σk halves when the elements double.
    let (j0, r) = (7.0, 0.3);
    let j = j0 + MU * ((r * L + L).powi(3) - (r * L).powi(3)) / 3.0;
    let deficit = |ne: usize| {
        let z =
            ModalSolution::compute(&craft(Translation::Locked, 1, j0, r * L, ne), &Default::default()).unwrap().axis(2);
        assert!((z.inertia - j).abs() < 1e-12 * j);
        j / j0 - 1.0 - z.k.iter().sum::<f64>()
    };
    let (d1, d2, d3) = (deficit(12), deficit(24), deficit(48));
    assert!(d1 > 0.0 && d3 < 0.01 * j / j0, "{d1} {d2} {d3}");
    for ratio in [d1 / d2, d2 / d3] {
        assert!((1.95..2.15).contains(&ratio), "{d1} {d2} {d3}");
    }
}

/// Cantilever modes of a beam element (the hub held fixed): ω², and the
/// participation bᵀ m_re,θ φ of each mass-normalised mode in a rotation about
/// b = a × n through the root (the origin).
fn cantilever(beam: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (blocks, lam, phi) = clamped_beam_modes(beam);
    let b = Beam::from_params(beam, "b").unwrap().binormal();
    let coupling = blocks.m_re.rows(0, 3).transpose() * b;
    let part = (0..lam.len()).map(|i| coupling.dot(&phi.column(i))).collect();
    (lam, part)
}

#[test]
fn cantilever_effective_inertia_fractions_are_12_over_beta_l_to_the_4() {
    let (_, p) = beam_params(0.7, 0.0, 40);
    let (lam, part) = cantilever(&p);
    let j_root = MU * L.powi(3) / 3.0;
    let beta = [1.875_104_07, 4.694_091_13, 7.854_757_44, 10.995_540_73];
    for (i, bl) in beta.iter().enumerate() {
        let w = bl * bl * omega_scale();
        assert!((lam[i].sqrt() / w - 1.0).abs() < 1e-5, "mode {i}");
        let fraction = part[i].powi(2) / j_root;
        assert!((fraction / (12.0 / bl.powi(4)) - 1.0).abs() < 1e-5, "mode {i}: {fraction}");
    }
    // The fractions of a continuous cantilever add up to 1; the FE modes span
    // all of a rotation about the root but the first element's root slope,
    // which stays clamped, so theirs fall short by a little.
    let total: f64 = part.iter().map(|x| x * x).sum::<f64>() / j_root;
    assert!(total < 1.0 && total > 1.0 - 1e-6, "{total}");
}

#[test]
fn second_plane_and_torsion_have_their_own_closed_forms() {
    // EI₂ = 4 EI doubles the cantilever frequencies in the second plane; a
    // uniform shaft in torsion has ω = (2n − 1)π/2 · √(GJ/ι)/L, which linear
    // torsion elements reach at order h² (overestimating).
    let (_, mut p) = beam_params(0.0, 0.5, 40);
    p[12] = 4.0 * EI;
    p[13] = 2.0;
    p[14] = 0.5;
    let beam = Beam::from_params(&p, "b").unwrap();
    assert_eq!(beam.n_coords(), 40 * 5);
    let (blocks, lam, _) = clamped_beam_modes(&p);
    let w: Vec<f64> = lam.iter().map(|x| x.sqrt()).collect();
    let has = |target: f64, tol: f64| w.iter().any(|x| (x / target - 1.0).abs() < tol);
    let b1 = 1.875_104_07_f64.powi(2) * omega_scale();
    assert!(has(b1, 1e-6) && has(2.0 * b1, 1e-6));
    let torsion = std::f64::consts::FRAC_PI_2 * (2.0_f64 / 0.5).sqrt() / L;
    // (π/2 · h/L)²/24 and 9× that: 6.4e-5 and 5.8e-4.
    assert!(has(torsion, 7e-5) && has(3.0 * torsion, 6e-4), "{:?}", &w[..6]);
    // The root rotation about the axis sees the polar inertia ιL.
    let axis = Vector3::new(1.0, 0.0, 0.0);
    let m_rr = blocks.m_rr.fixed_view::<3, 3>(0, 0);
    assert!(((axis.transpose() * m_rr * axis)[(0, 0)] - 0.5 * L).abs() < 1e-12);
}

#[test]
fn a_second_plane_far_stiffer_leaves_the_soft_plane_elastic_on_both_routes() {
    // Two beams on a locked hub bend tangentially (coupled to θz) with EI and
    // out of plane with EI₂ = s·EI; the planes share no mass, so the z-axis
    // modes are those of the same craft without the second plane, whatever s.
    // An element stiffness spread s·(mesh spread ~1e4) once turned the soft
    // plane into mechanisms beyond 1e-11 (s = 1e13 lost all of it). The
    // tolerance is the dense eigensolver's ε·ω²_max/ω² for modes just above
    // the refined soft end (docs/robustness.md); measured 2e-11.
    let with_ei2 = |s: f64| {
        let desc = craft(Translation::Locked, 2, 4.0, 0.5, 8);
        let mut parts: Vec<(ElementKind, Vec<f64>)> =
            (0..3).map(|j| (desc.kinds()[j], desc.element_params(j).to_vec())).collect();
        for part in &mut parts[1..] {
            part.1[12] = s * EI;
        }
        build(Translation::Locked, parts)
    };
    let reference =
        ModalSolution::compute(&craft(Translation::Locked, 2, 4.0, 0.5, 8), &ModalOptions::default()).unwrap().axis(2);
    let k_max = reference.k.iter().fold(0.0f64, |m, k| m.max(*k));
    for s in [1e3, 1e13, 1e20] {
        let desc = with_ei2(s);
        let dense = ModalSolution::compute(&desc, &ModalOptions::default()).unwrap();
        let fast = structured::compute(&desc, &StructuredOptions::default(), &mut ElementCache::new()).unwrap();
        for (name, sol) in [("dense", dense), ("structured", fast)] {
            assert!(sol.mechanisms.ncols() == 0, "{name} at s = {s:e}: {} mechanisms", sol.mechanisms.ncols());
            let z = sol.axis(2);
            assert_eq!(z.omega.len(), 2 * reference.omega.len(), "{name} at s = {s:e}");
            for (w, k) in reference.omega.iter().zip(&reference.k) {
                let i = z.omega.iter().position(|x| (x / w - 1.0).abs() < 1e-10);
                let i = i.unwrap_or_else(|| panic!("{name} at s = {s:e}: no mode at {w}"));
                assert!((z.k[i] - k).abs() < 1e-10 * k_max, "{name} at s = {s:e}: k {} vs {k}", z.k[i]);
            }
        }
    }
}

#[test]
fn bad_beam_parameters_are_reported_with_their_path() {
    let (_, mut p) = beam_params(0.0, 0.5, 4);
    p[25] = 2.5;
    let desc = build(Translation::Locked, vec![hub(1.0, [1.0; 3]), (ElementKind::Beam, p.clone())]);
    let err = element_blocks(&desc, 1).unwrap_err().to_string();
    assert_eq!(err, "beam[0].elements: must be a whole number from 1 to 2000, got 2.5");
    p[25] = 4.0;
    p[6] = 1.0;
    let desc = build(Translation::Locked, vec![hub(1.0, [1.0; 3]), (ElementKind::Beam, p)]);
    let err = element_blocks(&desc, 1).unwrap_err().to_string();
    assert!(err.starts_with("beam[0].normal: must be perpendicular to axis"), "{err}");
}
