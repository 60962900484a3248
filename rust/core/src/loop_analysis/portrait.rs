//! The loop over a portrait grid: at every point the spacecraft with the swept
//! values set, its modal model about one axis, and [`analyse`](super::analyse).
//! The model comes from the sweep's dense per-point pipeline
//! ([`Sweep::axis_model`], per-worker scratch, nothing carried between points);
//! the points it does not serve (the structured route, soft modes, failures)
//! take [`ModalSolution::compute`].

use super::{analyse, AxisModel, Controller, LoopOptions, LoopResult};

use crate::error::{CoreError, Result};
use crate::modal::{ModalOptions, ModalSolution};
use crate::portrait::{Grid, PointScratch, PortraitOptions, Sweep, Target};
use crate::Description;
use rayon::prelude::*;
use std::ops::Range;

/// What closes the loop at every point.
pub struct PointLoop {
    /// ζ: one value for every mode, or one per mode.
    pub damping: Vec<f64>,
    pub controller: Controller,
    pub opts: LoopOptions,
}

/// A grid of loops: structure swept, controller and options fixed.
pub struct LoopGrid {
    base: Description,
    targets: Vec<Target>,
    sweep: Sweep,
    axis: usize,
    modal: ModalOptions,
    closing: PointLoop,
}

impl LoopGrid {
    /// Check the grid and options.
    pub fn new(
        base: Description,
        targets: Vec<Target>,
        grid: Grid,
        axis: usize,
        modal: ModalOptions,
        closing: PointLoop,
    ) -> Result<Self> {
        if closing.damping.is_empty() {
            return Err(CoreError::invalid("damping", "give one ζ for all modes or one per mode"));
        }
        let popts = PortraitOptions { axes: vec![axis], modal, ..PortraitOptions::default() };
        let sweep = Sweep::new(base.clone(), targets.clone(), grid, popts)?;
        Ok(LoopGrid { base, targets, sweep, axis, modal, closing })
    }

    /// Number of grid points.
    pub fn n_points(&self) -> usize {
        self.sweep.n_points()
    }

    /// Number of flexure modes (the base spacecraft's).
    pub fn n_modes(&self) -> usize {
        self.sweep.n_modes()
    }

    /// The loops of grid points `range` (row-major order), in parallel, each
    /// worker with its own scratch.
    pub fn run(&self, range: Range<usize>) -> Result<Vec<LoopResult>> {
        range.into_par_iter().map_init(|| self.sweep.point_scratch(), |s, g| self.point(s, g)).collect()
    }

    /// The loop of grid point `g`: its modal model from the sweep's per-point
    /// pipeline, or from the general modal solution where that does not serve.
    fn point(&self, scratch: &mut PointScratch, g: usize) -> Result<LoopResult> {
        if let Some(m) = self.sweep.axis_model(g, self.axis, scratch) {
            return self.close(g, m.inertia, m.rigid_gain, m.omega, m.k);
        }
        let mut ws = self.base.clone();
        for (t, &v) in self.targets.iter().zip(&self.sweep.values(g)) {
            for (&i, &s) in t.indices.iter().zip(&t.scales) {
                ws.set(i, s * v)?;
            }
        }
        let model = ModalSolution::compute(&ws, &self.modal).map_err(|e| self.at(g, e))?.axis(self.axis);
        let rigid_gain = 1.0 + model.mechanism_k.iter().sum::<f64>();
        self.close(g, model.inertia, rigid_gain, &model.omega, &model.k)
    }

    /// [`analyse`] of grid point `g`'s model: J_α, rigid gain, ω and k.
    fn close(&self, g: usize, inertia: f64, rigid_gain: f64, omega: &[f64], k: &[f64]) -> Result<LoopResult> {
        let n = omega.len();
        let given = &self.closing.damping;
        let damping = if given.len() == 1 { vec![given[0]; n] } else { given.clone() };
        if damping.len() != n {
            return Err(self.at(
                g,
                CoreError::invalid("damping", format!("has {} values but the model has {n} modes", damping.len())),
            ));
        }
        let axis = AxisModel { inertia, rigid_gain, omega, k, damping: &damping };
        analyse(&axis, &self.closing.controller, &self.closing.opts).map_err(|e| self.at(g, e))
    }

    /// `e` as the error of grid point `g`, with its values as data (err.grid_index, err.point).
    fn at(&self, g: usize, e: CoreError) -> CoreError {
        let values = self.targets.iter().zip(self.sweep.values(g)).map(|(t, v)| (t.name.clone(), v)).collect();
        CoreError::AtPoint { source: Box::new(e), index: g, values }
    }
}
