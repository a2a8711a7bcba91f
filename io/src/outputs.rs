//! The outputs of one run: declared before the work starts, checked, locked,
//! and written together at the end, so that a run either leaves every output
//! it promised or none of them.
//!
//! * [`Outputs::file`] refuses a path that another output or an input of the
//!   same run already names (the same file by any spelling), a folder, or a
//!   place that cannot be written, before any work is done.
//! * Each output (and a checkpoint, [`Lock::acquire`]) is locked for the run:
//!   a lock file `.NAME.lock` beside it holds the owner's process id, and a
//!   second run is refused with the file and the other process named. A lock
//!   left by a process that no longer exists (a killed run) is taken over.
//! * [`Outputs::commit`] writes every output to a temporary file beside its
//!   target first, and only when all are written renames them into place;
//!   [`committing`] says that it is under way (a front end's interrupt
//!   handler waits for it), and [`remove_held_locks`] removes the locks of a
//!   process that is stopping at once.
//! * Only regular files are written ([`target_of`]): a symbolic link is
//!   written through, a device, FIFO, socket or folder refused by kind.
//!
//! The messages name each output by its flag (`--out`, `--summary`, or a
//! keyword: the caller's word for it) and path.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, anyhow, bail};

/// Set while [`Outputs::commit`] writes and renames: a signal then waits
/// for the commit, so that no temporary file is left behind.
static COMMITTING: AtomicBool = AtomicBool::new(false);

/// Whether [`Outputs::commit`] is writing and renaming now (an interrupt
/// handler then lets it finish, so that no temporary file is left behind).
pub fn committing() -> bool {
    COMMITTING.load(Ordering::SeqCst)
}

/// The identity of a path for same-file checks: the canonical path where it
/// exists, else the canonical parent joined with the name, else the path
/// made absolute.
fn identity(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let parent = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    match (parent.canonicalize(), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf()),
    }
}

