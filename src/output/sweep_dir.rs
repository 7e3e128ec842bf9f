//! A sweep's output directory, complete: the table from [`crate::sweep`] and, for two axes, its
//! margin maps. The command line and design scripts call these, not the two steps by hand.

use crate::error::Result;
use crate::output::figures::sweep_maps;
use crate::sweep::{self, RunOptions, RunSummary, SweepSpec};
use std::path::{Path, PathBuf};

/// [`sweep::run`], then the maps when the table in `opts.out_dir` is complete.
pub fn run(spec: &SweepSpec, opts: &RunOptions) -> Result<RunSummary> {
    let summary = sweep::run(spec, opts)?;
    if let (Some(dir), Some(csv)) = (&opts.out_dir, &summary.csv) {
        if spec.has_maps() {
            sweep_maps(spec, csv, dir)?;
        }
    }
    Ok(summary)
}

/// [`sweep::merge`], then the maps of the merged table.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<RunSummary> {
    let summary = sweep::merge(dirs, out)?;
    let spec = sweep::read_spec(out)?;
    if let Some(csv) = &summary.csv {
        if spec.has_maps() {
            sweep_maps(&spec, csv, out)?;
        }
    }
    Ok(summary)
}
