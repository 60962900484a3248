//! One grid point's single-axis modal model by the dense route's per-point
//! pipeline, for work that closes a loop at every point of a sweep's grid
//! ([`crate::loop_analysis::portrait`]).

use super::dense::DenseWork;
use super::Sweep;
use crate::description::Description;

/// One worker's buffers for [`Sweep::axis_model`]: a copy of the base
/// description and the pipeline's buffers. Scratch only: every point sets all
/// swept values and overwrites every buffer it reads, so a point's model does
/// not depend on the points the scratch served before.
#[derive(Debug, Clone)]
pub struct PointScratch {
    ws: Description,
    dense: DenseWork,
}

/// A point's single-axis model (the quantities of
/// [`AxisModel`](crate::modal::AxisModel) a loop needs), borrowed from the scratch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointModel<'a> {
    /// J_α = 1/[J⁻¹]_αα (kg·m²).
    pub inertia: f64,
    /// 1 + Σ k of the zero-frequency mechanism modes (dimensionless).
    pub rigid_gain: f64,
    /// ω_i ascending (rad/s).
    pub omega: &'a [f64],
    /// k_i = J_α L_iα², an equal-frequency cluster's concentrated in its first mode.
    pub k: &'a [f64],
}

impl Sweep {
    /// Buffers for [`Sweep::axis_model`], one per worker.
    pub fn point_scratch(&self) -> PointScratch {
        PointScratch { ws: self.base.clone(), dense: DenseWork::default() }
    }

    /// The model about `axis` (0, 1, 2) of grid point `g` (flat row-major) by
    /// the dense route's pipeline, or `None` where the pipeline does not serve
    /// the point: the structured route, soft modes, a swept element whose
    /// coordinates change, any failure. The caller then solves it by
    /// [`ModalSolution`](crate::modal::ModalSolution), which also reports the
    /// failures.
    pub fn axis_model<'a>(&self, g: usize, axis: usize, s: &'a mut PointScratch) -> Option<PointModel<'a>> {
        let plan = self.dense.as_ref().filter(|_| axis < 3)?;
        for (t, target) in self.targets.iter().enumerate() {
            let v = self.value(g, t);
            for (&j, &scale) in target.indices.iter().zip(&target.scales) {
                s.ws.set(j, scale * v).ok()?;
            }
        }
        if !plan.solve(&s.ws, &mut s.dense, std::slice::from_ref(&axis), false).ok()? {
            return None;
        }
        let (inertia, rigid_gain) = plan.axis_gains(&mut s.dense, axis);
        Some(PointModel { inertia, rigid_gain, omega: &s.dense.omega, k: &s.dense.k_out })
    }
}
