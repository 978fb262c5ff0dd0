//! Atomic file writes: write a temporary file beside the target, flush and sync it, then
//! rename it over the target. A reader sees either the old file or the complete new one,
//! never a half-written one; on any error the temporary file is removed and the target is
//! untouched.
//!
//! **Temporary names** are `.<file>.tmp-<pid>-<token>-<n>`: the process id, a token drawn
//! once per process from the clock (two processes of the same pid in different PID
//! namespaces sharing a folder still differ) and a per-process counter, so no two writers -
//! threads or processes - ever share one (issue 15: two runs into one folder failed on a
//! shared temporary name).
//!
//! **Folder locks** ([`DirLock`]): a run owns its output folder through an OS file lock
//! (`flock`/`LockFileEx` via [`File::try_lock`]) on `<folder>/.lock`, which the kernel
//! releases when the process dies, so a second concurrent run into the same folder fails at
//! once instead of mixing its files with the first's. The lock holder removes the stale
//! temporaries of killed runs ([`DirLock::acquire`]).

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
    write_via_temp(path, fill, true)
}

/// [`write_atomic`] without the sync: `fill` writes a buffered temporary file that is then
/// renamed over `path` (complete or absent after a kill, possibly the old file after a
/// power cut). For outputs that the caller syncs together with others
/// ([`sync_files_and_dir`], once per experiment).
pub fn write_atomic_unsynced<F>(path: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<()>,
{
    write_via_temp(path, fill, false)
}

/// The body of [`write_atomic`] (`sync`) and [`write_atomic_unsynced`]: a temporary file
/// beside `path`, filled, flushed, synced if asked, renamed; removed on any error.
fn write_via_temp<F>(path: &Path, fill: F, sync: bool) -> Result<()>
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
        if sync {
            file.sync_all().map_err(|e| Error::io(&tmp, e))?;
        }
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

/// The fsync policy of a folder of outputs (issue 16: sync once per experiment, not once
/// per file): the files are written with [`replace_unsynced`] (complete or absent after a
/// kill), then this syncs every one of `files` and the folder `dir` (so the renames that
/// put them there survive a power cut), after which the caller writes its completion marker
/// with [`write_atomic`] and calls this once more with no files. After a power cut, a
/// folder whose marker is there holds every file complete. The files are synced from
/// parallel threads, so that the filesystem can commit them in one journal transaction
/// rather than one per file.
pub fn sync_files_and_dir(files: &[PathBuf], dir: &Path) -> Result<()> {
    let sync = |p: &Path| {
        File::open(p)
            .and_then(|f| f.sync_all())
            .map_err(|e| Error::io(p, e))
    };
    std::thread::scope(|scope| {
        let handles: Vec<_> = files.iter().map(|p| scope.spawn(move || sync(p))).collect();
        handles.into_iter().try_for_each(|h| {
            h.join()
                .unwrap_or_else(|_| Err(Error::InvalidLog("a sync thread panicked".into())))
        })
    })?;
    sync(dir)
}

/// The marker of a temporary file name: `.<file>.tmp-...`.
const TEMP_MARKER: &str = ".tmp-";

/// A per-process token: the low bits of the clock at first use, mixed with the pid.
fn process_token() -> u32 {
    static TOKEN: std::sync::OnceLock<u32> = std::sync::OnceLock::new();
    *TOKEN.get_or_init(|| {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let x = nanos ^ (u64::from(std::process::id()) << 32);
        // splitmix64 finaliser: any bit of the clock changes about half the token
        let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) as u32
    })
}

fn temp_path(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::InvalidConfig(format!("{} is not a file path", path.display())))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(
        "{TEMP_MARKER}{}-{:08x}-{n}",
        std::process::id(),
        process_token()
    ));
    Ok(path.with_file_name(tmp_name))
}

/// Whether `name` is a temporary file name of this module.
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.contains(TEMP_MARKER)
}

/// An exclusive OS lock on an output folder, held until dropped (or the process dies).
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

/// The name of the lock file in a locked folder.
pub const LOCK_FILE: &str = ".lock";

