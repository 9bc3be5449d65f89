//! The real evaluator: one DEM hop via hop-core per run.
//!
//! **Not wired yet.** The DEM engine and rover hop (`hop_core::hop`) are being written on
//! `main`. To wire them, implement [`crate::sweep::Evaluator`] for a type here (one hop per
//! [`crate::sweep::RunSpec`], a settled bed per [`crate::sweep::RunSpec::bed_key`] cached
//! under `ctx.bed_cache_dir` and reused across ω and g) and return it from
//! [`make_evaluator`].

use crate::sweep::{Evaluator, SweepParams};
use std::path::PathBuf;

/// Where an evaluator may keep files.
#[derive(Clone, Debug)]
pub struct EvalContext {
    /// Folder for settled beds, shared by all runs of the sweep (`DIR/beds`).
    pub bed_cache_dir: PathBuf,
}

/// Builds the evaluator for a sweep.
pub fn make_evaluator(
    _params: &SweepParams,
    _ctx: &EvalContext,
) -> anyhow::Result<Box<dyn Evaluator>> {
    anyhow::bail!(
        "the DEM hop evaluator is not wired into host-tools yet (it needs hop_core's hop \
         simulation; see host_tools/src/evaluator.rs). The sweep parameters are valid; \
         nothing was computed."
    )
}
