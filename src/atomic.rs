//! Writing a file so that a reader sees either the old file or the whole
//! new one, and nothing else is touched. Every output the product writes
//! (sessions, exports, reports, images, converted models) goes through here.
//!
//! - **Only regular files are replaced.** A folder, device, FIFO or socket at
//!   the path is refused (`--out /dev/null` as root would otherwise replace
//!   the device with a file). A symbolic link is followed: the file it points
//!   to is replaced, under the same checks, and the link stays a link.
//! - **Read-only files are respected**: a file without write permission is
//!   refused, not replaced; a replaced file keeps its permissions.
//! - **Inputs are never outputs**: a path that is the same file as one this
//!   process has read ([`crate::input`]), by identity rather than by name, is
//!   refused (`emg analyze rec.txt --csv rec.txt` would replace the recording).
//! - **The temporary file** is created by the `tempfile` crate in the target's
//!   folder, exclusively (`O_EXCL`, so a link planted at its name is never
//!   followed) with an unpredictable name, flushed to disk and renamed over
//!   the target. It is removed on any error, and on SIGINT, SIGTERM or SIGHUP
//!   by [`install_signal_cleanup`]'s handler, which then ends the process.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files being written, removed by the signal handler.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs (once) a handler for SIGINT, SIGTERM and SIGHUP that removes
/// the temporary files being written and ends the process with status 130;
/// the target of an interrupted write keeps its old contents.
pub fn install_signal_cleanup() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Another handler already installed (an embedding program) is left in place.
        let _ = ctrlc::set_handler(|| {
            remove_pending();
            std::process::exit(130);
        });
    });
}

fn remove_pending() {
    if let Ok(pending) = PENDING.lock() {
        for path in pending.iter() {
            let _ = std::fs::remove_file(path);
        }
    }
}

fn register(path: &Path) {
    if let Ok(mut pending) = PENDING.lock() {
        pending.push(path.to_path_buf());
    }
}

fn unregister(path: &Path) {
    if let Ok(mut pending) = PENDING.lock() {
        pending.retain(|p| p != path);
    }
}

fn refused(message: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, message)
}

/// Where a write to `path` lands and the permissions to keep: the path
/// itself, or the file a symbolic link points to; `None` permissions for a
/// new file. Refuses what must not be replaced (see the module notes).
pub fn check_output(path: &Path) -> std::io::Result<(PathBuf, Option<std::fs::Permissions>)> {
    let target = match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => {
            let link = std::fs::read_link(path)?;
            let resolved = match path.parent() {
                Some(dir) if link.is_relative() => dir.join(link),
                _ => link,
            };
            if std::fs::symlink_metadata(&resolved).is_ok_and(|m| m.file_type().is_symlink()) {
                // A chain of links: the last one decides.
                return check_output(&resolved);
            }
            resolved
        }
        _ => path.to_path_buf(),
    };
    match std::fs::metadata(&target) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok((target, None)),
        Err(e) => Err(e),
        Ok(meta) => {
            if !meta.is_file() {
                let what = if meta.is_dir() {
                    "a folder"
                } else {
                    "not a regular file (a device, pipe or socket)"
                };
                return Err(refused(format!(
                    "is {what}: outputs replace only regular files"
                )));
            }
            if meta.permissions().readonly() {
                return Err(refused(
                    "is read-only: it is not replaced (make it writable or choose another name)"
                        .into(),
                ));
            }
            if let Some(input) = crate::input::input_at(&target) {
                return Err(refused(format!(
                    "is the same file as the input {}: an output never replaces an input",
                    input.display()
                )));
            }
            Ok((target, Some(meta.permissions())))
        }
    }
}