impl DirLock {
    /// Creates `dir` if needed and locks it, without waiting: an [`Error::Io`] of kind
    /// `WouldBlock` naming the holder when another process (or another lock in this one)
    /// holds it. Then removes the temporary
    /// files that killed writers left in `dir` (only the lock holder writes there, so every
    /// temporary present is stale); returns how many were removed with the lock.
    pub fn acquire(dir: &Path) -> Result<(DirLock, usize)> {
        fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        loop {
            let file = fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| Error::io(&path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    let holder = fs::read_to_string(&path).unwrap_or_default();
                    return Err(Error::io(
                        dir,
                        std::io::Error::new(
                            std::io::ErrorKind::WouldBlock,
                            format!(
                                "another run is writing into this folder ({}); wait for it \
                                 to finish or choose another --out",
                                holder.trim()
                            ),
                        ),
                    ));
                }
                Err(fs::TryLockError::Error(e)) => return Err(Error::io(&path, e)),
            }
            // The previous holder removes the file before unlocking: if the path is no
            // longer the file locked, it was removed meanwhile - lock the new one.
            if !same_file(&file, &path) {
                continue;
            }
            let mut lock = DirLock { file, path };
            lock.file
                .set_len(0)
                .and_then(|()| {
                    writeln!(
                        lock.file,
                        "pid {} ({})",
                        std::process::id(),
                        std::env::args().collect::<Vec<_>>().join(" ")
                    )
                })
                .map_err(|e| Error::io(&lock.path, e))?;
            let removed = remove_temporaries(dir)?;
            return Ok((lock, removed));
        }
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Remove, then unlock (when `file` closes): a waiting process that opened the old
        // file sees it gone ([`DirLock::acquire`]'s check) and retries.
        let _ = fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, path: &Path) -> bool {
    path.exists()
}

/// Removes every temporary file of this module in `dir`; returns how many.
fn remove_temporaries(dir: &Path) -> Result<usize> {
    let mut n = 0;
    for entry in fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let name = entry.file_name();
        if is_temporary(&name.to_string_lossy())
            && entry.file_type().is_ok_and(|t| t.is_file())
            && fs::remove_file(entry.path()).is_ok()
        {
            n += 1;
        }
    }
    Ok(n)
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

    #[test]
    fn sync_files_and_dir_syncs_what_exists_and_names_what_does_not() {
        let p = scratch("synced.txt");
        replace_unsynced(&p, b"x").unwrap();
        let dir = p.parent().unwrap();
        sync_files_and_dir(std::slice::from_ref(&p), dir).unwrap();
        sync_files_and_dir(&[], dir).unwrap();
        let missing = dir.join("no-such-file");
        let e = sync_files_and_dir(&[missing], dir).unwrap_err();
        assert!(e.to_string().contains("no-such-file"), "{e}");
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
    fn temporary_names_are_unique_and_recognised() {
        let p = scratch("t.json");
        let a = temp_path(&p).unwrap();
        let b = temp_path(&p).unwrap();
        assert_ne!(a, b);
        let name = a.file_name().unwrap().to_string_lossy().into_owned();
        assert!(is_temporary(&name), "{name}");
        assert!(name.contains(&std::process::id().to_string()), "{name}");
        assert!(!is_temporary("t.json"));
    }

    #[test]
    fn a_folder_lock_excludes_a_second_holder_and_cleans_stale_temporaries() {
        let dir = std::env::temp_dir().join(format!("telemetry-lock-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join(".summary.json.tmp-99999-0"), b"stale").unwrap();
        fs::write(dir.join("summary.json"), b"kept").unwrap();
        let (lock, removed) = DirLock::acquire(&dir).unwrap();
        assert_eq!(removed, 1);
        assert!(dir.join("summary.json").exists());
        // a second lock (another open file description) is refused at once
        match DirLock::acquire(&dir) {
            Err(e @ Error::Io { .. }) => {
                let m = e.to_string();
                assert!(m.contains("another run is writing"), "{m}");
                assert!(m.contains(&std::process::id().to_string()), "{m}");
            }
            other => panic!("expected a lock error, got {other:?}"),
        }
        drop(lock);
        assert!(!dir.join(LOCK_FILE).exists());
        let (again, _) = DirLock::acquire(&dir).unwrap();
        drop(again);
    }

    #[test]
    fn a_missing_directory_is_an_io_error_naming_the_path() {
        let p = scratch("no-such-dir").join("c.txt");
        let e = write_atomic(&p, |_| Ok(())).unwrap_err();
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("no-such-dir"));
    }
}
