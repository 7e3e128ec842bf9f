//! A sweep's output directory, complete: the table from [`crate::sweep`] and, for two axes, its
//! margin maps. The command line and design scripts call these, not the two steps by hand.

use crate::error::{Error, Result};
use crate::output::figures::{sweep_maps, FigureFiles, MAX_MAP_CELLS};
use crate::sweep::{self, RunOptions, RunSummary, SweepSpec, TableFormats};
use std::path::{Path, PathBuf};

/// [`sweep::run`], then the maps when the table in `opts.out_dir` is complete (returned with
/// the summary; none without maps).
pub fn run(spec: &SweepSpec, opts: &RunOptions) -> Result<(RunSummary, Vec<FigureFiles>)> {
    let mut summary = sweep::run(spec, opts)?;
    let mut maps = Vec::new();
    if let (Some(dir), Some(table)) = (&opts.out_dir, &summary.table) {
        if spec.has_maps() {
            maps = sweep_maps(spec, table, dir, opts.refine_boundary)?;
            summary.notes.extend(map_limit_note(spec));
        }
    }
    Ok((summary, maps))
}

/// Say so when the pictures show fewer cells than the table has rows.
fn map_limit_note(spec: &SweepSpec) -> Option<String> {
    let n: Vec<usize> = spec.axes.iter().map(|a| a.len()).collect();
    n.iter().any(|&k| k > MAX_MAP_CELLS).then(|| {
        format!(
            "the maps show at most {MAX_MAP_CELLS} cells per axis (every k-th of {} x {} points); the dataset has them all",
            n[0], n[1]
        )
    })
}

/// [`sweep::merge`], then the maps of the merged table.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    compact: bool,
    tables: TableFormats,
) -> Result<RunSummary> {
    let mut summary = sweep::merge(dirs, out, compact, tables)?;
    let spec = sweep::read_spec(out)?;
    // Maps of an earlier table in `out` must not stay beside this one.
    if let Ok(entries) = std::fs::read_dir(out) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("map_") && (name.ends_with(".png") || name.ends_with(".svg")) {
                std::fs::remove_file(e.path()).map_err(|err| Error::io(&e.path(), err))?;
            }
        }
    }
    if let Some(table) = &summary.table {
        if spec.has_maps() {
            sweep_maps(&spec, table, out, false)?;
            summary.notes.extend(map_limit_note(&spec));
        }
    }
    Ok(summary)
}
