//! Atomic, durable file writes, for every module that writes a file: a unique temporary file
//! beside the target, fsynced, renamed over it, then the directory fsynced, so a kill or a
//! power loss leaves the old file or the new one under the final name, never a part.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A temporary name beside `path`, unique per writer: the process id and a per-process
/// counter, so that two writers of the same file (threads or processes) never share one.
fn temp_path(path: &Path) -> PathBuf {
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Make a rename in `path`'s directory durable (on Unix, fsync of the directory; elsewhere
/// the rename is as durable as the platform makes it).
fn sync_parent(path: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::File::open(dir)?.sync_all()?;
    }
    #[cfg(not(unix))]
    let _ = path;
    Ok(())
}

/// Write `bytes` to `path` atomically and durably: a unique temporary file, fsynced, renamed
/// into place, then the directory fsynced (a kill or power loss leaves the old file or the
/// new one, never a part).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_path(path);
    let res = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        sync_parent(path)
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// Let `write` produce the file at a temporary path, then make it durable and rename it into
/// place; `io` turns a failure of those steps into the writer's error type.
pub fn write_atomic_with<E>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
    io: impl Fn(std::io::Error) -> E,
) -> Result<(), E> {
    let tmp = temp_path(path);
    let res = write(&tmp).and_then(|_| {
        std::fs::File::open(&tmp).and_then(|f| f.sync_all()).map_err(&io)?;
        std::fs::rename(&tmp, path).map_err(&io)?;
        sync_parent(path).map_err(&io)
    });
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}
