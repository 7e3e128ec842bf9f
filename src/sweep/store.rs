//! A sweep's directory: `spec.json`, the dataset `chunks/part-NNNNNN.parquet` (one part per
//! chunk, written atomically; see [`super::dataset`]), the tables asked for (`sweep.csv`,
//! `sweep.json`), the maps, and the merge of shard directories.

use super::dataset::{part_extent, read_part, write_part};
use super::spec::SweepSpec;
use super::table::SweepTable;
use crate::error::{Error, Result};
use crate::io::{is_temporary, remove_temporaries, write_atomic};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Tables written beside the dataset (`--table csv|json`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TableFormats {
    /// `sweep.csv`.
    pub csv: bool,
    /// `sweep.json` (up to [`MAX_JSON_ROWS`] rows).
    pub json: bool,
}

impl TableFormats {
    /// Parse `csv`, `json` or `csv,json`.
    pub fn parse(names: &[String]) -> Result<TableFormats> {
        let mut t = TableFormats::default();
        for n in names.iter().flat_map(|n| n.split(',')) {
            match n.trim() {
                "csv" => t.csv = true,
                "json" => t.json = true,
                other => return Err(Error::invalid("table", other, "csv or json")),
            }
        }
        Ok(t)
    }
}

pub(super) fn chunk_path(dir: &Path, chunk: u64) -> PathBuf {
    dir.join("chunks").join(format!("part-{chunk:06}.parquet"))
}

pub(super) fn chunk_rows(spec: &SweepSpec, chunk: u64) -> std::ops::Range<u64> {
    let start = chunk * spec.chunk_size as u64;
    start..(start + spec.chunk_size as u64).min(spec.total_rows())
}

/// `spec.json`: the spec and the foadrc version that ran it.
pub(super) fn spec_json(spec: &SweepSpec) -> String {
    let mut v = serde_json::to_value(spec).unwrap_or_default();
    if let serde_json::Value::Object(m) = &mut v {
        m.insert("foadrc_version".into(), env!("CARGO_PKG_VERSION").into());
    }
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

/// The files of a sweep run in `dir`: `spec.json`, the parts, the tables, the maps, and the
/// hidden temporaries of writes a killed run left in `dir` and `dir/chunks` (of any process:
/// [`crate::io::is_temporary`]).
fn run_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for name in ["spec.json", "sweep.csv", "sweep.json", "sweep.parquet"] {
        let p = dir.join(name);
        if p.exists() {
            out.push(p);
        }
    }
    for sub in [dir.to_path_buf(), dir.join("chunks")] {
        if let Ok(entries) = std::fs::read_dir(&sub) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                let ours = is_temporary(&name)
                    || (sub != dir && (name.starts_with("part-") || name.starts_with("chunk-")))
                    || (name.starts_with("map_")
                        && (name.ends_with(".png") || name.ends_with(".svg")));
                if ours {
                    out.push(e.path());
                }
            }
        }
    }
    out
}

/// Make `dir` ready for `spec`. A directory holding an earlier run's files is refused unless
/// `resume` (continue it: the spec must be the same) or `force` (its files are removed first),
/// so the files of two runs never stand side by side.
pub(super) fn prepare_dir(dir: &Path, spec: &SweepSpec, resume: bool, force: bool) -> Result<()> {
    let spec_path = dir.join("spec.json");
    let wanted = spec_json(spec);
    let earlier = run_files(dir);
    if force {
        for p in &earlier {
            std::fs::remove_file(p).map_err(|e| Error::io(p, e))?;
        }
    } else if resume {
        if let Ok(existing) = std::fs::read_to_string(&spec_path) {
            if existing != wanted {
                return Err(Error::io(
                    &spec_path,
                    "--resume: this directory holds a different sweep (spec.json differs: another spec or another foadrc version)",
                ));
            }
        }
        // A killed run's half-written temporary files go (parts, tables, maps, of any PID);
        // its finished parts stay.
        for p in earlier.iter().filter(|p| {
            p.file_name()
                .is_some_and(|n| is_temporary(&n.to_string_lossy()))
        }) {
            std::fs::remove_file(p).map_err(|e| Error::io(p, e))?;
        }
    } else if !earlier.is_empty() {
        let chunks = earlier
            .iter()
            .filter(|p| p.parent().is_some_and(|d| d.ends_with("chunks")))
            .count();
        return Err(Error::io(
            dir,
            format!(
                "holds the files of an earlier run ({} files, {chunks} of them chunks): --resume to continue it, --force to remove them and start over, or another --out",
                earlier.len()
            ),
        ));
    }
    std::fs::create_dir_all(dir.join("chunks")).map_err(|e| Error::io(dir, e))?;
    write_atomic(&spec_path, &wanted)
}

/// Write chunk `c` (its rows) as a part of the dataset.
pub(super) fn write_chunk(dir: &Path, spec: &SweepSpec, c: u64, table: &SweepTable) -> Result<()> {
    write_part(
        &chunk_path(dir, c),
        table,
        chunk_rows(spec, c).start,
        &spec_json(spec),
    )
}

