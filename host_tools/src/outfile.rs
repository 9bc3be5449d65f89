//! Writing output files safely, and guarding output folders.
//!
//! * [`write_file`] / [`write_with`]: the one way host-tools writes an output file. The
//!   bytes go to a uniquely named temporary file created exclusively in the destination
//!   folder (`O_EXCL`: a planted file or symbolic link is never opened or followed), are
//!   fsynced, and the temporary file is renamed over the target (a rename replaces a
//!   link at the target, it does not write through it). A reader never sees half a file.
//! * [`OutLock`]: the lock of a sweep output folder (`DIR/.hopdem.lock`, holding the pid
//!   of its holder). A second writer is refused with the holder's pid; the lock of a
//!   process that died (`kill -9`) is taken over, since the kernel lock died with it.
//! * [`check_out_not_input`], [`check_out_sweep`]: `--out` must not be (or contain) an
//!   input, nor hold another sweep's results, unless `--force`.

use anyhow::{Context, bail};
use std::io::Write;
use std::path::{Path, PathBuf};

/// File name of a folder's lock.
pub const LOCK_FILE: &str = ".hopdem.lock";

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `bytes` to `path` through an exclusive temporary file in the same folder,
/// fsynced and renamed over `path`.
pub fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_with(path, |tmp| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .truncate(true)
            .open(tmp)?;
        f.write_all(bytes)?;
        Ok(())
    })
}

/// Like [`write_file`] for writers that want a path (plotters): `fill` gets the path of
/// a fresh, exclusively created temporary file with `path`'s extension and writes into
/// it; then it is fsynced and renamed over `path`. On error the temporary file is removed.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let dir = parent_of(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let suffix = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let mut builder = tempfile::Builder::new();
    let prefix = format!(".{name}.");
    builder.prefix(&prefix).suffix(&suffix);
    // An output file gets the usual mode (0666 less the umask), not a temporary file's
    // 0600: tables are shared.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let tmp = builder
        .tempfile_in(dir)
        .with_context(|| format!("cannot write {}", path.display()))?;
    fill(tmp.path()).with_context(|| format!("cannot write {}", path.display()))?;
    tmp.as_file()
        .sync_all()
        .with_context(|| format!("cannot write {}", path.display()))?;
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("cannot write {}", path.display()))?;
    // Make the rename itself durable (best effort: not every file system allows it).
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// The lock of an output folder, held until dropped.
#[derive(Debug)]
pub struct OutLock {
    path: PathBuf,
    file: std::fs::File,
}

#[cfg(unix)]
fn try_flock(file: &std::fs::File) -> std::io::Result<bool> {
    use std::os::fd::AsRawFd;
    // SAFETY: the descriptor is open for the lifetime of `file`.
    let rc = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if rc == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    if e.kind() == std::io::ErrorKind::WouldBlock {
        Ok(false)
    } else {
        Err(e)
    }
}

