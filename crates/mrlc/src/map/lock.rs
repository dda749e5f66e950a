//! `map.lock`: an advisory lock on a map folder, held for the whole run, so
//! that two runs on one folder cannot interleave their manifests and
//! journals. The lock is `flock(LOCK_EX | LOCK_NB)` on Unix, released by the
//! kernel when the process ends however it ends, so a killed run never
//! leaves a stale lock; the file stays and holds the pid of the last holder,
//! which a refused run names. Elsewhere the folder is not locked.

use anyhow::{Context, Result};
use std::fs::{File, OpenOptions};
use std::io::{Seek, Write};
use std::path::Path;

pub const FILE: &str = "map.lock";

/// The lock on a folder; dropping it (or the process ending) releases it.
pub struct FolderLock {
    _file: File,
}

impl FolderLock {
    /// Takes the lock on `dir` (which must exist), or refuses naming the
    /// folder and the pid that holds it.
    pub fn acquire(dir: &Path) -> Result<FolderLock> {
        let path = dir.join(FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("cannot open the lock file {}", path.display()))?;
        try_lock(&file, dir, &path)?;
        let mut record = || -> std::io::Result<()> {
            file.set_len(0)?;
            file.rewind()?;
            writeln!(file, "{}", std::process::id())
        };
        record().with_context(|| format!("cannot write {}", path.display()))?;
        Ok(FolderLock { _file: file })
    }
}

#[cfg(unix)]
fn try_lock(file: &File, dir: &Path, path: &Path) -> Result<()> {
    use std::os::unix::io::AsRawFd;
    // SAFETY: flock only reads the descriptor, which `file` keeps open.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
        return Ok(());
    }
    let error = std::io::Error::last_os_error();
    match error.raw_os_error() {
        Some(code) if code == libc::EWOULDBLOCK => {
            anyhow::bail!(
                "{} is in use by another mrlc run (pid {}, per {}); \
                 wait for it to finish or give this run another --out folder",
                dir.display(),
                holder(file),
                path.display()
            )
        }
        // A file system without locks (some network mounts): go on
        // unguarded rather than refuse to work there.
        Some(code) if code == libc::ENOLCK || code == libc::EOPNOTSUPP => {
            eprintln!(
                "warning: cannot lock {} ({error}); do not start two runs on it at once",
                dir.display()
            );
            Ok(())
        }
        _ => Err(error).with_context(|| format!("cannot lock {}", path.display())),
    }
}

#[cfg(not(unix))]
fn try_lock(_file: &File, _dir: &Path, _path: &Path) -> Result<()> {
    Ok(())
}

/// The pid written by the lock's holder, as text ("unknown" when it has not
/// written it yet).
#[cfg(unix)]
fn holder(file: &File) -> String {
    use std::io::Read;
    let mut text = String::new();
    let mut reader = file;
    let _ = reader.rewind();
    let _ = reader.take(32).read_to_string(&mut text);
    match text.trim() {
        "" => "unknown".into(),
        pid => pid.to_string(),
    }
}