/// Checks, before long work starts, that `path` can be written: its folder
/// exists and takes a new file, and [`check_output`] accepts it.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    let (target, _) = check_output(path)?;
    let dir = folder_of(&target);
    let cannot = |why: String| {
        std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!(
                "cannot create a file in the folder {}: {why}",
                dir.display()
            ),
        )
    };
    if !dir.is_dir() {
        return Err(cannot("it does not exist".into()));
    }
    let probe = tempfile::Builder::new()
        .prefix(".myofatigue-probe")
        .tempfile_in(dir)
        .map_err(|e| cannot(std::io::Error::from(e.kind()).to_string()))?;
    drop(probe);
    Ok(())
}

fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Writes `path` through `write` atomically (see the module notes).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let (target, permissions) = check_output(path)?;
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(folder_of(&target))?;
    let tmp_path = tmp.path().to_path_buf();
    register(&tmp_path);
    let result = (|| {
        let mut buf = std::io::BufWriter::new(tmp.as_file());
        write(&mut buf)?;
        buf.flush()?;
        drop(buf);
        let file = tmp.as_file();
        match permissions {
            Some(p) => file.set_permissions(p)?,
            None => set_new_file_permissions(file)?,
        }
        file.sync_all()?;
        tmp.persist(&target).map_err(|e| e.error)?;
        Ok(())
    })();
    // On failure `tmp` (moved into the closure) was dropped there, which
    // removes the temporary file.
    unregister(&tmp_path);
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp_path);
    }
    result
}

/// What writes one file of [`write_group_atomically`].
pub type GroupWrite<'a> = Box<dyn FnOnce(&mut (dyn Write + Send)) -> std::io::Result<()> + 'a>;

/// One file of [`write_group_atomically`]: its path and what writes it.
pub type GroupFile<'a> = (PathBuf, GroupWrite<'a>);

/// Writes several files so that none is replaced unless all were written
/// (an export and its side tables): each goes to its own temporary file
/// beside its target, under the checks of [`check_output`]; only when every
/// one is whole and on disk are they renamed over their targets, in order.
/// On any error before that every temporary is removed and no target is
/// touched. Two paths that are the same file are refused.
pub fn write_group_atomically(files: Vec<GroupFile<'_>>) -> std::io::Result<()> {
    let named = |target: &Path, e: std::io::Error| {
        std::io::Error::new(e.kind(), format!("{}: {e}", target.display()))
    };
    let mut targets: Vec<(PathBuf, Option<std::fs::Permissions>)> = Vec::new();
    for (path, _) in &files {
        let (target, permissions) = check_output(path).map_err(|e| named(path, e))?;
        if targets.iter().any(|(t, _)| *t == target) {
            return Err(refused(format!(
                "{} is named twice in one export",
                target.display()
            )));
        }
        targets.push((target, permissions));
    }
    let mut written: Vec<tempfile::NamedTempFile> = Vec::new();
    let result = (|| {
        for ((target, permissions), (_, write)) in targets.iter().zip(files) {
            let fail = |e: std::io::Error| named(target, e);
            let name = target
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "output".into());
            let tmp = tempfile::Builder::new()
                .prefix(&format!(".{name}."))
                .suffix(".tmp")
                .tempfile_in(folder_of(target))
                .map_err(fail)?;
            register(tmp.path());
            written.push(tmp);
            let tmp = written.last().map(|t| t.as_file());
            let Some(file) = tmp else { continue };
            let mut buf = std::io::BufWriter::new(file);
            write(&mut buf).map_err(fail)?;
            buf.flush().map_err(fail)?;
            drop(buf);
            match permissions {
                Some(p) => file.set_permissions(p.clone()).map_err(fail)?,
                None => set_new_file_permissions(file).map_err(fail)?,
            }
            file.sync_all().map_err(fail)?;
        }
        Ok(())
    })();
    let temporaries: Vec<PathBuf> = written.iter().map(|t| t.path().to_path_buf()).collect();
    // The renames come last, one after another: each is atomic, so every
    // file is whole, old or new. All temporaries sit beside their targets,
    // checked writable, so a rename failing here is rare (a file system
    // error, a removed folder); the error then names the files already
    // replaced, which stay new.
    let result = result.and_then(|()| {
        let mut replaced: Vec<String> = Vec::new();
        for (tmp, (target, _)) in written.drain(..).zip(&targets) {
            tmp.persist(target).map_err(|e| {
                let e = named(target, e.error);
                if replaced.is_empty() {
                    e
                } else {
                    std::io::Error::new(
                        e.kind(),
                        format!("{e} (already replaced: {})", replaced.join(", ")),
                    )
                }
            })?;
            replaced.push(target.display().to_string());
        }
        Ok(())
    });
    // Whatever was not renamed is removed (dropping a NamedTempFile does).
    drop(written);
    for t in &temporaries {
        unregister(t);
        if result.is_err() {
            let _ = std::fs::remove_file(t);
        }
    }
    result
}