#[cfg(unix)]
fn same_file(file: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

impl OutLock {
    /// Takes the lock of `dir` (created if missing). Refused, naming the holder's pid,
    /// while another process holds it. A lock file left by a process that is gone is
    /// taken over (with a note on stderr).
    #[cfg(unix)]
    pub fn acquire(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
        let path = dir.join(LOCK_FILE);
        for _ in 0..8 {
            let mut opts = std::fs::OpenOptions::new();
            opts.read(true).write(true).create(true).truncate(false);
            std::os::unix::fs::OpenOptionsExt::custom_flags(&mut opts, libc::O_NOFOLLOW);
            let mut file = opts
                .open(&path)
                .with_context(|| format!("cannot open the lock {}", path.display()))?;
            let before = std::fs::read_to_string(&path).unwrap_or_default();
            let holder = before.trim();
            if !try_flock(&file).with_context(|| format!("cannot lock {}", path.display()))? {
                let who = if holder.is_empty() {
                    "another process".to_string()
                } else {
                    format!("process {holder}")
                };
                bail!(
                    "output folder {} is in use by {who} (lock {}): wait for it to finish, or use another --out folder",
                    dir.display(),
                    path.display()
                );
            }
            // The holder may have removed the file between our open and our lock.
            if !same_file(&file, &path) {
                continue;
            }
            if !holder.is_empty() && holder != std::process::id().to_string() {
                eprintln!(
                    "note: taking over the lock {} of process {holder}, which is no longer running",
                    path.display()
                );
            }
            file.set_len(0)
                .and_then(|()| writeln!(file, "{}", std::process::id()))
                .and_then(|()| file.sync_all())
                .with_context(|| format!("cannot write the lock {}", path.display()))?;
            return Ok(OutLock { path, file });
        }
        bail!("cannot take the lock {}: it keeps changing", path.display())
    }

    /// Without flock there is no lock; the folder checks still apply.
    #[cfg(not(unix))]
    pub fn acquire(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
        let path = dir.join(LOCK_FILE);
        let file = std::fs::File::create(&path)?;
        Ok(OutLock { path, file })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for OutLock {
    fn drop(&mut self) {
        // Removed while still locked, so a waiting opener sees a different file and retries.
        let _ = std::fs::remove_file(&self.path);
        let _ = &self.file;
    }
}

/// `path` made absolute with links resolved, also when it does not exist yet (its
/// nearest existing ancestor is resolved and the rest appended).
pub fn resolved(path: &Path) -> PathBuf {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf())
    };
    let mut rest = Vec::new();
    let mut cur = abs.as_path();
    loop {
        if let Ok(c) = cur.canonicalize() {
            let mut out = c;
            for part in rest.iter().rev() {
                out.push(part);
            }
            return out;
        }
        match (cur.parent(), cur.file_name()) {
            (Some(p), Some(n)) => {
                rest.push(n.to_os_string());
                cur = p;
            }
            _ => return abs,
        }
    }
}

/// Refuses an `--out` folder that is, or contains, one of `inputs` (files or folders),
/// unless `force`.
pub fn check_out_not_input(out: &Path, inputs: &[PathBuf], force: bool) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    let o = resolved(out);
    for input in inputs {
        let i = resolved(input);
        if i == o || i.starts_with(&o) {
            bail!(
                "--out {} is or contains the input {}: writing there would overwrite it; choose another folder, or pass --force",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// The `params_hash` of the results already in `dir` (its `provenance.json`), if any.
fn finished_hash(dir: &Path) -> anyhow::Result<Option<String>> {
    let path = dir.join(crate::output::PROVENANCE_JSON);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let json: serde_json::Value = serde_json::from_str(&text).unwrap_or(serde_json::Value::Null);
    Ok(Some(
        json.get("params_hash")
            .and_then(serde_json::Value::as_str)
            .unwrap_or("an unreadable provenance.json")
            .to_string(),
    ))
}

/// Refuses an `--out` folder holding another sweep's results (a `provenance.json` or a
/// `journal.jsonl` of another parameter hash), unless `force`; with `force` another
/// sweep's journal is moved aside (`journal.jsonl.replaced`) so it does not stay beside
/// the new table.
/// `journal`: whether to look at the journal too (`build-table` leaves that to the
/// journal's own check).
pub fn check_out_sweep(
    dir: &Path,
    params_hash: &str,
    force: bool,
    journal: bool,
) -> anyhow::Result<()> {
    let journal_hash = if journal {
        let path = dir.join(crate::sweep::journal::JOURNAL_FILE);
        match crate::sweep::journal::read_header_hash(&path) {
            Ok(h) => h,
            Err(e) => Some(format!("an unreadable journal ({e})")),
        }
    } else {
        None
    };
    let journal = dir.join(crate::sweep::journal::JOURNAL_FILE);
    let found = [
        (finished_hash(dir)?, "a table"),
        (journal_hash.clone(), "a journal"),
    ];
    for (hash, what) in found {
        if let Some(h) = hash
            && h != params_hash
        {
            if !force {
                bail!(
                    "--out {} holds {what} of another sweep ({h}; this one is {params_hash}): choose another folder, or pass --force to replace it",
                    dir.display()
                );
            }
            eprintln!(
                "warning: --force: replacing {what} of another sweep ({h}) in {}",
                dir.display()
            );
        }
    }
    if force
        && let Some(h) = journal_hash
        && h != params_hash
    {
        let aside = dir.join(format!("{}.replaced", crate::sweep::journal::JOURNAL_FILE));
        std::fs::rename(&journal, &aside)
            .with_context(|| format!("cannot move {} aside", journal.display()))?;
        eprintln!(
            "warning: moved the other sweep's journal to {}",
            aside.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_file_does_not_follow_a_planted_link() {
        let d = tempfile::tempdir().unwrap();
        let victim = d.path().join("victim.txt");
        std::fs::write(&victim, b"precious").unwrap();
        // The names the old writer used, and the target itself, as links to the victim.
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&victim, d.path().join("table.tmp")).unwrap();
            std::os::unix::fs::symlink(&victim, d.path().join("table.bin")).unwrap();
        }
        write_file(&d.path().join("table.bin"), b"new").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert_eq!(std::fs::read(d.path().join("table.bin")).unwrap(), b"new");
        assert!(
            !std::fs::symlink_metadata(d.path().join("table.bin"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }

    #[cfg(unix)]
    #[test]
    fn written_files_get_the_usual_mode() {
        use std::os::unix::fs::PermissionsExt;
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.csv");
        write_file(&p, b"x").unwrap();
        let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        // The process's umask, read without changing it (Linux).
        let Some(mask) = std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find_map(|l| l.strip_prefix("Umask:").map(|m| m.trim().to_string()))
            })
            .and_then(|m| u32::from_str_radix(&m, 8).ok())
        else {
            return;
        };
        assert_eq!(mode, 0o666 & !mask, "{mode:o}");
    }

    #[test]
    fn out_lock_refuses_a_second_holder_and_is_released() {
        let d = tempfile::tempdir().unwrap();
        let a = OutLock::acquire(d.path()).unwrap();
        // A second open file description in this process conflicts like another process.
        let e = OutLock::acquire(d.path()).unwrap_err().to_string();
        assert!(
            e.contains(&format!("process {}", std::process::id())),
            "{e}"
        );
        drop(a);
        assert!(!d.path().join(LOCK_FILE).exists());
        let _b = OutLock::acquire(d.path()).unwrap();
    }

    #[test]
    fn resolved_handles_missing_paths() {
        let d = tempfile::tempdir().unwrap();
        let r = resolved(&d.path().join("a/b"));
        assert!(r.ends_with("a/b"));
        assert!(r.starts_with(d.path().canonicalize().unwrap()));
    }
}
