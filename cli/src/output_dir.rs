//! Output directories written so that a complete-looking directory is a complete one.
//!
//! - **Claim.** [`OutputDir::claim`] takes a directory that does not exist, is empty, or was
//!   written by quadsim before (it holds the manifest [`MANIFEST`]). Anything else is refused:
//!   quadsim never deletes or mixes with files it did not write. In a directory of its own it
//!   first removes every file of the earlier run (the completion file first), so no stale output
//!   survives beside the new one — except a campaign's stream ([`PRESERVED`]: its finished runs),
//!   which only a claim that keeps it ([`OutputDir::claim_keeping`], `campaign --resume`) takes;
//!   any other claim of its directory is refused.
//! - **Lock.** A claim holds an exclusive advisory lock (`flock`, through `fs4`) on the directory
//!   until the [`OutputDir`] is dropped: a second quadsim claiming the same directory is refused
//!   at once ([`OutputError::Busy`]) instead of mixing its outputs with the first's.
//! - **Atomic files.** Every file is written to a temporary name in the same directory
//!   (`.quadsim-tmp-<pid>-<name>`), flushed to disk and renamed: a file under its final name is
//!   always complete. A write error removes the temporary. The directory is synced after the
//!   completion file, so the renames survive a crash of the machine too.
//! - **Completion last.** [`OutputDir::finish`] writes the completion file (e.g. `results.json`)
//!   last, so its presence means the command finished.
//! - **Signals.** Temporaries are registered; [`remove_temporaries_and_exit`] (called on
//!   SIGINT/SIGTERM) removes them and exits while holding the registry's lock, so no rename can
//!   complete after it started.
//!
//! The manifest lists, one per line after a comment header, every file name the command wrote
//! or was about to write (a name is listed before its file is renamed into place).

use quadsim::files::{self, Links};
use std::collections::BTreeSet;
use std::fs::{self, File};
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Name of the manifest that marks a directory as quadsim's.
pub const MANIFEST: &str = ".quadsim-outputs";

/// Prefix of the temporary files (followed by the process id and the final name).
pub const TEMP_PREFIX: &str = ".quadsim-tmp-";

const MANIFEST_HEADER: &str = "# Written by quadsim: the files below belong to its last run in this directory and are\n\
# replaced as a whole by its next run here. Delete this file to make quadsim refuse the directory.\n";

/// Files of an earlier run that a claim removes only if it keeps them
/// ([`OutputDir::claim_keeping`]): a campaign's stream, the campaign's finished runs.
pub const PRESERVED: &[&str] = &[quadsim::campaign::STREAM_FILE];

/// Largest manifest read, in bytes (a run lists a few dozen names).
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// Why an output directory could not be claimed or written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The directory could not be created or listed.
    #[error("cannot use output directory {path}: {source}")]
    Directory {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// The path exists and is not a directory.
    #[error("output path {0} exists and is not a directory")]
    NotADirectory(PathBuf),
    /// The directory holds something quadsim did not write.
    #[error(
        "refusing to write into {dir}: it contains `{entry}`, which quadsim did not write \
         (give a new or empty directory, or one written by quadsim)"
    )]
    Foreign {
        /// The directory.
        dir: PathBuf,
        /// The first foreign entry (sorted by name).
        entry: String,
    },
    /// A file could not be written, synced or renamed (its temporary was removed).
    #[error("cannot write {path}: {source}")]
    Write {
        /// The final path of the file.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// Another process holds the directory's lock: it is writing there now.
    #[error(
        "{dir} is being written by another quadsim process (it holds the directory's lock): \
         wait for it to finish, or choose another directory"
    )]
    Busy {
        /// The directory.
        dir: PathBuf,
    },
    /// The directory holds a campaign's stream, which this command would remove.
    #[error(
        "refusing to replace the outputs in {dir}: it holds a campaign's stream `{name}` (its \
         finished runs), which only `quadsim campaign --resume` continues: pass --resume to \
         continue that campaign, or choose another directory"
    )]
    Preserved {
        /// The directory.
        dir: PathBuf,
        /// The file.
        name: String,
    },
    /// The manifest lists something that is not a plain file name of the directory.
    #[error("refusing to use {path}: it lists `{line}`, which is not a plain file name")]
    CorruptManifest {
        /// The manifest.
        path: PathBuf,
        /// The offending line (truncated).
        line: String,
    },
    /// A file of the earlier run could not be removed.
    #[error("cannot remove {path} (an output of an earlier run): {source}")]
    Remove {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A renderer (e.g. a figure backend) failed; its temporaries were removed.
    #[error("cannot write {name}: {message}")]
    Render {
        /// The file name(s).
        name: String,
        /// The renderer's message.
        message: String,
    },
    /// An output name that is not a plain file name (a bug of the caller, reported, not panicked).
    #[error("`{0}` is not a plain output file name")]
    BadName(String),
    /// Two outputs of one command with the same name.
    #[error("two outputs of this command are named `{0}`")]
    Duplicate(String),
}

