//! File output shared by every layer (like [`crate::error`]): whole-file writes that readers
//! never see half done, and the cleanup of what a killed writer left; and the one input format,
//! named numeric columns from CSV or Parquet ([`table`]).
//!
//! Every file foadrc writes goes through a hidden temporary beside its target
//! (`.NAME.tmpPID`, or `.NAME.tmpPID.EXT` where the writer needs the extension, e.g. an image
//! encoder that picks the format from it) and a rename. A process killed mid-write therefore
//! leaves only such a temporary: never a file with the target's name and half its bytes.
//! [`is_temporary`] recognises them (of any process), and every command that writes into a
//! directory an earlier run may have written ([`remove_temporaries`]) removes them first.

pub mod table;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Write `text` to `path` through a temporary file and a rename: readers never see a half file.
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    write_atomic_bytes(path, text.as_bytes())
}

/// [`write_atomic`] for bytes. The temporary file is hidden (`.NAME.tmpPID` beside `path`), so
/// a process killed mid-write leaves nothing that dataset readers (pyarrow, polars, DuckDB skip
/// dotfiles) or a resumed run would take for a finished file.
pub fn write_atomic_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temporary_path(path, false);
    std::fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, e))?;
    finish(&tmp, path)
}

/// Atomic write by a writer that creates the file itself (`write` gets the temporary path,
/// which keeps `path`'s extension: `.NAME.tmpPID.EXT`). A failed writer leaves no temporary.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = temporary_path(path, true);
    if let Err(e) = write(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    finish(&tmp, path)
}

fn finish(tmp: &Path, path: &Path) -> Result<()> {
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        Error::io(path, e)
    })
}

/// The hidden temporary beside `path` for this process.
fn temporary_path(path: &Path, keep_extension: bool) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut tmp = format!(".{name}.tmp{}", std::process::id());
    if keep_extension {
        if let Some(ext) = path.extension() {
            tmp.push('.');
            tmp.push_str(&ext.to_string_lossy());
        }
    }
    path.with_file_name(tmp)
}

/// Is `name` (a file name, no directory) a temporary of [`write_atomic`] or
/// [`write_atomic_with`], of any process: `.NAME.tmpPID` or `.NAME.tmpPID.EXT`?
pub fn is_temporary(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else {
        return false;
    };
    let Some(at) = rest.rfind(".tmp") else {
        return false;
    };
    if at == 0 {
        return false;
    }
    let tail = &rest[at + 4..];
    let (pid, ext) = tail.split_once('.').unwrap_or((tail, ""));
    !pid.is_empty()
        && pid.bytes().all(|b| b.is_ascii_digit())
        && ext.bytes().all(|b| b.is_ascii_alphanumeric())
}

/// The temporaries (of any process) directly in `dir` (not in its subdirectories), sorted; an
/// unreadable or missing directory has none.
pub fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| is_temporary(&e.file_name().to_string_lossy()))
        .map(|e| e.path())
        .collect();
    out.sort();
    out
}

/// Remove what killed writers left directly in `dir` (see [`temporaries`]); returns how many.
/// Call it before writing into a directory that an earlier run may have written: the directory
/// is then the caller's, and a temporary in it can only be a dead run's.
pub fn remove_temporaries(dir: &Path) -> Result<usize> {
    let stale = temporaries(dir);
    for p in &stale {
        match std::fs::remove_file(p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io(p, e)),
        }
    }
    Ok(stale.len())
}

/// Remove the temporaries a killed writer of `path` left beside it (`.NAME.tmpPID[.EXT]` of
/// `path`'s name, any PID), for a command that writes one file into a directory it does not
/// own (a `--png` beside the user's other files); returns how many.
pub fn remove_temporaries_of(path: &Path) -> Result<usize> {
    let Some(name) = path.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Ok(0);
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let prefix = format!(".{name}.tmp");
    let mut n = 0;
    for p in temporaries(&dir) {
        let own = p
            .file_name()
            .is_some_and(|f| f.to_string_lossy().starts_with(&prefix));
        if own {
            std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
            n += 1;
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_writes_leave_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("foadrc-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.txt");
        write_atomic(&path, "one").unwrap();
        write_atomic(&path, "two").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "two");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let e = write_atomic(&dir.join("missing/b.txt"), "x").unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        // A writer that fails leaves neither the target nor its temporary.
        let failed = write_atomic_with(&dir.join("c.png"), |tmp| {
            std::fs::write(tmp, "half").unwrap();
            Err(Error::io(tmp, "encoder failed"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        write_atomic_with(&dir.join("d.png"), |tmp| {
            assert!(tmp.to_string_lossy().ends_with(".png"), "{}", tmp.display());
            assert!(is_temporary(&tmp.file_name().unwrap().to_string_lossy()));
            std::fs::write(tmp, "png").map_err(|e| Error::io(tmp, e))
        })
        .unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("d.png")).unwrap(), "png");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn temporaries_of_any_process_are_recognised_and_nothing_else() {
        for name in [
            ".part-000008.parquet.tmp26645",
            ".report.json.tmp1",
            ".fig4.png.tmp999.png",
            ".map_stable.svg.tmp42.svg",
        ] {
            assert!(is_temporary(name), "{name}");
        }
        for name in [
            "part-000008.parquet",
            "part-000008.parquet.tmp26645",
            ".tmp123",
            ".a.tmp",
            ".a.tmpx12",
            ".a.tmp12.p-g",
            ".gitignore",
            "report.json",
        ] {
            assert!(!is_temporary(name), "{name}");
        }
        let dir = std::env::temp_dir().join(format!("foadrc-io-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        for name in [".a.csv.tmp7", ".b.png.tmp8.png", "keep.csv", ".hidden"] {
            std::fs::write(dir.join(name), "x").unwrap();
        }
        std::fs::write(dir.join("sub/.c.csv.tmp9"), "x").unwrap();
        assert_eq!(temporaries(&dir).len(), 2);
        assert_eq!(remove_temporaries(&dir).unwrap(), 2);
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, [".hidden", "keep.csv", "sub"]);
        assert_eq!(remove_temporaries(&dir.join("missing")).unwrap(), 0);
        // Of one target only: the other target's temporary stays.
        for name in [".f.png.tmp3.png", ".g.png.tmp4.png"] {
            std::fs::write(dir.join(name), "x").unwrap();
        }
        assert_eq!(remove_temporaries_of(&dir.join("f.png")).unwrap(), 1);
        assert_eq!(temporaries(&dir), [dir.join(".g.png.tmp4.png")]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
