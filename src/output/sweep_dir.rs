//! A sweep's output directory, complete: the table from [`crate::sweep`] and, for two axes, its
//! margin maps. The command line and design scripts call these, not the two steps by hand.

use crate::error::Result;
use crate::output::figures::{sweep_maps, FigureFiles};
use crate::sweep::{self, RunOptions, RunSummary, SweepSpec};
use std::path::{Path, PathBuf};

/// [`sweep::run`], then the maps when the table in `opts.out_dir` is complete (returned with
/// the summary; none without maps).
pub fn run(spec: &SweepSpec, opts: &RunOptions) -> Result<(RunSummary, Vec<FigureFiles>)> {
    let summary = sweep::run(spec, opts)?;
    let mut maps = Vec::new();
    if let (Some(dir), Some(table)) = (&opts.out_dir, &summary.table) {
        if spec.has_maps() {
            maps = sweep_maps(spec, table, dir)?;
        }
    }
    Ok((summary, maps))
}

/// [`sweep::merge`], then the maps of the merged table.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<RunSummary> {
    let summary = sweep::merge(dirs, out)?;
    let spec = sweep::read_spec(out)?;
    if let Some(table) = &summary.table {
        if spec.has_maps() {
            sweep_maps(&spec, table, out)?;
        }
    }
    Ok(summary)
}
