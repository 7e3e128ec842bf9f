//! The sweep engine: rows computed in parallel chunks (rayon), each row a certified verdict
//! from a cached [`VerdictSolver`](crate::analysis::stability::VerdictSolver); finished chunks
//! go to the store at once, as parts of the Parquet dataset.

use super::point::{Base, Param};
use super::row::{emit_point, ColumnSink, Columns, CsvSink, RowSink, SolverCache};
use super::spec::SweepSpec;
use super::store::{
    assemble, chunk_ok, chunk_rows, prepare_dir, write_chunk, write_tables, RunSummary,
    TableFormats,
};
use super::table::SweepTable;
use crate::error::{Error, Result};
use crate::model::Controller;
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

/// A sweep with its axis values expanded.
struct Plan {
    spec: SweepSpec,
    values: Vec<Vec<f64>>,
    per_controller: u64,
    columns: Columns,
}

impl Plan {
    fn new(spec: &SweepSpec) -> Result<Plan> {
        spec.validate()?;
        let values: Vec<Vec<f64>> = spec
            .axes
            .iter()
            .map(|a| a.values())
            .collect::<Result<_>>()?;
        let per_controller = values.iter().map(|v| v.len() as u64).product();
        Ok(Plan {
            columns: Columns::of(spec)?,
            spec: spec.clone(),
            values,
            per_controller,
        })
    }

    /// Controller and point of row `index`; the axis values go to `vals`.
    fn point(&self, index: u64, vals: &mut Vec<f64>) -> (Controller, Base) {
        let c = self.spec.controllers[(index / self.per_controller) as usize];
        let mut rest = index % self.per_controller;
        vals.clear();
        vals.resize(self.values.len(), 0.0);
        for k in (0..self.values.len()).rev() {
            let n = self.values[k].len() as u64;
            vals[k] = self.values[k][(rest % n) as usize];
            rest /= n;
        }
        let mut base = self.spec.base.with_b_fixed();
        for (a, &v) in self.spec.axes.iter().zip(vals.iter()) {
            base.set(a.param, v);
        }
        (c, base)
    }
}

/// Evaluate row `index` and append it to `line` as CSV (with newline).
fn write_row(plan: &Plan, cache: &mut SolverCache, index: u64, line: &mut String) {
    emit_row(plan, cache, index, &mut CsvSink { line, first: true });
}

/// Evaluate row `index` and append it to the columns of `table`.
fn push_row(plan: &Plan, cache: &mut SolverCache, index: u64, table: &mut SweepTable) {
    emit_row(plan, cache, index, &mut ColumnSink { table, k: 0 });
}

fn emit_row(plan: &Plan, cache: &mut SolverCache, index: u64, sink: &mut impl RowSink) {
    let mut vals = std::mem::take(&mut cache.values);
    let (c, base) = plan.point(index, &mut vals);
    emit_point(&plan.columns, cache, index, c, &base, &vals, sink);
    cache.values = vals;
}

/// What a sweep with an input delay should say: its verdicts come from the argument principle,
/// which gives no roots, so the margin and pole columns of those rows are empty.
fn delay_notes(spec: &SweepSpec) -> Vec<String> {
    let delayed = spec.base.delay > 0.0 || spec.axes.iter().any(|a| a.param == Param::Delay);
    if !delayed {
        return vec![];
    }
    vec!["rows with a delay > 0: verdict and unstable count by the argument principle on the imaginary axis (a quasi-polynomial has no companion roots), so margin, margin_s, pole and damping are empty there".into()]
}

/// Rows evaluated together by one worker inside a chunk.
const ROW_BLOCK: u64 = 16;