/// A new output gets the permissions a plainly created file would
/// (read-write for the owner, readable by others as the umask allows),
/// not the temporary file's owner-only 0600.
fn set_new_file_permissions(file: &std::fs::File) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // SAFETY: umask only swaps the process's file-creation mask; it is
        // read and restored at once.
        let mask = unsafe {
            let old = libc::umask(0o022);
            libc::umask(old);
            old
        };
        file.set_permissions(std::fs::Permissions::from_mode(0o666 & !(mask as u32)))?;
    }
    #[cfg(not(unix))]
    let _ = file;
    Ok(())
}

/// The temporary files in `dir` that writes left behind (`.NAME.XXXXXX.tmp`):
/// after a SIGKILL, which no handler can catch, or a power cut. Their
/// targets are whole; these can be deleted.
pub fn leftover_temporaries(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with('.') && name.ends_with(".tmp") {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomically(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("myofatigue-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn leftovers(dir: &Path) -> Vec<PathBuf> {
        leftover_temporaries(dir).unwrap()
    }

    /// A failing writer leaves the old file as it was and no temporary
    /// file behind; a successful one replaces the file whole.
    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_nothing_behind() {
        let dir = scratch("fail");
        let path = dir.join("out.txt");
        std::fs::write(&path, "old").unwrap();
        let e = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "disk full");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
        write_bytes_atomically(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert!(leftovers(&dir).is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A folder and a read-only file are refused and left as they were; a
    /// symbolic link's target is replaced and the link stays a link; a file
    /// read as an input is refused under another spelling of its path; a
    /// replaced file keeps its permissions (Unix).
    #[test]
    fn only_writable_regular_files_that_are_not_inputs_are_replaced() {
        let dir = scratch("policy");
        let e = write_bytes_atomically(&dir, b"x").unwrap_err().to_string();
        assert!(e.contains("a folder"), "{e}");

        let locked = dir.join("locked.txt");
        std::fs::write(&locked, "keep").unwrap();
        let mut p = std::fs::metadata(&locked).unwrap().permissions();
        p.set_readonly(true);
        std::fs::set_permissions(&locked, p).unwrap();
        let e = write_bytes_atomically(&locked, b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("read-only"), "{e}");
        assert_eq!(std::fs::read_to_string(&locked).unwrap(), "keep");

        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let target = dir.join("target.txt");
            std::fs::write(&target, "old").unwrap();
            std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
            let link = dir.join("link.txt");
            std::os::unix::fs::symlink("target.txt", &link).unwrap();
            write_bytes_atomically(&link, b"new").unwrap();
            assert!(std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink());
            assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
            let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o640);
            let e = write_bytes_atomically(Path::new("/dev/null"), b"x")
                .unwrap_err()
                .to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }

        let input = dir.join("rec.txt");
        std::fs::write(&input, "1 2 3").unwrap();
        crate::input::read_text(&input).unwrap();
        let e = write_bytes_atomically(&dir.join(".").join("rec.txt"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("same file as the input"), "{e}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "1 2 3");
        assert!(leftovers(&dir).is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