/// Is chunk `c` on disk with the right number of rows, starting at the right index?
pub(super) fn chunk_ok(dir: &Path, spec: &SweepSpec, c: u64) -> bool {
    let rows = chunk_rows(spec, c);
    part_extent(&chunk_path(dir, c)) == Some((rows.start, rows.end - rows.start))
}

/// The whole table from the parts in `dir`, in order.
pub(super) fn assemble(dir: &Path, spec: &SweepSpec) -> Result<SweepTable> {
    let header: Vec<String> = spec.header().split(',').map(str::to_string).collect();
    let parts = (0..spec.chunk_count())
        .map(|c| read_part(&chunk_path(dir, c)))
        .collect::<Result<Vec<_>>>()?;
    SweepTable::concat(&header, parts)
}

/// Largest table also written as `sweep.json` (JSON is ~3x the CSV; beyond this, not written).
pub const MAX_JSON_ROWS: u64 = 200_000;

/// Write the tables asked for beside the dataset; returns the CSV when written.
pub(super) fn write_tables(
    dir: &Path,
    spec: &SweepSpec,
    table: &SweepTable,
    formats: TableFormats,
    notes: &mut Vec<String>,
) -> Result<Option<String>> {
    let mut csv = None;
    if formats.csv {
        let text = table.to_csv();
        write_atomic(&dir.join("sweep.csv"), &text)?;
        csv = Some(text);
    }
    if formats.json {
        write_json_table(dir, spec, table, notes)?;
    }
    Ok(csv)
}

pub(super) fn write_json_table(
    dir: &Path,
    spec: &SweepSpec,
    table: &SweepTable,
    notes: &mut Vec<String>,
) -> Result<()> {
    let path = dir.join("sweep.json");
    if table.rows() as u64 <= MAX_JSON_ROWS {
        write_atomic(&path, &table.to_json(spec))
    } else {
        // A stale JSON of an earlier, smaller sweep must not stay next to this table.
        if path.exists() {
            std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
        }
        notes.push(format!(
            "sweep.json not written: {} rows is more than {MAX_JSON_ROWS} (JSON is ~3x the CSV); the dataset (chunks/*.parquet) holds the table",
            table.rows()
        ));
        Ok(())
    }
}