/// Which part of a sweep this process computes: chunks with `chunk % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    /// This shard, `0 <= index < count`.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parse `i/n` (0-based `i`).
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || Error::invalid("shard", text, "i/n with 0 <= i < n (0-based), e.g. 3/16");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (i, n): (u64, u64) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || i >= n {
            return Err(bad());
        }
        Ok(Shard { index: i, count: n })
    }

    /// From a Slurm array job: `SLURM_ARRAY_TASK_ID` (offset by `SLURM_ARRAY_TASK_MIN`, so
    /// `--array=1-16` works) and `SLURM_ARRAY_TASK_COUNT`; `None` outside an array job.
    pub fn from_slurm(env: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>> {
        let (Some(id), Some(count)) = (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let min = env("SLURM_ARRAY_TASK_MIN").unwrap_or_else(|| "0".into());
        let parse = |name: &'static str, v: &str| {
            v.trim()
                .parse::<u64>()
                .map_err(|_| Error::invalid(name, v, "a non-negative integer"))
        };
        let (id, count, min) = (
            parse("SLURM_ARRAY_TASK_ID", &id)?,
            parse("SLURM_ARRAY_TASK_COUNT", &count)?,
            parse("SLURM_ARRAY_TASK_MIN", &min)?,
        );
        if id < min || count == 0 || id - min >= count {
            return Err(Error::invalid(
                "SLURM_ARRAY_TASK_ID",
                id,
                "an id in [SLURM_ARRAY_TASK_MIN, MIN + SLURM_ARRAY_TASK_COUNT)",
            ));
        }
        Ok(Some(Shard {
            index: id - min,
            count,
        }))
    }

    fn owns(&self, chunk: u64) -> bool {
        chunk % self.count == self.index
    }
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Directory for chunks, spec and final table (`None`: keep rows in memory only).
    pub out_dir: Option<PathBuf>,
    /// The part to compute.
    pub shard: Shard,
    /// Skip chunks already on disk (they must belong to the same spec).
    pub resume: bool,
    /// Remove the files of an earlier run in `out_dir` first (else they are an error).
    pub force: bool,
    /// Threads (`0`: all cores).
    pub threads: usize,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Stop after this many chunks have been computed (for tests of interruption).
    pub max_chunks: Option<u64>,
    /// Tables written beside the dataset when the sweep is complete (`--table csv|json`).
    pub tables: TableFormats,
    /// Bisect every crossing of the maps' stability boundary on the verdict along its grid edge
    /// (instead of interpolating the margin linearly).
    pub refine_boundary: bool,
}

impl RunOptions {
    /// Check that the options fit together: sharding and resuming need an output directory.
    pub fn validate(&self) -> Result<()> {
        if self.out_dir.is_none() && self.shard != Shard::ALL {
            return Err(Error::invalid(
                "shard",
                format!("{}/{}", self.shard.index, self.shard.count),
                "a sharded sweep needs --out DIR (merge the shard directories afterwards)",
            ));
        }
        if self.resume && self.force {
            return Err(Error::invalid(
                "force",
                "--force with --resume",
                "one of them: --resume continues a run, --force starts over",
            ));
        }
        if self.out_dir.is_none() && self.force {
            return Err(Error::invalid(
                "force",
                "--force",
                "an --out DIR whose earlier run to remove",
            ));
        }
        if self.out_dir.is_none() && self.resume {
            return Err(Error::invalid(
                "resume",
                "--resume",
                "an --out DIR holding the earlier run",
            ));
        }
        Ok(())
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            out_dir: None,
            shard: Shard::ALL,
            resume: false,
            force: false,
            threads: 0,
            progress: false,
            max_chunks: None,
            tables: TableFormats::default(),
            refine_boundary: false,
        }
    }
}

