//! Reading the files a user names: only regular files, at most
//! [`max_input_bytes`] of them, and each one remembered so that no output of
//! the same process can overwrite it (see [`crate::atomic`]).
//!
//! A device (`/dev/zero`), a FIFO or `/dev/stdin` would be read forever, and
//! an enormous file would be read whole before any parser could refuse it;
//! both are refused here with the reason, before a byte is read. The limit
//! is generous (1 GiB: the largest recordings and models the product reads
//! are tens of MB) and can be raised with the environment variable
//! `MYOFATIGUE_MAX_INPUT_MB` or the command line's `--max-input-mb`.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The default limit on one input file (bytes).
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 1 << 30;

/// The environment variable that sets the limit, in MiB.
pub const MAX_INPUT_ENV: &str = "MYOFATIGUE_MAX_INPUT_MB";

/// 0: not set yet (the environment or the default applies).
static MAX_INPUT_BYTES: AtomicU64 = AtomicU64::new(0);

/// The inputs read so far: their path and an open handle, which identifies
/// the file itself (device and inode on Unix), whatever name reaches it.
static INPUTS: Mutex<Vec<(PathBuf, same_file::Handle)>> = Mutex::new(Vec::new());

/// The limit on one input file (bytes).
pub fn max_input_bytes() -> u64 {
    match MAX_INPUT_BYTES.load(Ordering::Relaxed) {
        0 => std::env::var(MAX_INPUT_ENV)
            .ok()
            .and_then(|v| v.trim().parse::<u64>().ok())
            .filter(|&mb| mb > 0)
            .map_or(DEFAULT_MAX_INPUT_BYTES, |mb| mb.saturating_mul(1 << 20)),
        n => n,
    }
}

/// Sets the limit on one input file (bytes; at least 1).
pub fn set_max_input_bytes(bytes: u64) {
    MAX_INPUT_BYTES.store(bytes.max(1), Ordering::Relaxed);
}

/// What kind of thing a non-regular path is, in words.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a pipe (FIFO)";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Checks that `path` is a regular file within the size limit (following
/// links), without reading it.
pub fn check_input(path: &Path) -> std::io::Result<u64> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "is {}: only regular files are read (a device or pipe could be read for ever)",
                kind_of(&meta)
            ),
        ));
    }
    let limit = max_input_bytes();
    if meta.len() > limit {
        return Err(too_large(meta.len(), limit));
    }
    Ok(meta.len())
}

fn too_large(len: u64, limit: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!(
            "is {:.1} MiB, above the {:.0} MiB limit on one input (raise it with --max-input-mb or {MAX_INPUT_ENV})",
            len as f64 / (1 << 20) as f64,
            limit as f64 / (1 << 20) as f64
        ),
    )
}

/// Reads the whole of `path` (see the module notes) and remembers it as an
/// input.
pub fn read_bytes(path: &Path) -> std::io::Result<Vec<u8>> {
    let len = check_input(path)?;
    let limit = max_input_bytes();
    let file = std::fs::File::open(path)?;
    remember(path, &file);
    let mut bytes = Vec::with_capacity(len as usize);
    // A file that grows while it is read stops at the limit too.
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64, limit));
    }
    Ok(bytes)
}

/// [`read_bytes`] as UTF-8 text.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "is not UTF-8 text (byte {} is not part of a character)",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Remembers an input opened elsewhere (a file read in pieces).
pub fn remember_path(path: &Path) {
    if let Ok(file) = std::fs::File::open(path) {
        remember(path, &file);
    }
}

fn remember(path: &Path, file: &std::fs::File) {
    let Ok(handle) = file.try_clone().and_then(same_file::Handle::from_file) else {
        return;
    };
    if let Ok(mut inputs) = INPUTS.lock() {
        if !inputs.iter().any(|(_, h)| *h == handle) {
            inputs.push((path.to_path_buf(), handle));
        }
    }
}

/// The input that `path` is the same file as, if any (by identity, not by
/// name: a link or another spelling of the path is found too).
pub fn input_at(path: &Path) -> Option<PathBuf> {
    let handle = same_file::Handle::from_path(path).ok()?;
    let inputs = INPUTS.lock().ok()?;
    inputs
        .iter()
        .find(|(_, h)| *h == handle)
        .map(|(p, _)| p.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder and (on Unix) a character device are refused before
    /// reading; a regular file is read and remembered, and found again
    /// under another spelling of its path.
    #[test]
    fn only_regular_files_are_read_and_each_is_remembered() {
        let dir = std::env::temp_dir().join(format!("myofatigue-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_bytes(&dir).unwrap_err().to_string();
        assert!(e.contains("a folder"), "{e}");
        #[cfg(unix)]
        {
            let e = read_bytes(Path::new("/dev/zero")).unwrap_err().to_string();
            assert!(e.contains("character device"), "{e}");
        }
        let file = dir.join("rec.txt");
        std::fs::write(&file, "1 2 3\n").unwrap();
        assert_eq!(read_text(&file).unwrap(), "1 2 3\n");
        let other_spelling = dir.join(".").join("rec.txt");
        assert_eq!(input_at(&other_spelling), Some(file.clone()));
        assert_eq!(input_at(&dir.join("missing.txt")), None);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
