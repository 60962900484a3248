//! The dense route's per-point stage costs as benches report them: timed in
//! short chunks, each chunk's fastest of a few runs, so that a loaded host's
//! preemptions (which land in some runs of a chunk, not in all) drop out.

use super::{Breakdown, Sweep};
use crate::error::Result;
use std::ops::Range;

impl Sweep {
    /// Seconds per stage over the points visited at `range` ([`Sweep::breakdown`]),
    /// summed over chunks of `chunk` points of each chunk's fastest of `repeats`
    /// runs per stage; the counts are those of one run over `range`.
    ///
    /// # Errors
    /// As [`Sweep::breakdown`].
    pub fn stage_costs(&self, range: Range<usize>, chunk: usize, repeats: usize) -> Result<Breakdown> {
        let mut total = Breakdown::default();
        for start in range.clone().step_by(chunk.max(1)) {
            let part = start..(start + chunk.max(1)).min(range.end);
            let runs = (0..repeats.max(1)).map(|_| self.breakdown(part.clone())).collect::<Result<Vec<_>>>()?;
            let fastest = |stage: fn(&Breakdown) -> f64| runs.iter().map(stage).fold(f64::INFINITY, f64::min);
            total.assembly += fastest(|b| b.assembly);
            total.reduction += fastest(|b| b.reduction);
            total.eigen += fastest(|b| b.eigen);
            total.extraction += fastest(|b| b.extraction);
            total.stats = total.stats.add(&runs[0].stats);
        }
        Ok(total)
    }
}
