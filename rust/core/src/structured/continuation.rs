//! Predictions of a sweep point's secular roots from the points before it.

use super::roots::Scratch;
use super::secular::Root;

/// Largest step ratio |at − v₁| / |v₁ − v₀| extrapolated along a line; beyond
/// it the last point's roots serve as they are.
const MAX_RATIO: f64 = 4.0;
/// Relative distance off the line v₀ → v₁ within which a third point counts as
/// continuing it.
const ON_LINE: f64 = 1e-9;

/// The secular roots of a sweep's last two points, from which the next point's
/// roots start ([`super::compute_continued`]): extrapolated linearly in the
/// swept values when the three points lie on one line (a grid line of a
/// portrait), else the last point's roots as they are. Only starts: each root is
/// proved by the counts at its own iterates, and one that its prediction does
/// not lead to is found afresh, so a poor prediction costs time, never accuracy.
/// Keep one per worker; [`Continuation::clear`] where the sweep jumps (a new
/// grid line). It also keeps the iteration's buffers from one point to the next.
#[derive(Default)]
pub struct Continuation {
    /// (swept values, roots) of the last points, oldest first, at most two.
    points: Vec<(Vec<f64>, Vec<Root>)>,
    pub(super) scratch: Scratch,
}

impl Continuation {
    /// No previous point.
    pub fn new() -> Self {
        Continuation::default()
    }

    /// Forget the previous points: the next point does not continue them.
    pub fn clear(&mut self) {
        self.points.clear();
    }

    /// The roots predicted at the swept values `at`; None without a previous point.
    pub(super) fn predict(&self, at: &[f64]) -> Option<Vec<Root>> {
        let (v1, last) = self.points.last()?;
        let ratio = match self.points.as_slice() {
            [(v0, before), _] if before.len() == last.len() && v0.len() == at.len() && v1.len() == at.len() => {
                along_line(v0, v1, at)
            }
            _ => None,
        };
        let Some(t) = ratio else { return Some(last.clone()) };
        let before = &self.points[0].1;
        Some(
            last.iter()
                .zip(before)
                .map(|(r1, r0)| {
                    let x = r1.lambda + t * (r1.lambda - r0.lambda);
                    // Null vectors have no sign: extrapolate from the one nearer r1's.
                    let side = if r1.u.dot(&r0.u) < 0.0 { -1.0 } else { 1.0 };
                    let mut u = r1.u.clone();
                    u.axpy(-side * t, &r0.u, 1.0 + t);
                    let norm = u.norm();
                    if norm > 0.0 && norm.is_finite() {
                        u.unscale_mut(norm);
                    } else {
                        u.copy_from(&r1.u);
                    }
                    Root { lambda: if x.is_finite() && x > 0.0 { x } else { r1.lambda }, u, curvature: r1.curvature }
                })
                .collect(),
        )
    }

    /// Record the roots found at `at` (in the oldest point's buffers, when
    /// their sizes match: a sweep point allocates nothing here).
    pub(super) fn push(&mut self, at: &[f64], roots: &[Root]) {
        let reused = (self.points.len() == 2).then(|| self.points.remove(0));
        let (mut values, mut kept) = reused.unwrap_or_default();
        values.clear();
        values.extend_from_slice(at);
        let same = kept.len() == roots.len() && kept.iter().zip(roots).all(|(k, r)| k.u.len() == r.u.len());
        if same {
            for (k, r) in kept.iter_mut().zip(roots) {
                k.lambda = r.lambda;
                k.u.copy_from(&r.u);
                k.curvature = r.curvature;
            }
        } else {
            kept = roots.to_vec();
        }
        self.points.push((values, kept));
    }
}

/// t with at − v₁ = t (v₁ − v₀), when `at` continues the line v₀ → v₁ and
/// 0 ≤ t ≤ [`MAX_RATIO`].
fn along_line(v0: &[f64], v1: &[f64], at: &[f64]) -> Option<f64> {
    let step: Vec<f64> = v1.iter().zip(v0).map(|(a, b)| a - b).collect();
    let next: Vec<f64> = at.iter().zip(v1).map(|(a, b)| a - b).collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let s2 = dot(&step, &step);
    if !(s2 > 0.0 && s2.is_finite()) {
        return None;
    }
    let t = dot(&next, &step) / s2;
    let off: f64 = next.iter().zip(&step).map(|(n, s)| (n - t * s).powi(2)).sum::<f64>().sqrt();
    ((0.0..=MAX_RATIO).contains(&t) && off <= ON_LINE * dot(&next, &next).sqrt().max(s2.sqrt())).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn roots(lambdas: &[f64]) -> Vec<Root> {
        lambdas
            .iter()
            .map(|&l| Root { lambda: l, u: DVector::from_element(2, 0.5f64.sqrt()), curvature: 1.0 })
            .collect()
    }

    #[test]
    fn extrapolates_along_a_grid_line_and_holds_elsewhere() {
        let mut c = Continuation::new();
        assert!(c.predict(&[1.0]).is_none());
        c.push(&[1.0, 5.0], &roots(&[2.0, 10.0]));
        assert_eq!(c.predict(&[2.0, 5.0]).unwrap()[1].lambda, 10.0);
        c.push(&[2.0, 5.0], &roots(&[3.0, 12.0]));
        // Half a step further along the line: λ₁ + ½ (λ₁ − λ₀).
        let p = c.predict(&[2.5, 5.0]).unwrap();
        assert_eq!((p[0].lambda, p[1].lambda), (3.5, 13.0));
        // Off the line (another grid line) or backwards: the last roots.
        assert_eq!(c.predict(&[3.0, 6.0]).unwrap()[1].lambda, 12.0);
        assert_eq!(c.predict(&[1.5, 5.0]).unwrap()[1].lambda, 12.0);
        // An extrapolation through zero keeps the last root.
        c.push(&[3.0, 5.0], &roots(&[1.0, 12.0]));
        assert_eq!(c.predict(&[4.0, 5.0]).unwrap()[0].lambda, 1.0);
        c.clear();
        assert!(c.predict(&[4.0, 5.0]).is_none());
    }
}
