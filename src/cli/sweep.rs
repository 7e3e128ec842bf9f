//! `foadrc sweep` and `foadrc merge`: stability tables over grids, in chunks, shards and maps.

use super::args::{parse_controller, OutputFormat, PointArgs, JSON_CSV};
use foadrc::output::sweep_dir;
use foadrc::sweep::{Axis, Base, RunOptions, Shard, SweepSpec, TableFormats};
use foadrc::{Controller, Error, Result};
use std::path::PathBuf;

/// Flags of `sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A TOML sweep spec (see analysis/); flags below override or extend it.
    spec: Option<PathBuf>,
    /// Controllers (repeat or comma-separate; default: the spec's, else all three).
    #[arg(long, value_delimiter = ',', value_parser = parse_controller)]
    controller: Vec<Controller>,
    /// An axis: NAME=lin:FROM:TO:N, NAME=log:FROM:TO:N or NAME=V1,V2,... (NAME: mu a0 b0 b K
    /// omega_o delay, or a named parameter of --plant).
    #[arg(long, allow_hyphen_values = true)]
    axis: Vec<String>,
    /// An uncertain range NAME=LO:HI (repeat; a0 b0 b delay or a named plant parameter): adds
    /// the output `robust`, every grid point's controller proven (or refuted) over this box
    /// (see `foadrc robust`), and with two axes a robust map.
    #[arg(long, allow_hyphen_values = true)]
    uncertain: Vec<String>,
    /// Budget of cells of each point's robust proof (a point that needs more is undecided)
    /// [default: 20000].
    #[arg(long)]
    max_cells: Option<usize>,
    #[command(flatten)]
    point: PointArgs,
    /// Output directory: spec.json, the Parquet dataset chunks/part-NNNNNN.parquet (one part per
    /// chunk), the maps. Without it the table goes to stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the table as sweep.csv and/or sweep.json beside the dataset (csv, json, csv,json).
    #[arg(long, value_delimiter = ',')]
    table: Vec<String>,
    /// Table format on stdout: csv, or json ({"params": the spec, "units", "rows": [row objects]}).
    #[arg(long, value_enum, default_value_t = OutputFormat::Csv)]
    format: OutputFormat,
    /// Keep the chunks already in --out and compute only the missing ones.
    #[arg(long)]
    resume: bool,
    /// Remove the files of an earlier run in --out first (without it they are refused).
    #[arg(long)]
    force: bool,
    /// Compute only shard i of n (0-based, i/n); default from SLURM_ARRAY_TASK_ID/COUNT if set.
    #[arg(long)]
    shard: Option<String>,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Rows per chunk.
    #[arg(long)]
    chunk_size: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Bisect the maps' stability boundary on the verdict at every grid edge it crosses (default:
    /// linear interpolation of the margin between cell centres).
    #[arg(long)]
    refine_boundary: bool,
}

/// Flags of `merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// One sweep.parquet instead of the parts.
    #[arg(long)]
    compact: bool,
    /// Also write the table as sweep.csv and/or sweep.json (csv, json, csv,json).
    #[arg(long, value_delimiter = ',')]
    table: Vec<String>,
}

/// Run `sweep`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(JSON_CSV)?;
    let mut spec = match &a.spec {
        Some(path) => SweepSpec::from_file(path)?,
        None => SweepSpec::new(Base::default()),
    };
    spec.base = a.point.apply(spec.base)?;
    if !a.controller.is_empty() {
        spec.controllers = a.controller;
    }
    for text in &a.axis {
        spec.set_axis(Axis::parse(text)?);
    }
    if let Some(c) = a.chunk_size {
        spec.chunk_size = c;
    }
    if !a.uncertain.is_empty() {
        for u in &a.uncertain {
            foadrc::analysis::robust::Range::parse(u)?;
        }
        spec.set_uncertain(a.uncertain.clone());
    }
    if a.max_cells.is_some() {
        spec.robust_max_cells = a.max_cells;
    }
    let shard = match &a.shard {
        Some(t) => Shard::parse(t)?,
        None => Shard::from_slurm(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
    };
    let opts = RunOptions {
        out_dir: a.out.clone(),
        shard,
        resume: a.resume,
        force: a.force,
        threads: a.threads,
        progress: !a.quiet,
        max_chunks: None,
        tables: TableFormats::parse(&a.table)?,
        refine_boundary: a.refine_boundary,
    };
    if a.out.is_none() && !a.table.is_empty() {
        return Err(Error::invalid(
            "table",
            a.table.join(","),
            "an --out DIR to write the table into (without it the table goes to stdout: --format)",
        ));
    }
    let (summary, _maps) = sweep_dir::run(&spec, &opts)?;
    for note in &summary.notes {
        eprintln!("note: {note}");
    }
    match (&a.out, summary.csv) {
        (None, Some(csv)) => match (format, &summary.table) {
            (OutputFormat::Json, Some(table)) => Ok(table.to_json(&spec)),
            _ => Ok(csv),
        },
        (Some(dir), _) => Ok(format!(
            "{} rows in {} chunks: {} computed now, {} kept from before; {}\n",
            summary.total_rows,
            summary.chunks,
            summary.computed_chunks,
            summary.reused_chunks,
            if summary.complete {
                format!("dataset {}", dir.join("chunks").display())
            } else {
                "incomplete (other shards pending: foadrc merge)".into()
            }
        )),
        (None, None) => Err(Error::Numerical("sweep incomplete".into())),
    }
}

/// Run `merge`.
pub fn run_merge(a: MergeArgs) -> Result<String> {
    let summary = sweep_dir::merge(&a.dirs, &a.out, a.compact, TableFormats::parse(&a.table)?)?;
    for note in &summary.notes {
        eprintln!("note: {note}");
    }
    Ok(format!(
        "{} rows from {} chunks -> {}\n",
        summary.total_rows,
        summary.chunks,
        if a.compact {
            a.out.join("sweep.parquet")
        } else {
            a.out.join("chunks")
        }
        .display()
    ))
}
