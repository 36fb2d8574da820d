//! Writing a file so that a reader sees either the old file or the whole
//! new one: the contents go to a temporary file in the same folder, are
//! flushed to disk, and the temporary file is renamed over the target. On
//! any failure the temporary file is removed and the target is untouched.
//! Every output the product writes (sessions, exports, reports, images,
//! converted models) goes through here.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary file beside `path` that [`write_atomically`] writes first.
fn temporary_beside(path: &Path) -> PathBuf {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    dir.join(format!(".{name}.tmp{}", std::process::id()))
}

/// Writes `path` through `write` atomically (see the module notes).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = temporary_beside(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut buf = std::io::BufWriter::new(file);
        write(&mut buf)?;
        buf.flush()?;
        buf.get_ref().sync_all()?;
        drop(buf);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomically(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failing writer leaves the old file as it was and no temporary
    /// file behind; a successful one replaces the file whole.
    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("myofatigue-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.txt");
        std::fs::write(&path, "old").unwrap();
        let e = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "disk full");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert!(!temporary_beside(&path).exists());
        write_bytes_atomically(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert!(!temporary_beside(&path).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