/// The folder an output goes into ("." for a bare file name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Checks that `path` can be written: not a folder, not a read-only file,
/// and its folder (or the nearest existing folder above it, which the
/// commit will create folders in) accepts a new file.
pub fn check_writable(flag: &str, path: &Path) -> Result<()> {
    if path.file_name().is_none() {
        bail!("{flag} {}: not a file path", path.display());
    }
    // Only regular files are written: a link is followed to its target,
    // a device, FIFO, socket or folder refused (opening a FIFO to probe it
    // would block).
    let path = &target_of(flag, path)?;
    if path.exists() {
        std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .with_context(|| format!("{flag} {}: cannot be written", path.display()))?;
    }
    let mut dir = folder_of(path);
    while !dir.exists() {
        dir = match dir.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
    }
    if !dir.is_dir() {
        bail!(
            "{flag} {}: {} is a file, not a folder",
            path.display(),
            dir.display()
        );
    }
    let probe = dir.join(format!(".corrugation-probe.{}.tmp", std::process::id()));
    std::fs::File::create(&probe).with_context(|| {
        format!(
            "{flag} {}: cannot write in {}",
            path.display(),
            dir.display()
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The file an output `path` of `flag` writes
/// ([`crate::files::output_target`]: a symbolic link followed to its
/// target; a device, FIFO, socket or folder refused, naming the path and
/// its kind).
pub fn target_of(flag: &str, path: &Path) -> Result<PathBuf> {
    crate::files::output_target(path).map_err(|e| anyhow!("{flag} {}: {e}", path.display()))
}

/// An exclusive lock on a file for the length of a run: `.NAME.lock` beside
/// it, holding the process id. Released (removed) when dropped.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
}

impl Lock {
    /// The lock file of `target`: `.NAME.lock` beside it; for a target in a
    /// folder that does not exist yet (the commit creates it), in the
    /// nearest folder that exists, named after the rest of the path
    /// (`.new%sub%NAME.lock`), so that two runs into one new folder meet.
    pub fn path_of(target: &Path) -> PathBuf {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let folder = folder_of(target);
        if folder.is_dir() {
            return folder.join(format!(".{name}.lock"));
        }
        let existing = folder
            .ancestors()
            .map(|a| {
                if a.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    a
                }
            })
            .find(|a| a.is_dir())
            .unwrap_or(Path::new("."));
        let rest = folder.strip_prefix(existing).unwrap_or(&folder);
        let mut parts: Vec<String> = rest
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        parts.push(name);
        existing.join(format!(".{}.lock", parts.join("%")))
    }

    /// Takes the lock on `target`, or refuses with the process that holds it.
    pub fn acquire(target: &Path) -> Result<Lock> {
        let path = Self::path_of(target);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    writeln!(f, "{}", std::process::id())
                        .with_context(|| format!("{}: cannot write lock file", path.display()))?;
                    held().push(path.clone());
                    return Ok(Lock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    // A lock is a small regular file: anything else there
                    // (a FIFO would block the read) is refused.
                    if let Ok(m) = std::fs::symlink_metadata(&path)
                        && !m.file_type().is_file()
                    {
                        bail!(
                            "{}: its lock file {} is {}, not a lock this program wrote; remove it",
                            target.display(),
                            path.display(),
                            if m.file_type().is_symlink() {
                                "a symbolic link"
                            } else {
                                crate::files::irregular_kind(&m).unwrap_or("a special file")
                            }
                        );
                    }
                    let holder = crate::files::read_input(&path)
                        .map(|b| String::from_utf8_lossy(&b).into_owned())
                        .unwrap_or_default();
                    let pid = holder.trim().parse::<u32>().ok();
                    if let Some(pid) = pid.filter(|&p| process_alive(p)) {
                        bail!(
                            "{}: in use by another run (process {pid}, lock file {}); wait for it to finish, or delete the lock file if that process is not a corrugation run",
                            target.display(),
                            path.display()
                        );
                    }
                    // A stale lock of a process that is gone: take it over.
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => {
                    return Err(anyhow!(e))
                        .with_context(|| format!("{}: cannot create lock file", path.display()));
                }
            }
        }
        bail!(
            "{}: cannot take the lock {}",
            target.display(),
            path.display()
        )
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        held().retain(|p| p != &self.path);
    }
}

/// The lock files this process holds, removed by a run stopped at once.
static HELD: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn held() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    HELD.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Removes every lock file this process holds ([`Lock`]): for a process
/// that ends at once (outputs are only written at the commit, which a
/// signal waits for, so there is nothing else to clean).
pub fn remove_held_locks() {
    for p in held().iter() {
        let _ = std::fs::remove_file(p);
    }
}

/// Whether a process with this id exists (Linux: /proc; elsewhere every
/// lock is taken as held).
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    if Path::new("/proc/self").exists() {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

/// One declared output of a run (see [`Outputs::file`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot(usize);

#[derive(Debug)]
struct Pending {
    flag: String,
    path: PathBuf,
    identity: PathBuf,
    bytes: Option<Vec<u8>>,
}

/// The outputs of one run, with its inputs for the same-file checks.
#[derive(Debug, Default)]
pub struct Outputs {
    inputs: Vec<(String, PathBuf, PathBuf)>,
    files: Vec<Pending>,
    locks: Vec<Lock>,
}

impl Outputs {
    /// No outputs yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Names an input of the run (flag and path), which no output may
    /// overwrite.
    pub fn input(&mut self, flag: &str, path: &Path) {
        self.inputs
            .push((flag.to_string(), path.to_path_buf(), identity(path)));
    }

    /// Names each input given (flag and path; `None`: not given), as
    /// [`Outputs::input`] does one.
    pub fn inputs<'p>(&mut self, given: impl IntoIterator<Item = (&'p str, Option<&'p Path>)>) {
        for (flag, path) in given {
            if let Some(path) = path {
                self.input(flag, path);
            }
        }
    }

    /// Declares an output: refuses a path already named by another output
    /// or an input, a folder or an unwritable place, and locks it.
    pub fn file(&mut self, flag: &str, path: &Path) -> Result<Slot> {
        // A symbolic link is written through: the link stays, its target is
        // replaced (and locked, and checked against the inputs).
        let target = target_of(flag, path)?;
        let id = identity(&target);
        if let Some(other) = self.files.iter().find(|p| p.identity == id) {
            bail!(
                "{flag} {} and {} {}: the same file; give each output its own path",
                path.display(),
                other.flag,
                other.path.display()
            );
        }
        if let Some((iflag, ipath, _)) = self.inputs.iter().find(|(_, _, i)| *i == id) {
            bail!(
                "{flag} {}: is the input {iflag} {}; an output may not overwrite an input",
                path.display(),
                ipath.display()
            );
        }
        check_writable(flag, &target)?;
        self.locks.push(Lock::acquire(&target)?);
        self.files.push(Pending {
            flag: flag.to_string(),
            path: target,
            identity: id,
            bytes: None,
        });
        Ok(Slot(self.files.len() - 1))
    }

    /// Declares an output that a run may or may not have (a flag not given).
    pub fn optional(&mut self, flag: &str, path: Option<&Path>) -> Result<Option<Slot>> {
        path.map(|p| self.file(flag, p)).transpose()
    }

    /// Sets the content of a declared output (written at [`Outputs::commit`]).
    pub fn set(&mut self, slot: Slot, bytes: impl Into<Vec<u8>>) {
        self.files[slot.0].bytes = Some(bytes.into());
    }

    /// Hands the text of a run to its declared output `slot` and writes it
    /// with every other output set ([`Outputs::commit`]); without a slot,
    /// writes the other outputs first (a closed pipe then loses no file)
    /// and prints the text on stdout ([`crate::text::emit`]).
    pub fn deliver(mut self, slot: Option<Slot>, text: String) -> Result<()> {
        match slot {
            Some(s) => {
                self.set(s, text);
                self.commit()
            }
            None => {
                self.commit()?;
                crate::text::emit(&text, None)
            }
        }
    }

    /// Writes every output whose content was set: all to temporary files
    /// first (a failure there removes them and leaves no output), then all
    /// renamed into place.
    pub fn commit(self) -> Result<()> {
        COMMITTING.store(true, Ordering::SeqCst);
        let result = self.write_all();
        COMMITTING.store(false, Ordering::SeqCst);
        result
    }

    fn write_all(self) -> Result<()> {
        let mut written: Vec<(PathBuf, &Pending)> = Vec::new();
        let mut failure = None;
        for p in self.files.iter().filter(|p| p.bytes.is_some()) {
            match write_temporary(p) {
                Ok(tmp) => written.push((tmp, p)),
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = failure {
            for (tmp, _) in &written {
                let _ = std::fs::remove_file(tmp);
            }
            return Err(e);
        }
        for (tmp, p) in &written {
            std::fs::rename(tmp, &p.path)
                .with_context(|| format!("{} {}: cannot write file", p.flag, p.path.display()))?;
        }
        drop(self.locks);
        Ok(())
    }
}

/// Writes one output to `.NAME.PID.tmp` beside it, synced.
fn write_temporary(p: &Pending) -> Result<PathBuf> {
    crate::files::write_temporary(&p.path, p.bytes.as_deref().unwrap_or_default())
        .with_context(|| format!("{} {}: cannot write file", p.flag, p.path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_outputs_on_one_file_are_refused_before_anything_is_written() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("o.csv");
        let mut o = Outputs::new();
        o.file("--out", &p).unwrap();
        let same = d.path().join(".").join("o.csv");
        let e = o.file("--spectrum", &same).unwrap_err().to_string();
        assert!(e.contains("the same file"), "{e}");
        let mut o = Outputs::new();
        let input = d.path().join("in.csv");
        std::fs::write(&input, "x").unwrap();
        o.input("--profile-csv", &input);
        let e = o.file("--out", &input).unwrap_err().to_string();
        assert!(e.contains("may not overwrite an input"), "{e}");
        assert!(!p.exists());
        // Inputs named together: those given are inputs, a missing one none.
        let mut o = Outputs::new();
        let other = d.path().join("other.csv");
        o.inputs([("--model", Some(input.as_path())), ("--train", None)]);
        assert!(o.file("--out", &other).is_ok());
        let e = o.file("--plot", &input).unwrap_err().to_string();
        assert!(
            e.contains("--model") && e.contains("may not overwrite an input"),
            "{e}"
        );
    }

    #[test]
    fn outputs_are_written_together_at_the_commit() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.txt"), d.path().join("sub/b.txt"));
        let mut o = Outputs::new();
        let sa = o.file("--out", &a).unwrap();
        let sb = o.file("--summary", &b).unwrap();
        assert!(Lock::path_of(&a).exists());
        o.set(sa, "A");
        o.set(sb, "B");
        assert!(!a.exists() && !b.exists());
        o.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "A");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "B");
        assert!(!Lock::path_of(&a).exists(), "the lock is released");
    }

    #[test]
    fn a_delivered_text_is_written_with_the_other_outputs() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.json"), d.path().join("b.png"));
        let mut o = Outputs::new();
        let sa = o.file("--out", &a).unwrap();
        let sb = o.file("--plot", &b).unwrap();
        o.set(sb, "B");
        o.deliver(Some(sa), "A".into()).unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "A");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "B");
        // Without a slot the other outputs are written (the text, empty
        // here, goes to stdout) and their locks released.
        let c = d.path().join("c.png");
        let mut o = Outputs::new();
        let sc = o.file("--plot", &c).unwrap();
        o.set(sc, "C");
        o.deliver(None, String::new()).unwrap();
        assert_eq!(std::fs::read_to_string(&c).unwrap(), "C");
        assert!(!Lock::path_of(&c).exists());
    }

    #[test]
    fn a_held_lock_is_refused_and_a_stale_one_taken_over() {
        let d = tempfile::tempdir().unwrap();
        let c = d.path().join("c.ckpt");
        // Process 1 (init) is alive and is not this process.
        std::fs::write(Lock::path_of(&c), "1\n").unwrap();
        let e = Lock::acquire(&c).unwrap_err().to_string();
        assert!(e.contains("process 1"), "{e}");
        // A process id that does not exist: the lock is stale.
        std::fs::write(Lock::path_of(&c), "4000000000\n").unwrap();
        let lock = Lock::acquire(&c).unwrap();
        let pid: u32 = std::fs::read_to_string(Lock::path_of(&c))
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert_eq!(pid, std::process::id());
        drop(lock);
        assert!(!Lock::path_of(&c).exists());
    }

    #[test]
    fn unwritable_places_are_refused() {
        let d = tempfile::tempdir().unwrap();
        let e = check_writable("--out", d.path()).unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
        let f = d.path().join("file");
        std::fs::write(&f, "x").unwrap();
        let e = check_writable("--out", &f.join("o.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("is a file, not a folder"), "{e}");
        if Path::new("/proc/self").exists() {
            assert!(check_writable("--out", Path::new("/proc/x/o.csv")).is_err());
        }
    }
}
