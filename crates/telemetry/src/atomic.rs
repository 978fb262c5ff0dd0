//! Atomic file writes: write a temporary file beside the target, flush and sync it, then
//! rename it over the target. A reader sees either the old file or the complete new one,
//! never a half-written one; on any error the temporary file is removed and the target is
//! untouched.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `path` atomically: `fill` writes the content into a buffered temporary file in the
/// same directory, which is then synced and renamed to `path`.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<()>,
{
    let tmp = temp_path(path)?;
    let result = (|| {
        let file = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        let mut w = BufWriter::new(file);
        fill(&mut w)?;
        w.flush().map_err(|e| Error::io(&tmp, e))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io(&tmp, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(&tmp, e))?;
        drop(file);
        fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        // Best effort: the temporary file may not exist if creating it failed.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Replaces `path` with `bytes` atomically like [`write_atomic`] (temporary file beside it,
/// then a rename: a reader never sees a half-written file, a killed process leaves the old
/// or the new one), but **without syncing to disk**: after a power cut the file may be the
/// old one. For files rewritten many times a second whose last version is written again
/// with [`write_atomic`] at the end (the optimiser's per-generation checkpoint: an fsync
/// costs ~10 ms, a fast problem's generation far less).
pub fn replace_unsynced(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_path(path)?;
    let result = fs::write(&tmp, bytes)
        .map_err(|e| Error::io(&tmp, e))
        .and_then(|()| fs::rename(&tmp, path).map_err(|e| Error::io(path, e)));
    if result.is_err() {
        // Best effort, as in `write_atomic`.
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn temp_path(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::InvalidConfig(format!("{} is not a file path", path.display())))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
    Ok(path.with_file_name(tmp_name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replace_unsynced_replaces_and_leaves_no_temporary_file() {
        let p = scratch("unsynced.json");
        replace_unsynced(&p, b"one").unwrap();
        replace_unsynced(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        let dir = p.parent().unwrap();
        let leftovers = fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(".unsynced.json.tmp")
            })
            .count();
        assert_eq!(leftovers, 0);
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("telemetry-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn replaces_the_target_and_leaves_no_temporary() {
        let p = scratch("a.txt");
        fs::write(&p, b"old").unwrap();
        write_atomic(&p, |w| {
            w.write_all(b"new")
                .map_err(|e| Error::io(Path::new("x"), e))
        })
        .unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new");
        let leftovers: Vec<_> = fs::read_dir(p.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains("a.txt.tmp"))
            .collect();
        assert!(leftovers.is_empty());
    }

    #[test]
    fn a_failed_fill_keeps_the_old_file() {
        let p = scratch("b.txt");
        fs::write(&p, b"old").unwrap();
        let r = write_atomic(&p, |w| {
            w.write_all(b"partial").unwrap();
            Err(Error::InvalidConfig("stop".into()))
        });
        assert!(r.is_err());
        assert_eq!(fs::read(&p).unwrap(), b"old");
        let leftovers = fs::read_dir(p.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains("b.txt.tmp"))
            .count();
        assert_eq!(leftovers, 0);
    }

    #[test]
    fn a_missing_directory_is_an_io_error_naming_the_path() {
        let p = scratch("no-such-dir").join("c.txt");
        let e = write_atomic(&p, |_| Ok(())).unwrap_err();
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("no-such-dir"));
    }
}