/// Compute (part of) a sweep.
///
/// ```
/// use foadrc::sweep::{run, Axis, Base, RunOptions, SweepSpec};
/// let mut spec = SweepSpec::new(Base::default());
/// spec.axes.push(Axis::parse("K=log:1:1000:4").unwrap());
/// let summary = run(&spec, &RunOptions::default()).unwrap();
/// let csv = summary.csv.unwrap();
/// assert_eq!(csv.lines().count(), 1 + 3 * 4);
/// assert!(csv.lines().nth(1).unwrap().starts_with("0,iadrc,1,4,5,stable"));
/// ```
pub fn run(spec: &SweepSpec, opts: &RunOptions) -> Result<RunSummary> {
    opts.validate()?;
    let plan = Plan::new(spec)?;
    let chunks = spec.chunk_count();
    if let Some(dir) = &opts.out_dir {
        prepare_dir(dir, spec, opts.resume, opts.force)?;
    }
    let owned: Vec<u64> = (0..chunks).filter(|&c| opts.shard.owns(c)).collect();
    let (done, pending): (Vec<u64>, Vec<u64>) = owned
        .into_iter()
        .partition(|&c| opts.resume && opts.out_dir.as_ref().is_some_and(|d| chunk_ok(d, spec, c)));
    let todo: Vec<u64> = pending
        .into_iter()
        .take(opts.max_chunks.map(|m| m as usize).unwrap_or(usize::MAX))
        .collect();
    let reused = done.len() as u64;
    let bar = progress_bar(opts.progress, todo.len() as u64);
    let header: Vec<String> = spec.header().split(',').map(str::to_string).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| Error::Numerical(format!("thread pool: {e}")))?;
    let in_memory: Vec<(u64, String, Option<SweepTable>)> = pool.install(|| {
        todo.par_iter()
            .map(|&chunk| -> Result<(u64, String, Option<SweepTable>)> {
                // Rows of a chunk in blocks, also in parallel, joined in order.
                let rows = chunk_rows(spec, chunk);
                let starts: Vec<u64> = (rows.start..rows.end).step_by(ROW_BLOCK as usize).collect();
                let block_rows = |start: u64| start..(start + ROW_BLOCK).min(rows.end);
                let mut kept = None;
                let text = if let Some(dir) = &opts.out_dir {
                    // Typed columns straight into the Parquet part: no text in between.
                    let blocks: Vec<SweepTable> = starts
                        .into_par_iter()
                        .map_init(SolverCache::default, |cache, start| {
                            let mut t = SweepTable::empty(&header);
                            for i in block_rows(start) {
                                push_row(&plan, cache, i, &mut t);
                            }
                            t
                        })
                        .collect();
                    let table = SweepTable::concat(&header, blocks)?;
                    write_chunk(dir, spec, chunk, &table)?;
                    kept = Some(table);
                    String::new()
                } else {
                    let blocks: Vec<String> = starts
                        .into_par_iter()
                        .map_init(SolverCache::default, |cache, start| {
                            let mut text = String::with_capacity(160 * ROW_BLOCK as usize);
                            for i in block_rows(start) {
                                write_row(&plan, cache, i, &mut text);
                            }
                            text
                        })
                        .collect();
                    blocks.concat()
                };
                bar.inc(1);
                Ok((chunk, text, kept))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    bar.finish_and_clear();
    let computed = in_memory.len() as u64;
    let mut summary = RunSummary {
        total_rows: spec.total_rows(),
        chunks,
        computed_chunks: computed,
        reused_chunks: reused,
        complete: false,
        csv: None,
        table: None,
        notes: delay_notes(spec),
    };
    if let Some(dir) = &opts.out_dir {
        if (0..chunks).all(|c| chunk_ok(dir, spec, c)) {
            // Computed now in full: the tables in memory are the parts' rows; else read the parts.
            let table = if computed == chunks {
                let mut parts = in_memory;
                parts.sort_by_key(|r| r.0);
                let parts = parts
                    .into_iter()
                    .map(|(_, _, t)| t.ok_or_else(|| Error::System("a part without rows".into())))
                    .collect::<Result<Vec<_>>>()?;
                SweepTable::concat(&header, parts)?
            } else {
                assemble(dir, spec)?
            };
            summary.csv = write_tables(dir, spec, &table, opts.tables, &mut summary.notes)?;
            summary.complete = true;
            summary.table = Some(table);
        }
    } else if computed == chunks {
        let mut rows = in_memory;
        rows.sort_by_key(|r| r.0);
        let mut csv = spec.header() + "\n";
        for (_, t, _) in rows {
            csv.push_str(&t);
        }
        summary.complete = true;
        summary.table = Some(SweepTable::parse(&csv)?);
        summary.csv = Some(csv);
    }
    Ok(summary)
}

fn progress_bar(show: bool, n: u64) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(n);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "sweep {bar:40} {pos}/{len} chunks, {elapsed} elapsed, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}
