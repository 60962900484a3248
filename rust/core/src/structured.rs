//! The structured modal solver: hybrid coordinates and the secular equation,
//! O(n²) per solution instead of the dense route's O(n³) (derivation in
//! `docs/structured_solver.md`).
//!
//! Appendages couple to one another only through the extended rigid set
//! r' = (θ, x, mechanisms), of size d ≤ 6 + n_mech. In each element's
//! hub-fixed modes (M_ee → I, K_ee → Λ_c, M_r'e → P) and with A = M_r'r' = LLᵀ,
//! C = L⁻¹P, the hub-free problem is Λ_c η = ω² (I − CᵀC) η, whose roots are the
//! zeros of the d × d secular matrix T(λ) = I + λ C (Λ_c − λ)⁻¹ Cᵀ. At a root
//! μ with null vector u (T(μ) u = 0, scaled so μ uᵀT'(μ)u = 1) the mode is
//! η = μ (μ − Λ_c)⁻¹ Cᵀ u and its rigid participation L = L⁻ᵀ u, the same L_i
//! as the dense route's M_r'r'⁻¹ M_r'e φ_i, without forming η.
//!
//! [`compute`] returns the same [`ModalSolution`] as [`ModalSolution::compute`]
//! (canonical cluster basis, sign convention); [`solve`] picks the route.
//!
//! ```
//! use flexcraft_core::{Description, ElementKind, Translation, structured};
//! let hub = [100.0, 10.0, 0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 10.0];
//! let panel = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 2.0,
//!              0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 50.0];
//! let desc = Description::from_parts(
//!     Translation::Locked,
//!     vec![ElementKind::Hub, ElementKind::HingedPanel],
//!     &[&hub[..], &panel[..]],
//! ).unwrap();
//! let mut cache = structured::ElementCache::new();
//! let sol = structured::compute(&desc, &Default::default(), &mut cache).unwrap();
//! // Closed form: k = m R² / J0 = 2 · 2² / 10.
//! assert!((sol.axis(2).k[0] - 0.8).abs() < 1e-12);
//! ```

mod beside;
mod continuation;
pub mod element;
mod fused;
mod hybrid;
mod modes;
mod roots;
pub mod route_cost;
mod scalar;
mod secular;
mod small;

pub use continuation::Continuation;
pub use element::{ElementCache, ElementModes};
pub use route_cost::RouteFeatures;

use crate::description::Description;
use crate::error::{CoreError, Result};
use crate::modal::{ModalOptions, ModalSolution};

/// Which kernels evaluate the secular sums on this machine: `"avx512"` or
/// `"avx2"` (the fused kernels of `fused.rs`, for d = 3 and 6) or `"portable"`
/// (matrix products and portable loops: another CPU, or `FLEXCRAFT_KERNELS`
/// set in the environment before the first solution to cap the choice).
pub fn kernels() -> &'static str {
    fused::kernels().name()
}

/// Options of the structured solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructuredOptions {
    /// Cluster tolerance, as for the dense route.
    pub modal: ModalOptions,
    /// Compute `shapes` (O(n) per mode); without them `shapes` has no rows.
    pub shapes: bool,
}

impl Default for StructuredOptions {
    fn default() -> Self {
        StructuredOptions { modal: ModalOptions::default(), shapes: true }
    }
}

/// Which eigen-solver a modal solution uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// The route the cost model of [`route_cost`] predicts cheaper.
    Auto,
    /// Cholesky of M* and a dense symmetric eigen-decomposition.
    Dense,
    /// Hybrid coordinates and the secular equation.
    Structured,
}

impl Solver {
    /// Parse `"auto"`, `"dense"` or `"structured"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(Solver::Auto),
            "dense" => Ok(Solver::Dense),
            "structured" => Ok(Solver::Structured),
            other => Err(CoreError::InvalidParameter {
                path: "solver".into(),
                reason: format!("must be \"auto\", \"dense\" or \"structured\", got {other:?}"),
            }),
        }
    }

    /// The route one modal solution of `desc` takes.
    pub fn resolve(self, desc: &Description) -> Solver {
        self.resolve_by(RouteFeatures::single(desc))
    }

    /// The route every point of a portrait of `desc` takes, whose targets
    /// touch the elements `swept[j]`.
    pub fn resolve_sweep(self, desc: &Description, swept: &[bool]) -> Solver {
        self.resolve_by(RouteFeatures::sweep(desc, swept))
    }

    /// The route taken where the cost model reads `features`.
    fn resolve_by(self, features: RouteFeatures) -> Solver {
        match self {
            Solver::Auto if features.structured_is_cheaper() => Solver::Structured,
            Solver::Auto => Solver::Dense,
            other => other,
        }
    }
}

/// Modal solution by the chosen route (`cache` serves the structured one), with
/// the route taken. Under [`Solver::Auto`] a small craft whose stiffness spread
/// the dense route cannot resolve ([`CoreError::IllConditioned`]: ω² over more
/// than 1e36) is solved by the structured route, which resolves each element's
/// modes on their own.
pub fn solve(
    desc: &Description,
    opts: &StructuredOptions,
    solver: Solver,
    cache: &mut ElementCache,
) -> Result<(ModalSolution, Solver)> {
    match solver.resolve(desc) {
        Solver::Dense => match ModalSolution::compute(desc, &opts.modal) {
            Err(CoreError::IllConditioned { .. }) if solver == Solver::Auto => {
                Ok((compute(desc, opts, cache)?, Solver::Structured))
            }
            other => Ok((other?, Solver::Dense)),
        },
        route => Ok((compute(desc, opts, cache)?, route)),
    }
}

/// The modal physical model by the structured route. Elements whose parameter
/// slice is already in `cache` reuse their constrained modes.
///
/// # Errors
/// As [`ModalSolution::compute`]: invalid parameters, a mass matrix that is not
/// positive definite, or no convergence.
pub fn compute(desc: &Description, opts: &StructuredOptions, cache: &mut ElementCache) -> Result<ModalSolution> {
    solve_roots(desc, opts, cache, |sec| sec.roots())
}

/// [`compute`] at the sweep point `at` (the swept values), its roots started
/// from their prediction by `cont` (the sweep's previous points), which then
/// records this point. The same solution as [`compute`] (to the roots'
/// rounding); in a fine sweep a root takes one evaluation of T instead of four
/// or five.
///
/// # Errors
/// As [`compute`].
pub fn compute_continued(
    desc: &Description,
    opts: &StructuredOptions,
    cache: &mut ElementCache,
    cont: &mut Continuation,
    at: &[f64],
) -> Result<ModalSolution> {
    solve_roots(desc, opts, cache, |sec| {
        let predicted = cont.predict(at);
        let roots = sec.roots_from(predicted, &mut cont.scratch)?;
        cont.push(at, &roots);
        Ok(roots)
    })
}

/// The solution of `desc` with the secular roots found by `roots`.
fn solve_roots(
    desc: &Description,
    opts: &StructuredOptions,
    cache: &mut ElementCache,
    roots: impl FnOnce(&secular::Secular) -> Result<Vec<secular::Root>>,
) -> Result<ModalSolution> {
    let h = hybrid::Hybrid::assemble(desc, cache)?;
    let c2max = h.c_norm2()?;
    let (deflated, groups) = h.deflate()?;
    let sec = secular::Secular::new(groups, c2max);
    let roots = roots(&sec)?;
    let coupled = modes::null_vectors(&sec, roots)?;
    modes::solution(desc, &h, coupled, deflated, opts)
}
