//! The loop over a portrait grid: at every point the spacecraft with the swept
//! values set, its modal model about one axis, and [`analyse`](super::analyse).

use super::{analyse, AxisModel, Controller, LoopOptions, LoopResult};

use crate::error::{CoreError, Result};
use crate::modal::{ModalOptions, ModalSolution};
use crate::portrait::{Grid, PortraitOptions, Sweep, Target};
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

    /// The loops of grid points `range` (row-major order), in parallel.
    pub fn run(&self, range: Range<usize>) -> Result<Vec<LoopResult>> {
        range.into_par_iter().map(|g| self.point(g)).collect()
    }

    fn point(&self, g: usize) -> Result<LoopResult> {
        let mut ws = self.base.clone();
        let values = self.sweep.values(g);
        for (t, &v) in self.targets.iter().zip(&values) {
            for (&i, &s) in t.indices.iter().zip(&t.scales) {
                ws.set(i, s * v)?;
            }
        }
        // The error of grid point g, with its values as data (err.grid_index, err.point).
        let at = |e: CoreError| CoreError::AtPoint {
            source: Box::new(e),
            index: g,
            values: self.targets.iter().zip(&values).map(|(t, &v)| (t.name.clone(), v)).collect(),
        };
        let model = ModalSolution::compute(&ws, &self.modal).map_err(at)?.axis(self.axis);
        let n = model.omega.len();
        let given = &self.closing.damping;
        let damping = if given.len() == 1 { vec![given[0]; n] } else { given.clone() };
        if damping.len() != n {
            return Err(at(CoreError::invalid(
                "damping",
                format!("has {} values but the model has {n} modes", damping.len()),
            )));
        }
        let axis = AxisModel {
            inertia: model.inertia,
            rigid_gain: 1.0 + model.mechanism_k.iter().sum::<f64>(),
            omega: &model.omega,
            k: &model.k,
            damping: &damping,
        };
        analyse(&axis, &self.closing.controller, &self.closing.opts).map_err(at)
    }
}
