//! A sweep's directory: `spec.json`, `chunks/chunk-NNNNNN.csv` (written atomically), the
//! assembled `sweep.csv` / `sweep.json`, and the merge of shard directories.

use super::engine::RunSummary;
use super::spec::SweepSpec;
use super::table::SweepTable;
use crate::error::{Error, Result};
use crate::io::write_atomic;
use std::path::{Path, PathBuf};

pub(super) fn chunk_path(dir: &Path, chunk: u64) -> PathBuf {
    dir.join("chunks").join(format!("chunk-{chunk:06}.csv"))
}

pub(super) fn chunk_rows(spec: &SweepSpec, chunk: u64) -> std::ops::Range<u64> {
    let start = chunk * spec.chunk_size as u64;
    start..(start + spec.chunk_size as u64).min(spec.total_rows())
}

fn spec_json(spec: &SweepSpec) -> String {
    serde_json::to_string_pretty(spec).unwrap_or_default() + "\n"
}

/// The files of a sweep run in `dir`: `spec.json`, the chunks, the tables, the maps.
fn run_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for name in ["spec.json", "sweep.csv", "sweep.json"] {
        let p = dir.join(name);
        if p.exists() {
            out.push(p);
        }
    }
    for sub in [dir.to_path_buf(), dir.join("chunks")] {
        if let Ok(entries) = std::fs::read_dir(&sub) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                let ours = (sub != dir && name.starts_with("chunk-"))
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
                    "--resume: this directory holds a different sweep (spec.json differs)",
                ));
            }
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

/// Is chunk `c` on disk with the right number of rows, starting at the right index?
pub(super) fn chunk_ok(dir: &Path, spec: &SweepSpec, c: u64) -> bool {
    let Ok(text) = std::fs::read_to_string(chunk_path(dir, c)) else {
        return false;
    };
    let rows = chunk_rows(spec, c);
    text.lines().count() as u64 == rows.end - rows.start
        && text.split(',').next().and_then(|i| i.parse::<u64>().ok()) == Some(rows.start)
}

pub(super) fn assemble(dir: &Path, spec: &SweepSpec) -> Result<String> {
    let mut csv = spec.header() + "\n";
    for c in 0..spec.chunk_count() {
        let p = chunk_path(dir, c);
        csv.push_str(&std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?);
    }
    Ok(csv)
}

/// Largest table also written as `sweep.json` (JSON is ~3x the CSV; beyond this, CSV only).
pub const MAX_JSON_ROWS: u64 = 200_000;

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
            "sweep.json not written: {} rows is more than {MAX_JSON_ROWS} (JSON is ~3x the CSV); sweep.csv holds the table",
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

/// Join shard directories into the table an unsharded run gives (byte for byte).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<RunSummary> {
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
    let mut csv = spec.header() + "\n";
    for c in 0..spec.chunk_count() {
        let holder = dirs.iter().find(|d| chunk_ok(d, &spec, c)).ok_or_else(|| {
            Error::invalid(
                "merge",
                format!("chunk {c}"),
                "every chunk present in some shard directory (run the missing shards, or --resume)",
            )
        })?;
        let p = chunk_path(holder, c);
        csv.push_str(&std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?);
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    write_atomic(&out.join("spec.json"), &spec_text)?;
    write_atomic(&out.join("sweep.csv"), &csv)?;
    let table = SweepTable::parse(&csv)?;
    let mut notes = Vec::new();
    write_json_table(out, &spec, &table, &mut notes)?;
    Ok(RunSummary {
        total_rows: spec.total_rows(),
        chunks: spec.chunk_count(),
        computed_chunks: 0,
        reused_chunks: spec.chunk_count(),
        complete: true,
        csv: Some(csv),
        table: Some(table),
        notes,
    })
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
        // A truncated chunk is not accepted as finished.
        std::fs::write(chunk_path(&dir, 1), "4,iadrc\n").unwrap();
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