/// The spec of the sweep stored in `dir` (its `spec.json`).
pub fn read_spec(dir: &Path) -> Result<SweepSpec> {
    let path = dir.join("spec.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::io(&path, e))
}

/// The complete table of the sweep in `dir` (its dataset, or a compacted `sweep.parquet`).
///
/// Only the files the spec names are read (`chunks/part-NNNNNN.parquet` for each chunk index,
/// or `sweep.parquet`): a killed run's temporaries (`.part-*.tmpPID`) and any other file in the
/// directory are never part of the table.
pub fn read_table(dir: &Path) -> Result<SweepTable> {
    let compact = dir.join("sweep.parquet");
    if compact.exists() {
        return read_part(&compact);
    }
    let spec = read_spec(dir)?;
    for c in 0..spec.chunk_count() {
        if !chunk_ok(dir, &spec, c) {
            return Err(Error::io(
                &chunk_path(dir, c),
                "missing or incomplete part (the sweep did not finish: --resume it, or merge its shards)",
            ));
        }
    }
    assemble(dir, &spec)
}

/// Replace the complete dataset in `dir` by one `sweep.parquet` (the same rows, one file:
/// easier to browse and to link); returns its path.
pub fn compact(dir: &Path) -> Result<PathBuf> {
    let spec = read_spec(dir)?;
    let table = read_table(dir)?;
    let path = dir.join("sweep.parquet");
    write_part(&path, &table, 0, &spec_json(&spec))?;
    let chunks = dir.join("chunks");
    if chunks.exists() {
        std::fs::remove_dir_all(&chunks).map_err(|e| Error::io(&chunks, e))?;
    }
    Ok(path)
}

/// Join shard directories into the dataset an unsharded run gives: every part checked (row
/// count and first index from its footer) and copied, byte for byte, into `out/chunks/`; with
/// `compact`, one `out/sweep.parquet` instead. `formats` adds the CSV / JSON tables.
///
/// A shard's parts are found by name (`chunks/part-NNNNNN.parquet`), so a temporary a killed
/// shard left is never copied; the temporaries an earlier, killed merge left in `out` are
/// removed.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    compact: bool,
    formats: TableFormats,
) -> Result<RunSummary> {
    let first = dirs.first().ok_or_else(|| {
        Error::invalid("merge", "no directories", "one or more shard directories")
    })?;
    let spec_text = std::fs::read_to_string(first.join("spec.json"))
        .map_err(|e| Error::io(&first.join("spec.json"), e))?;
    let spec: SweepSpec =
        serde_json::from_str(&spec_text).map_err(|e| Error::io(&first.join("spec.json"), e))?;
    for d in dirs {
        let t = std::fs::read_to_string(d.join("spec.json"))
            .map_err(|e| Error::io(&d.join("spec.json"), e))?;
        if t != spec_text {
            return Err(Error::io(
                &d.join("spec.json"),
                "belongs to a different sweep than the first directory",
            ));
        }
    }
    let holders: Vec<&PathBuf> = (0..spec.chunk_count())
        .map(|c| {
            dirs.iter().find(|d| chunk_ok(d, &spec, c)).ok_or_else(|| {
                Error::invalid(
                    "merge",
                    format!("chunk {c}"),
                    "every chunk present in some shard directory (run the missing shards, or --resume)",
                )
            })
        })
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(out.join("chunks")).map_err(|e| Error::io(out, e))?;
    remove_temporaries(out)?;
    remove_temporaries(&out.join("chunks"))?;
    write_atomic(&out.join("spec.json"), &spec_text)?;
    let mut table = SweepTable::parse(&(spec.header() + "\n"))?;
    for (c, holder) in holders.iter().enumerate() {
        let from = chunk_path(holder, c as u64);
        let part = read_part(&from)?;
        if !compact {
            let to = chunk_path(out, c as u64);
            let same = std::fs::canonicalize(&from).ok() == std::fs::canonicalize(&to).ok();
            if !same {
                let bytes = std::fs::read(&from).map_err(|e| Error::io(&from, e))?;
                crate::io::write_atomic_bytes(&to, &bytes)?;
            }
        }
        table.append(part)?;
    }
    if compact {
        write_part(&out.join("sweep.parquet"), &table, 0, &spec_text)?;
        // The parts of an earlier merge into `out` must not stand beside the compacted file.
        if let Ok(entries) = std::fs::read_dir(out.join("chunks")) {
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with("part-") {
                    std::fs::remove_file(e.path()).map_err(|err| Error::io(&e.path(), err))?;
                }
            }
        }
    }
    let mut notes = Vec::new();
    let csv = write_tables(out, &spec, &table, formats, &mut notes)?;
    Ok(RunSummary {
        total_rows: spec.total_rows(),
        chunks: spec.chunk_count(),
        computed_chunks: 0,
        reused_chunks: spec.chunk_count(),
        complete: true,
        csv,
        table: Some(table),
        notes,
    })
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Rows in the whole sweep.
    pub total_rows: u64,
    /// Chunks in the whole sweep.
    pub chunks: u64,
    /// Chunks computed by this run.
    pub computed_chunks: u64,
    /// Chunks found on disk and kept (resume).
    pub reused_chunks: u64,
    /// Whether the final table is complete (all chunks present).
    pub complete: bool,
    /// The final table as CSV (header + rows) when complete and asked for: always without an
    /// output directory, with one when `sweep.csv` was written (`--table csv`).
    #[serde(skip)]
    pub csv: Option<String>,
    /// The same table, parsed once (maps, counts and JSON read it).
    #[serde(skip)]
    pub table: Option<SweepTable>,
    /// What the run could not do as asked (a format limit, ...), in words.
    pub notes: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{run, Axis, Base, RunOptions};

    #[test]
    fn chunks_are_checked_and_merged_in_order() {
        let dir = std::env::temp_dir().join(format!("foadrc-store-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut spec = SweepSpec::new(Base::default());
        spec.set_axis(Axis::parse("K=log:1:1000:5").unwrap());
        spec.chunk_size = 4;
        let opts = RunOptions {
            out_dir: Some(dir.clone()),
            ..RunOptions::default()
        };
        let summary = run(&spec, &opts).unwrap();
        assert_eq!(chunk_rows(&spec, 3), 12..15);
        assert!((0..spec.chunk_count()).all(|c| chunk_ok(&dir, &spec, c)));
        // A truncated part is not accepted as finished.
        std::fs::write(chunk_path(&dir, 1), "PAR1").unwrap();
        assert!(!chunk_ok(&dir, &spec, 1));
        assert_eq!(read_spec(&dir).unwrap(), spec);
        assert_eq!(summary.table.unwrap().rows(), 15);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_json_limit_is_stated_and_no_stale_json_stays() {
        let dir = std::env::temp_dir().join(format!("foadrc-json-limit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("sweep.json"), "stale").unwrap();
        let mut csv = String::from("index,margin\n");
        for i in 0..=MAX_JSON_ROWS {
            csv.push_str(&format!("{i},0.5\n"));
        }
        let table = SweepTable::parse(&csv).unwrap();
        let mut notes = Vec::new();
        let spec = SweepSpec::new(crate::sweep::Base::default());
        write_json_table(&dir, &spec, &table, &mut notes).unwrap();
        assert!(!dir.join("sweep.json").exists());
        assert!(notes[0].contains("200000"), "{notes:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
