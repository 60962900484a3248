//! The predicted cost of one solution by each route, from the craft's
//! structure: [`Solver::Auto`](super::Solver::Auto) takes the cheaper.
//!
//! Measured on one thread by `benches/bench_crossover.py` (`--fit` refits
//! these constants from its measurements), with n the raw elastic coordinates
//! and n_e one element's:
//!
//! * dense ≈ a·n³ + b·n² + c, per point of a portrait (the reduction and the
//!   symmetric eigen-decomposition of the n-coordinate problem);
//! * structured, per point of a fine portrait line (every element cached, each
//!   secular root continued from the line's previous points: about one O(n)
//!   evaluation of T(λ) a root) ≈ p·n² + q·n + r, plus e₃·n_e³ for every
//!   swept element (its constrained modes solved afresh at every point);
//! * structured, one modal solution (cold roots, every element's constrained
//!   modes solved) ≈ p'·n² + q'·n + r' + e₃·Σ n_e³.

use crate::description::Description;

/// Dense route: a (s per n³), b (s per n²), c (s).
const DENSE: [f64; 3] = [1.13e-9, 5.27e-8, 2.42e-6];
/// Structured route, a point of a fine portrait line: p (s per n²), q (s per n), r (s).
const STRUCTURED_CONTINUED: [f64; 3] = [4.30e-8, 3.17e-7, 1.11e-5];
/// Structured route, one modal solution: p' (s per n²), q' (s per n), r' (s).
const STRUCTURED_COLD: [f64; 3] = [1.98e-8, 4.56e-6, 1.23e-5];
/// An element's constrained modes solved afresh: e₃ (s per n_e³).
const FRESH_ELEMENT: f64 = 2.13e-9;

/// What the cost model reads of a craft.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RouteFeatures {
    /// Raw elastic coordinates n.
    pub n: usize,
    /// Σ n_e³ over the elements whose constrained modes the structured route
    /// solves afresh at every solution.
    pub fresh_cubes: usize,
    /// Whether the structured roots are continued along a portrait line
    /// (`false`: one modal solution, cold roots).
    pub continued: bool,
}

impl RouteFeatures {
    /// One modal solution of `desc`: every element solved, cold roots.
    pub fn single(desc: &Description) -> Self {
        RouteFeatures { continued: false, ..Self::counted(desc, |_| true) }
    }

    /// A point of a portrait of `desc` whose targets touch the elements
    /// `swept[j]` (the others cached).
    pub fn sweep(desc: &Description, swept: &[bool]) -> Self {
        RouteFeatures { continued: true, ..Self::counted(desc, |j| swept.get(j).copied().unwrap_or(false)) }
    }

    fn counted(desc: &Description, fresh: impl Fn(usize) -> bool) -> Self {
        let mut f = RouteFeatures::default();
        for (j, kind) in desc.kinds().iter().enumerate() {
            let n_e = kind.n_coords(desc.element_params(j));
            f.n += n_e;
            if fresh(j) {
                f.fresh_cubes += n_e.pow(3);
            }
        }
        f
    }

    /// Predicted seconds per solution by the dense route.
    pub fn dense_cost(&self) -> f64 {
        let n = self.n as f64;
        DENSE[0] * n.powi(3) + DENSE[1] * n * n + DENSE[2]
    }

    /// Predicted seconds per solution by the structured route.
    pub fn structured_cost(&self) -> f64 {
        let n = self.n as f64;
        let [p, q, r] = if self.continued { STRUCTURED_CONTINUED } else { STRUCTURED_COLD };
        p * n * n + q * n + r + FRESH_ELEMENT * self.fresh_cubes as f64
    }

    /// Whether the structured route is predicted cheaper.
    pub fn structured_is_cheaper(&self) -> bool {
        self.structured_cost() < self.dense_cost()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(n: usize, fresh_cubes: usize, continued: bool) -> RouteFeatures {
        RouteFeatures { n, fresh_cubes, continued }
    }

    #[test]
    fn the_cheaper_predicted_route_is_chosen_on_both_sides_of_the_crossover() {
        for f in [at(3, 0, true), at(14, 0, true), at(40, 8 * 125, false), at(150, 150usize.pow(3), false)] {
            assert!(f.dense_cost() < f.structured_cost());
            assert!(!f.structured_is_cheaper());
        }
        for f in [at(40, 0, true), at(116, 20 * 125, true), at(160, 32 * 125, false)] {
            assert!(f.structured_cost() < f.dense_cost());
            assert!(f.structured_is_cheaper());
        }
    }

    #[test]
    fn dense_grows_as_n_cubed_and_structured_as_n_squared() {
        let (small, large) = (at(100, 0, true), at(200, 0, true));
        let dense = large.dense_cost() / small.dense_cost();
        let structured = large.structured_cost() / small.structured_cost();
        assert!(dense > 6.0 && dense < 8.0, "{dense}");
        assert!(structured > 3.0 && structured < 4.0, "{structured}");
        // A swept element's constrained modes add to the structured route only.
        let swept = at(100, 64usize.pow(3), true);
        assert_eq!(swept.dense_cost(), small.dense_cost());
        assert!(swept.structured_cost() > small.structured_cost());
    }
}