/// Temporaries in flight, removed by [`remove_temporaries_and_exit`].
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temporaries() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock leaves the list intact; keep using it.
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes every registered temporary file and exits with `code`, without releasing the
/// registry, so no pending rename can publish a file afterwards. For signal handlers.
pub fn remove_temporaries_and_exit(code: i32) -> ! {
    let guard = temporaries();
    for path in guard.iter() {
        let _ = fs::remove_file(path);
    }
    std::process::exit(code)
}

/// A plain file name: non-empty, no separator, not `.`-leading (reserved for the manifest and
/// temporaries), no control character.
fn check_name(name: &str) -> Result<(), OutputError> {
    let plain = !name.is_empty()
        && !name.starts_with('.')
        && !name.contains(['/', '\\'])
        && !name.chars().any(char::is_control);
    if plain {
        Ok(())
    } else {
        Err(OutputError::BadName(name.to_string()))
    }
}

/// A claimed output directory (see the module documentation).
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    /// Names written (or being written) by this command, in order.
    names: Vec<String>,
    /// The directory, open and exclusively locked while the claim lives.
    _lock: File,
}

/// The directory `path` opened and locked (`shared` or exclusively), or [`OutputError::Busy`]
/// if another process holds a conflicting lock.
fn lock_directory(path: &Path, shared: bool) -> Result<File, OutputError> {
    let dir_err = |source| OutputError::Directory {
        path: path.to_path_buf(),
        source,
    };
    let dir = File::open(path).map_err(dir_err)?;
    // Fully qualified: `File` has inherent lock methods from Rust 1.89 on (MSRV 1.85).
    let locked = if shared {
        fs4::FileExt::try_lock_shared(&dir)
    } else {
        fs4::FileExt::try_lock(&dir)
    };
    match locked {
        Ok(()) => Ok(dir),
        Err(fs4::TryLockError::WouldBlock) => Err(OutputError::Busy {
            dir: path.to_path_buf(),
        }),
        // A file system without flock (some network and cluster file systems): quadsim still
        // works there, without the protection, and says so.
        Err(fs4::TryLockError::Error(e)) if lock_unsupported(&e) => {
            let _ = writeln!(
                io::stderr().lock(),
                "warning: cannot lock {} ({e}): a second quadsim writing there would not be \
                 refused",
                path.display()
            );
            Ok(dir)
        }
        Err(fs4::TryLockError::Error(e)) => Err(dir_err(e)),
    }
}

/// Whether a lock error means the file system does not support locks (not that one is held).
fn lock_unsupported(e: &io::Error) -> bool {
    #[cfg(unix)]
    {
        use rustix::io::Errno;
        let unsupported = [Errno::NOLCK, Errno::NOSYS, Errno::OPNOTSUPP, Errno::INVAL];
        if e.raw_os_error()
            .is_some_and(|code| unsupported.contains(&Errno::from_raw_os_error(code)))
        {
            return true;
        }
    }
    e.kind() == io::ErrorKind::Unsupported
}

