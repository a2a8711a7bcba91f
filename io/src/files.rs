//! Atomic file writes, the one implementation used by the checkpoint
//! ([`crate::checkpoint::CheckpointFile::save`]) and by every output of the
//! command line: the bytes go to a temporary file `.NAME.PID.tmp` beside the
//! target, synced, then renamed over it; a killed run leaves the old file or
//! the new one, never half of one.
//!
//! Also the rules of the files a run touches (docs/formats.md, "Inputs and
//! outputs"): every input is read by [`read_input`], which refuses what is
//! not a regular file (a folder, a device such as `/dev/zero`, a FIFO, a
//! socket) by name before opening it and stops at [`MAX_INPUT_BYTES`]; every
//! output goes through [`output_target`], which follows a symbolic link to
//! the file it names (so that the link stays and its target is replaced) and
//! refuses what is not a regular file.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The largest input file read, bytes (256 MiB): far above any model,
/// profile, speed log or measured receptance (a 1e6-row CSV is ~60 MB), and
/// far below the memory of a machine, so that a wrong path (`/dev/zero`, a
/// disk image) is refused instead of filling the memory.
pub const MAX_INPUT_BYTES: u64 = 256 * 1024 * 1024;

/// Symbolic links followed from one output path before it is refused as a
/// loop (Linux's own limit).
const MAX_LINKS: usize = 40;

/// The kind of a file that is not a regular file, for messages: "a folder",
/// "a character device", "a block device", "a FIFO (named pipe)", "a
/// socket"; `None` for a regular file.
pub fn irregular_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return Some("a character device");
        } else if t.is_block_device() {
            return Some("a block device");
        } else if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        } else if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("a special file")
}

fn invalid(message: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, message)
}

/// Reads an input file whole: refused, before it is opened, where it is not
/// a regular file (symbolic links followed), and where it holds more than
/// [`MAX_INPUT_BYTES`] (checked on its size and again while reading, for
/// files whose size is not known ahead, such as those of `/proc`).
///
/// # Example
///
/// ```
/// use corrugation_io::files::read_input;
/// let dir = tempfile::tempdir().unwrap();
/// let e = read_input(dir.path()).unwrap_err().to_string();
/// assert!(e.contains("is a folder"), "{e}");
/// let e = read_input(std::path::Path::new("/dev/zero")).unwrap_err().to_string();
/// assert!(e.contains("a character device"), "{e}");
/// ```
pub fn read_input(path: &Path) -> std::io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if let Some(kind) = irregular_kind(&meta) {
        return Err(invalid(format!(
            "is {kind}, not a regular file; inputs are read from regular files only"
        )));
    }
    let too_large = || {
        invalid(format!(
            "larger than the {} MiB an input file may hold",
            MAX_INPUT_BYTES / (1024 * 1024)
        ))
    };
    if meta.len() > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    std::fs::File::open(path)?
        .take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    Ok(bytes)
}

/// The file an output named `path` writes: `path` itself where nothing or a
/// regular file is there; where it is a symbolic link, the file at the end
/// of the link (a relative link read from the link's folder), so that the
/// link is kept and its target replaced. Refused where that file exists and
/// is not a regular file (a folder, a device such as `/dev/null` or
/// `/dev/full`, a FIFO, a socket), with its kind, and for a link loop.
///
/// # Example
///
/// ```
/// use corrugation_io::files::output_target;
/// let e = output_target(std::path::Path::new("/dev/null")).unwrap_err().to_string();
/// assert!(e.contains("a character device"), "{e}");
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("new.csv");
/// assert_eq!(output_target(&p).unwrap(), p);
/// ```
pub fn output_target(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        let meta = match std::fs::symlink_metadata(&p) {
            // Nothing there (or a file where a folder of the path should
            // be, which the writer reports in its own words).
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                ) =>
            {
                return Ok(p);
            }
            other => other?,
        };
        if meta.file_type().is_symlink() {
            let to = std::fs::read_link(&p)?;
            p = if to.is_absolute() {
                to
            } else {
                folder(&p).join(to)
            };
            continue;
        }
        return match irregular_kind(&meta) {
            None => Ok(p),
            Some(kind) if p == path => Err(invalid(format!(
                "is {kind}, not a regular file; outputs are written to regular files only"
            ))),
            Some(kind) => Err(invalid(format!(
                "is a link to {}, which is {kind}, not a regular file; outputs are written to \
                 regular files only",
                p.display()
            ))),
        };
    }
    Err(invalid(format!(
        "more than {MAX_LINKS} symbolic links in a row (a loop?)"
    )))
}

/// The folder of `path` ("." for a bare name).
fn folder(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `bytes` to the synced temporary file beside `path` (its folder
/// created if needed) and returns that file's path; removed on failure.
pub fn write_temporary(path: &Path, bytes: &[u8]) -> std::io::Result<PathBuf> {
    let dir = folder(path);
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    match result {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Writes `bytes` to `path` atomically ([`write_temporary`], then rename):
/// to the file [`output_target`] names (a symbolic link is kept and its
/// target replaced; a device, FIFO or folder is refused).
///
/// # Example
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("out.txt");
/// corrugation_io::files::write_atomic(&p, b"one").unwrap();
/// corrugation_io::files::write_atomic(&p, b"two").unwrap();
/// assert_eq!(std::fs::read(&p).unwrap(), b"two");
/// assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let target = output_target(path)?;
    let tmp = write_temporary(&target, bytes)?;
    std::fs::rename(&tmp, &target).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn links_are_followed_to_a_regular_file_and_loops_refused() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("sub").join("t.csv");
        std::fs::create_dir(d.path().join("sub")).unwrap();
        let a = d.path().join("a");
        let b = d.path().join("b");
        std::os::unix::fs::symlink("sub/t.csv", &a).unwrap();
        std::os::unix::fs::symlink(&a, &b).unwrap();
        // Dangling: the target is where the output goes.
        assert_eq!(output_target(&b).unwrap(), d.path().join("sub/t.csv"));
        write_atomic(&b, b"x").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"x");
        assert!(
            std::fs::symlink_metadata(&b)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(read_input(&b).unwrap(), b"x");
        // A loop.
        let (p, q) = (d.path().join("p"), d.path().join("q"));
        std::os::unix::fs::symlink(&q, &p).unwrap();
        std::os::unix::fs::symlink(&p, &q).unwrap();
        let e = output_target(&p).unwrap_err().to_string();
        assert!(e.contains("symbolic links in a row"), "{e}");
        // A link to a folder.
        let f = d.path().join("f");
        std::os::unix::fs::symlink(d.path().join("sub"), &f).unwrap();
        let e = output_target(&f).unwrap_err().to_string();
        assert!(e.contains("is a link to") && e.contains("a folder"), "{e}");
    }

    #[test]
    fn inputs_of_unknown_size_are_read_and_the_cap_is_in_the_message() {
        // /proc files are regular with a size of 0: read to their end.
        if Path::new("/proc/self/status").exists() {
            let b = read_input(Path::new("/proc/self/status")).unwrap();
            assert!(String::from_utf8_lossy(&b).contains("Name:"));
        }
        let d = tempfile::tempdir().unwrap();
        let big = d.path().join("big");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(MAX_INPUT_BYTES + 1)
            .unwrap();
        let e = read_input(&big).unwrap_err().to_string();
        assert!(e.contains("256 MiB"), "{e}");
    }
}