/// Refuses a directory another quadsim is writing now (it holds the claim's lock), e.g. a
/// campaign shard still running, so its stream is not read half-written (`merge`'s inputs).
pub fn check_idle(path: &Path) -> Result<(), OutputError> {
    match lock_directory(path, true) {
        Err(busy @ OutputError::Busy { .. }) => Err(busy),
        // Not openable or not lockable: nothing is writing there through quadsim's lock.
        _ => Ok(()),
    }
}

/// The names the manifest `path` lists (comment lines and blank lines dropped): a regular file
/// of at most [`MAX_MANIFEST_BYTES`], not through a symbolic link.
fn read_manifest(dir: &Path, path: &Path) -> Result<Vec<String>, OutputError> {
    let dir_err = |source| OutputError::Directory {
        path: dir.to_path_buf(),
        source,
    };
    let file = files::open_to_read(path, Links::Refuse).map_err(|e| {
        dir_err(io::Error::new(
            e.kind(),
            format!("its manifest {MANIFEST}: {e}"),
        ))
    })?;
    let mut text = String::new();
    file.take(MAX_MANIFEST_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(dir_err)?;
    if text.len() as u64 > MAX_MANIFEST_BYTES {
        return Err(OutputError::CorruptManifest {
            path: path.to_path_buf(),
            line: format!("(more than {MAX_MANIFEST_BYTES} bytes)"),
        });
    }
    Ok(text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(str::to_string)
        .collect())
}

impl OutputDir {
    /// Creates `path` if needed and claims it: refuses a non-empty directory without quadsim's
    /// manifest or with entries the manifest does not list, and removes the earlier run's files.
    pub fn claim(path: &Path) -> Result<OutputDir, OutputError> {
        Self::claim_keeping(path, &[])
    }

    /// [`OutputDir::claim`], except that the earlier run's files named in `keep` (e.g. a
    /// campaign's stream, continued by `--resume`) are neither removed nor dropped from the
    /// manifest.
    pub fn claim_keeping(path: &Path, keep: &[&str]) -> Result<OutputDir, OutputError> {
        let dir_err = |source| OutputError::Directory {
            path: path.to_path_buf(),
            source,
        };
        match fs::metadata(path) {
            Ok(m) if !m.is_dir() => return Err(OutputError::NotADirectory(path.to_path_buf())),
            Ok(_) => {}
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                fs::create_dir_all(path).map_err(dir_err)?
            }
            Err(e) => return Err(dir_err(e)),
        }
        // Locked before anything in it is read or removed.
        let lock = lock_directory(path, false)?;
        let mut entries = BTreeSet::new();
        for entry in fs::read_dir(path).map_err(dir_err)? {
            let entry = entry.map_err(dir_err)?;
            entries.insert(entry.file_name().to_string_lossy().into_owned());
        }
        let earlier = if entries.contains(MANIFEST) {
            let names = read_manifest(path, &path.join(MANIFEST))?;
            // Only plain names in this directory are ever removed.
            if let Some(bad) = names.iter().find(|n| check_name(n).is_err()) {
                return Err(OutputError::CorruptManifest {
                    path: path.join(MANIFEST),
                    line: bad.chars().take(80).collect(),
                });
            }
            names
        } else {
            Vec::new()
        };
        let listed: BTreeSet<&str> = earlier.iter().map(String::as_str).collect();
        let ours = |e: &str| e == MANIFEST || e.starts_with(TEMP_PREFIX) || listed.contains(e);
        if let Some(foreign) = entries.iter().find(|e| !ours(e)) {
            return Err(OutputError::Foreign {
                dir: path.to_path_buf(),
                entry: foreign.clone(),
            });
        }
        if let Some(name) = PRESERVED
            .iter()
            .find(|n| !keep.contains(n) && listed.contains(*n) && entries.contains(**n))
        {
            return Err(OutputError::Preserved {
                dir: path.to_path_buf(),
                name: name.to_string(),
            });
        }
        let kept: Vec<String> = earlier
            .iter()
            .filter(|n| keep.contains(&n.as_str()))
            .cloned()
            .collect();
        // The completion file was written last: remove it first.
        let stale = earlier
            .iter()
            .rev()
            .filter(|n| !kept.contains(n))
            .chain(entries.iter().filter(|e| e.starts_with(TEMP_PREFIX)));
        for name in stale {
            let file = path.join(name);
            match fs::remove_file(&file) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(source) => return Err(OutputError::Remove { path: file, source }),
            }
        }
        let dir = OutputDir {
            path: path.to_path_buf(),
            names: kept,
            _lock: lock,
        };
        dir.write_manifest()?;
        Ok(dir)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn write_manifest(&self) -> Result<(), OutputError> {
        let mut text = MANIFEST_HEADER.to_string();
        for n in &self.names {
            text.push_str(n);
            text.push('\n');
        }
        self.publish(MANIFEST, |w| w.write_all(text.as_bytes()))
    }

    /// Lists `names` in the manifest before any of them is published.
    fn reserve(&mut self, names: &[&str]) -> Result<(), OutputError> {
        for name in names {
            check_name(name)?;
            if self.names.iter().any(|n| n.eq_ignore_ascii_case(name)) {
                return Err(OutputError::Duplicate(name.to_string()));
            }
        }
        self.names.extend(names.iter().map(|n| n.to_string()));
        self.write_manifest()
    }

    fn temporary(&self, name: &str) -> PathBuf {
        self.path
            .join(format!("{TEMP_PREFIX}{}-{name}", std::process::id()))
    }

    /// Writes `name` through a temporary (registered, synced, renamed).
    fn publish(
        &self,
        name: &str,
        write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<(), OutputError> {
        let tmp = self.temporary(name);
        let target = self.path.join(name);
        let failed = |source| OutputError::Write {
            path: target.clone(),
            source,
        };
        let file = {
            let mut registry = temporaries();
            // A new file: never one planted under the temporary's name (or a link).
            let file = File::options()
                .write(true)
                .create_new(true)
                .open(&tmp)
                .map_err(failed)?;
            registry.push(tmp.clone());
            file
        };
        let mut w = BufWriter::new(file);
        let written = write(&mut w)
            .and_then(|()| w.flush())
            .and_then(|()| w.get_ref().sync_all());
        drop(w);
        match written {
            Ok(()) => self.rename_into_place(&[(tmp, target.clone())]),
            Err(e) => {
                self.discard(&[tmp]);
                Err(failed(e))
            }
        }
    }

    /// Renames each temporary to its target while holding the registry (see the module docs).
    fn rename_into_place(&self, pairs: &[(PathBuf, PathBuf)]) -> Result<(), OutputError> {
        let mut registry = temporaries();
        let mut result = Ok(());
        for (tmp, target) in pairs {
            if result.is_ok() {
                if let Err(source) = fs::rename(tmp, target) {
                    result = Err(OutputError::Write {
                        path: target.clone(),
                        source,
                    });
                }
            }
            if result.is_err() {
                let _ = fs::remove_file(tmp);
            }
            registry.retain(|p| p != tmp);
        }
        result
    }

    fn discard(&self, temps: &[PathBuf]) {
        let mut registry = temporaries();
        for tmp in temps {
            let _ = fs::remove_file(tmp);
            registry.retain(|p| p != tmp);
        }
    }

    /// Writes the file `name` (buffered) from `write`.
    pub fn write(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<(), OutputError> {
        self.reserve(&[name])?;
        self.publish(name, write)
    }

    /// Lists `name` in the manifest (unless a kept file of that name is listed already) and
    /// returns its path, for a file the command writes in place itself, not atomically: a
    /// stream whose readers accept a partial last line (a campaign's `runs.jsonl`).
    pub fn in_place(&mut self, name: &str) -> Result<PathBuf, OutputError> {
        if !self.names.iter().any(|n| n == name) {
            self.reserve(&[name])?;
        }
        Ok(self.path.join(name))
    }

    /// Writes the file `name` with `contents`.
    pub fn write_bytes(&mut self, name: &str, contents: &[u8]) -> Result<(), OutputError> {
        self.write(name, |w| w.write_all(contents))
    }

    /// Files written by a renderer that takes paths (e.g. a plotting backend): `render` gets one
    /// temporary path per name, each ending with its name (so extensions are kept); on success
    /// they are renamed into place together, on failure removed.
    pub fn write_with_paths<E: std::fmt::Display>(
        &mut self,
        names: &[&str],
        render: impl FnOnce(&[PathBuf]) -> Result<(), E>,
    ) -> Result<(), OutputError> {
        self.reserve(names)?;
        let temps: Vec<PathBuf> = names.iter().map(|n| self.temporary(n)).collect();
        temporaries().extend(temps.iter().cloned());
        // A renderer may report success without having written every file.
        let failure = match render(&temps) {
            Err(e) => Some(e.to_string()),
            Ok(()) => temps
                .iter()
                .zip(names)
                .find(|(t, _)| !t.is_file())
                .map(|(_, n)| format!("the renderer did not write {n}")),
        };
        if let Some(message) = failure {
            self.discard(&temps);
            return Err(OutputError::Render {
                name: names.join(", "),
                message,
            });
        }
        let synced = temps.iter().zip(names).try_for_each(|(t, n)| {
            File::open(t)
                .and_then(|f| f.sync_all())
                .map_err(|source| OutputError::Write {
                    path: self.path.join(n),
                    source,
                })
        });
        if let Err(e) = synced {
            self.discard(&temps);
            return Err(e);
        }
        let pairs: Vec<_> = temps
            .iter()
            .zip(names)
            .map(|(t, n)| (t.clone(), self.path.join(n)))
            .collect();
        self.rename_into_place(&pairs)
    }

    /// Writes the completion file `name` last and returns its path: its presence means the
    /// command finished.
    pub fn finish(mut self, name: &str, contents: &[u8]) -> Result<PathBuf, OutputError> {
        self.write_bytes(name, contents)?;
        // The renames are durable once the directory itself is synced.
        File::open(&self.path)
            .and_then(|d| d.sync_all())
            .map_err(|source| OutputError::Write {
                path: self.path.clone(),
                source,
            })?;
        Ok(self.path.join(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names_in(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_second_run_replaces_the_first_as_a_whole() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let mut d = OutputDir::claim(&out).unwrap();
        d.write_bytes("a.csv", b"1\n").unwrap();
        d.write_bytes("b.csv", b"2\n").unwrap();
        d.finish("results.json", b"{}").unwrap();
        assert_eq!(names_in(&out), [MANIFEST, "a.csv", "b.csv", "results.json"]);
        // A stale temporary of a killed run is ours too.
        fs::write(out.join(format!("{TEMP_PREFIX}1-c.csv")), "partial").unwrap();
        let mut d = OutputDir::claim(&out).unwrap();
        assert_eq!(names_in(&out), [MANIFEST]);
        d.write_bytes("c.csv", b"3\n").unwrap();
        assert_eq!(names_in(&out), [MANIFEST, "c.csv"]);
        let manifest = fs::read_to_string(out.join(MANIFEST)).unwrap();
        assert!(manifest.ends_with("\nc.csv\n"), "{manifest}");
    }

    #[test]
    fn a_kept_file_survives_the_claim_and_stays_listed() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let mut d = OutputDir::claim(&out).unwrap();
        let stream = d.in_place("runs.jsonl").unwrap();
        fs::write(&stream, "line\n").unwrap();
        d.finish("campaign.json", b"{}").unwrap();
        let mut d = OutputDir::claim_keeping(&out, &["runs.jsonl", "absent"]).unwrap();
        assert_eq!(names_in(&out), [MANIFEST, "runs.jsonl"]);
        assert_eq!(d.in_place("runs.jsonl").unwrap(), stream);
        assert_eq!(fs::read_to_string(&stream).unwrap(), "line\n");
        drop(d);
        // A claim that does not keep the stream is refused: it holds a campaign's runs.
        let e = OutputDir::claim(&out).unwrap_err();
        assert!(
            matches!(e, OutputError::Preserved { ref name, .. } if name == "runs.jsonl"),
            "{e}"
        );
        assert_eq!(fs::read_to_string(&stream).unwrap(), "line\n");
        // Once the stream is gone (deleted by its owner), the directory is an ordinary one.
        fs::remove_file(&stream).unwrap();
        OutputDir::claim(&out).unwrap();
        assert_eq!(names_in(&out), [MANIFEST]);
    }

    /// While a claim lives, a second claim of its directory (here from the same process, through
    /// another open file description, as another process would) is refused and changes nothing.
    #[test]
    fn a_claimed_directory_is_locked_until_the_claim_ends() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let mut first = OutputDir::claim(&out).unwrap();
        first.write_bytes("a.csv", b"1\n").unwrap();
        let e = OutputDir::claim(&out).unwrap_err();
        assert!(matches!(e, OutputError::Busy { .. }), "{e}");
        assert!(e.to_string().contains("another quadsim process"), "{e}");
        assert!(matches!(check_idle(&out), Err(OutputError::Busy { .. })));
        assert_eq!(names_in(&out), [MANIFEST, "a.csv"]);
        drop(first);
        assert!(check_idle(&out).is_ok());
        OutputDir::claim(&out).unwrap();
    }

    /// The manifest is read only as a regular file in the directory: not through a link.
    #[cfg(unix)]
    #[test]
    fn a_linked_manifest_is_refused() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        fs::create_dir(&out).unwrap();
        fs::write(root.path().join("elsewhere"), "# x\n").unwrap();
        std::os::unix::fs::symlink(root.path().join("elsewhere"), out.join(MANIFEST)).unwrap();
        let e = OutputDir::claim(&out).unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
    }

    #[test]
    fn foreign_directories_are_refused_untouched() {
        let root = tempfile::tempdir().unwrap();
        fs::write(root.path().join("notes.txt"), "mine").unwrap();
        let e = OutputDir::claim(root.path()).unwrap_err();
        assert!(matches!(e, OutputError::Foreign { ref entry, .. } if entry == "notes.txt"));
        // A quadsim directory with a file it did not list is refused too.
        let out = root.path().join("out");
        OutputDir::claim(&out).unwrap();
        fs::write(out.join("results.json"), "{}").unwrap();
        let e = OutputDir::claim(&out).unwrap_err();
        assert!(matches!(e, OutputError::Foreign { ref entry, .. } if entry == "results.json"));
        assert!(out.join("results.json").exists());
        fs::write(out.join(MANIFEST), "../notes.txt\n").unwrap();
        assert!(matches!(
            OutputDir::claim(&out),
            Err(OutputError::CorruptManifest { .. })
        ));
        assert!(root.path().join("notes.txt").exists());
        let file = root.path().join("notes.txt");
        assert!(matches!(
            OutputDir::claim(&file),
            Err(OutputError::NotADirectory(_))
        ));
    }

    #[test]
    fn failed_writes_leave_no_file_and_names_stay_plain() {
        let root = tempfile::tempdir().unwrap();
        let mut d = OutputDir::claim(root.path()).unwrap();
        let e = d
            .write("x.csv", |w| {
                w.write_all(b"half")?;
                Err(io::Error::other("disk full"))
            })
            .unwrap_err();
        assert!(matches!(e, OutputError::Write { .. }), "{e}");
        let e = d
            .write_with_paths(&["f.png", "f.svg"], |paths| {
                fs::write(&paths[0], "png").unwrap();
                Err("backend failed")
            })
            .unwrap_err();
        assert!(e.to_string().contains("backend failed"), "{e}");
        assert_eq!(names_in(root.path()), [MANIFEST]);
        for bad in ["", "../x", "a/b", ".hidden", "a\nb"] {
            assert!(matches!(
                d.write_bytes(bad, b""),
                Err(OutputError::BadName(_))
            ));
        }
        d.write_bytes("y.csv", b"").unwrap();
        assert!(matches!(
            d.write_bytes("Y.csv", b""),
            Err(OutputError::Duplicate(_))
        ));
    }
}
