//! Output directories that change as a whole or not at all.
//!
//! A command that writes a directory of outputs (`--out DIR`) stages them:
//! [`StagedDir::begin`] takes a lock beside `DIR`, makes an empty staging
//! directory beside it, and the command writes every file into
//! [`StagedDir::path`]. [`StagedDir::commit`] then swaps the staging directory
//! into place. If the command fails, or is dropped before `commit`, the
//! staging directory is removed and `DIR` stays exactly as it was.
//!
//! - **Whose files.** `DIR/.wavrad-manifest` lists the files wavrad wrote
//!   there. A `DIR` that holds anything else (for example `--out .`) is refused
//!   with [`OutDirError::Foreign`], unless the caller allows it
//!   ([`StageOptions::allow_foreign`]); then the staged files are moved in one
//!   by one (each atomically) and nothing else in `DIR` is touched.
//! - **One writer.** The lock `.DIR.wavrad-lock` (created exclusively, holding
//!   the process id) makes a second process on the same `DIR` fail with
//!   [`OutDirError::Locked`] while the first runs. A lock or staging directory
//!   left by a process that no longer exists is taken over.
//! - **Incremental runs.** [`StageOptions::keep_existing`] starts the staging
//!   directory with copies of the files of the last run, so a command
//!   that remakes part of a directory (`figures --only PART`) keeps the rest.
//! - No user file is ever deleted: the old directory is removed only when it
//!   holds nothing but the files its manifest lists.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The file in an output directory that lists what wavrad wrote there.
pub const MANIFEST: &str = ".wavrad-manifest";

/// What can go wrong with an output directory. Every variant names the path.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    #[error("--out {path}: is an existing file, not a directory")]
    NotADirectory { path: PathBuf },
    #[error(
        "--out {path}: holds files wavrad did not write (for example `{example}`); \
         choose a new or empty directory, or pass --force to write beside them"
    )]
    Foreign { path: PathBuf, example: String },
    #[error(
        "--out {path}: another wavrad (process {pid}) is writing it (lock {lock}; \
         remove the lock if no wavrad is running)"
    )]
    Locked {
        path: PathBuf,
        lock: PathBuf,
        pid: String,
    },
    #[error("--out {path}: {what}: {source}")]
    Io {
        path: PathBuf,
        what: &'static str,
        source: io::Error,
    },
}

/// How [`StagedDir::begin`] treats what is already there.
#[derive(Debug, Clone, Copy, Default)]
pub struct StageOptions {
    /// Start from (copies of) the files of the last run.
    pub keep_existing: bool,
    /// Write into a directory that holds files wavrad did not write.
    pub allow_foreign: bool,
}

/// An output directory being written; see the module documentation.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    lock: PathBuf,
    foreign: bool,
    done: bool,
}

fn io_err(path: &Path, what: &'static str) -> impl FnOnce(io::Error) -> OutDirError {
    let path = path.to_path_buf();
    move |source| OutDirError::Io { path, what, source }
}

/// True when a process with this id runs (Linux /proc); unknown ids count as
/// running, so that a lock is never broken on a guess.
fn process_alive(pid: &str) -> bool {
    match pid.trim().parse::<u32>() {
        Ok(p) if p == std::process::id() => true,
        Ok(p) => Path::new("/proc").join(p.to_string()).exists() || !Path::new("/proc").exists(),
        Err(_) => true,
    }
}

/// The names in `dir/.wavrad-manifest` (empty when there is none).
pub fn read_manifest(dir: &Path) -> Vec<String> {
    fs::read_to_string(dir.join(MANIFEST))
        .map(|s| {
            s.lines()
                .map(str::to_string)
                .filter(|l| !l.is_empty())
                .collect()
        })
        .unwrap_or_default()
}

/// Every file below `dir`, as `/`-separated paths relative to it, sorted.
fn files_below(dir: &Path) -> io::Result<Vec<String>> {
    let mut out = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    while let Some((d, prefix)) = stack.pop() {
        for e in fs::read_dir(&d)? {
            let e = e?;
            let name = format!("{prefix}{}", e.file_name().to_string_lossy());
            if e.file_type()?.is_dir() {
                stack.push((e.path(), format!("{name}/")));
            } else {
                out.push(name);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// The first top-level entry of `dir` that its manifest does not account for
/// (a file it does not list, or a directory none of its paths lie in).
fn first_foreign(dir: &Path) -> io::Result<Option<String>> {
    let listed = read_manifest(dir);
    let mut names: Vec<String> = fs::read_dir(dir)?
        .map(|e| e.map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect::<io::Result<_>>()?;
    names.sort();
    Ok(names.into_iter().find(|n| {
        n != MANIFEST
            && !listed
                .iter()
                .any(|l| l == n || l.starts_with(&format!("{n}/")))
    }))
}

impl StagedDir {
    /// Locks `target`, checks what is there and makes the staging directory.
    pub fn begin(target: &Path, opts: StageOptions) -> Result<StagedDir, OutDirError> {
        if target.is_file() {
            return Err(OutDirError::NotADirectory {
                path: target.to_path_buf(),
            });
        }
        // An absolute, named path: `--out .` becomes the working directory.
        let abs = if target.is_absolute() {
            target.to_path_buf()
        } else {
            std::env::current_dir()
                .map_err(io_err(target, "reading the working directory"))?
                .join(target)
        };
        let abs = if abs.exists() {
            fs::canonicalize(&abs).map_err(io_err(target, "resolving the path"))?
        } else {
            abs
        };
        let (parent, name) = match (abs.parent(), abs.file_name()) {
            (Some(p), Some(n)) => (p.to_path_buf(), n.to_string_lossy().into_owned()),
            _ => {
                return Err(OutDirError::Foreign {
                    path: target.to_path_buf(),
                    example: "/".into(),
                })
            }
        };
        fs::create_dir_all(&parent).map_err(io_err(target, "creating its parent directory"))?;
        let lock = parent.join(format!(".{name}.wavrad-lock"));
        take_lock(&lock, target)?;
        let mut staged = StagedDir {
            target: abs.clone(),
            staging: parent.join(format!(".{name}.wavrad-staging-{}", std::process::id())),
            lock,
            foreign: false,
            done: false,
        };
        remove_stale_staging(&parent, &name);
        if abs.is_dir() {
            let foreign = first_foreign(&abs).map_err(io_err(target, "reading it"))?;
            if let Some(example) = foreign {
                if !opts.allow_foreign {
                    return Err(OutDirError::Foreign {
                        path: target.to_path_buf(),
                        example,
                    });
                }
                staged.foreign = true;
            }
        }
        let _ = fs::remove_dir_all(&staged.staging);
        fs::create_dir(&staged.staging)
            .map_err(io_err(target, "creating the staging directory beside it"))?;
        if opts.keep_existing && abs.is_dir() {
            for f in read_manifest(&abs) {
                let (from, to) = (abs.join(&f), staged.staging.join(&f));
                if !from.is_file() {
                    continue;
                }
                if let Some(p) = to.parent() {
                    fs::create_dir_all(p).map_err(io_err(target, "staging the last run"))?;
                }
                // A copy, not a hard link: a writer that truncates in place
                // must not touch the last run, which stays until the commit.
                fs::copy(&from, &to).map_err(io_err(target, "staging the last run"))?;
            }
        }
        Ok(staged)
    }

    /// Where the command writes its files.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The directory the outputs go to.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Where to write `path`, an output named apart from `--out` (a PLY, say):
    /// inside the staging directory when `path` lies inside the target, so
    /// that it is committed with the rest, else `path` itself.
    pub fn redirect(&self, path: &Path) -> PathBuf {
        let abs = if path.is_absolute() {
            path.to_path_buf()
        } else {
            std::env::current_dir().unwrap_or_default().join(path)
        };
        match abs.strip_prefix(&self.target) {
            Ok(rel) if !rel.as_os_str().is_empty() => self.staging.join(rel),
            _ => path.to_path_buf(),
        }
    }

    /// Moves the staged outputs into place (see the module documentation).
    pub fn commit(mut self) -> Result<(), OutDirError> {
        let t = self.target.clone();
        let files = files_below(&self.staging).map_err(io_err(&t, "listing the staged outputs"))?;
        let listed: Vec<&String> = files.iter().filter(|f| *f != MANIFEST).collect();
        let mut manifest = String::new();
        for f in &listed {
            manifest.push_str(f);
            manifest.push('\n');
        }
        crate::io::write_atomic(&self.staging.join(MANIFEST), manifest.as_bytes())
            .map_err(io_err(&t, "writing its manifest"))?;
        if self.foreign {
            // Beside the user's files: each staged file moved in atomically.
            let mut names: Vec<&str> = listed.iter().map(|s| s.as_str()).collect();
            names.push(MANIFEST);
            for f in names {
                let to = t.join(f);
                if let Some(p) = to.parent() {
                    fs::create_dir_all(p).map_err(io_err(&t, "creating a subdirectory"))?;
                }
                fs::rename(self.staging.join(f), &to).map_err(io_err(&t, "moving an output in"))?;
            }
            let _ = fs::remove_dir_all(&self.staging);
        } else if t.exists() {
            let old = t.with_file_name(format!(
                ".{}.wavrad-old-{}",
                t.file_name().unwrap_or_default().to_string_lossy(),
                std::process::id()
            ));
            let _ = fs::remove_dir_all(&old);
            fs::rename(&t, &old).map_err(io_err(&t, "moving the last run aside"))?;
            if let Err(e) = fs::rename(&self.staging, &t) {
                let _ = fs::rename(&old, &t);
                return Err(io_err(&t, "moving the new outputs in")(e));
            }
            remove_listed(&old);
        } else {
            fs::rename(&self.staging, &t).map_err(io_err(&t, "moving the outputs in"))?;
        }
        self.done = true;
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.staging);
        }
        let _ = fs::remove_file(&self.lock);
    }
}

fn take_lock(lock: &Path, target: &Path) -> Result<(), OutDirError> {
    for _ in 0..2 {
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(lock)
        {
            Ok(mut f) => {
                use std::io::Write;
                let _ = write!(f, "{}", std::process::id());
                return Ok(());
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                let pid = fs::read_to_string(lock).unwrap_or_default();
                if process_alive(&pid) {
                    return Err(OutDirError::Locked {
                        path: target.to_path_buf(),
                        lock: lock.to_path_buf(),
                        pid: pid.trim().to_string(),
                    });
                }
                // Left by a process that is gone.
                let _ = fs::remove_file(lock);
            }
            Err(e) => return Err(io_err(target, "taking its lock")(e)),
        }
    }
    Err(OutDirError::Locked {
        path: target.to_path_buf(),
        lock: lock.to_path_buf(),
        pid: "?".into(),
    })
}

/// Removes staging and old directories of `name` left by dead processes.
fn remove_stale_staging(parent: &Path, name: &str) {
    let Ok(rd) = fs::read_dir(parent) else { return };
    for e in rd.flatten() {
        let f = e.file_name().to_string_lossy().into_owned();
        for kind in ["staging", "old"] {
            let prefix = format!(".{name}.wavrad-{kind}-");
            if let Some(pid) = f.strip_prefix(&prefix) {
                if !process_alive(pid) {
                    if kind == "staging" {
                        let _ = fs::remove_dir_all(e.path());
                    } else {
                        remove_listed(&e.path());
                    }
                }
            }
        }
    }
}

/// Removes a directory's listed files and the manifest, then the directory
/// and its subdirectories if nothing else is left (never a user's file).
fn remove_listed(dir: &Path) {
    for f in read_manifest(dir) {
        let _ = fs::remove_file(dir.join(&f));
    }
    let _ = fs::remove_file(dir.join(MANIFEST));
    remove_empty_dirs(dir);
}

fn remove_empty_dirs(dir: &Path) {
    if let Ok(rd) = fs::read_dir(dir) {
        for e in rd.flatten() {
            if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
                remove_empty_dirs(&e.path());
            }
        }
    }
    let _ = fs::remove_dir(dir);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("wavrad-outdir-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        files_below(dir).unwrap()
    }

    #[test]
    fn commit_replaces_the_whole_directory() {
        let root = scratch("whole");
        let out = root.join("out");
        let s = StagedDir::begin(&out, StageOptions::default()).unwrap();
        fs::write(s.path().join("a.csv"), "1").unwrap();
        fs::write(s.path().join("b.csv"), "2").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&out), vec![MANIFEST, "a.csv", "b.csv"]);
        // A second run without b: b goes, a is new.
        let s = StagedDir::begin(&out, StageOptions::default()).unwrap();
        fs::write(s.path().join("a.csv"), "3").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&out), vec![MANIFEST, "a.csv"]);
        assert_eq!(fs::read_to_string(out.join("a.csv")).unwrap(), "3");
        // Nothing left beside it: no lock, no staging, no old directory.
        assert_eq!(
            names(&root),
            vec![format!("out/{MANIFEST}"), "out/a.csv".into()]
        );
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_failed_run_leaves_the_last_one() {
        let root = scratch("fail");
        let out = root.join("out");
        let s = StagedDir::begin(&out, StageOptions::default()).unwrap();
        fs::write(s.path().join("a.csv"), "old").unwrap();
        s.commit().unwrap();
        let s = StagedDir::begin(&out, StageOptions::default()).unwrap();
        fs::write(s.path().join("a.csv"), "new").unwrap();
        drop(s); // the command failed
        assert_eq!(fs::read_to_string(out.join("a.csv")).unwrap(), "old");
        assert_eq!(names(&root).len(), 2);
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn foreign_files_are_refused_or_kept() {
        let root = scratch("foreign");
        fs::write(root.join("mine.txt"), "user").unwrap();
        let e = StagedDir::begin(&root, StageOptions::default()).unwrap_err();
        assert!(matches!(e, OutDirError::Foreign { .. }), "{e}");
        assert!(e.to_string().contains("mine.txt"), "{e}");
        let s = StagedDir::begin(
            &root,
            StageOptions {
                allow_foreign: true,
                ..Default::default()
            },
        )
        .unwrap();
        fs::write(s.path().join("a.csv"), "1").unwrap();
        s.commit().unwrap();
        assert_eq!(fs::read_to_string(root.join("mine.txt")).unwrap(), "user");
        assert_eq!(fs::read_to_string(root.join("a.csv")).unwrap(), "1");
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_file_is_not_a_directory_and_a_held_lock_is_refused() {
        let root = scratch("lock");
        fs::write(root.join("f"), "x").unwrap();
        let e = StagedDir::begin(&root.join("f"), StageOptions::default()).unwrap_err();
        assert!(matches!(e, OutDirError::NotADirectory { .. }));
        let out = root.join("out");
        let first = StagedDir::begin(&out, StageOptions::default()).unwrap();
        let e = StagedDir::begin(&out, StageOptions::default()).unwrap_err();
        assert!(matches!(e, OutDirError::Locked { .. }), "{e}");
        drop(first);
        // A lock whose process is gone is taken over.
        fs::write(root.join(".out.wavrad-lock"), "4000000000").unwrap();
        StagedDir::begin(&out, StageOptions::default()).unwrap();
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn keep_existing_starts_from_the_last_run() {
        let root = scratch("keep");
        let out = root.join("out");
        let s = StagedDir::begin(&out, StageOptions::default()).unwrap();
        fs::write(s.path().join("a.csv"), "a").unwrap();
        fs::write(s.path().join("b.csv"), "b").unwrap();
        s.commit().unwrap();
        let keep = StageOptions {
            keep_existing: true,
            ..Default::default()
        };
        let s = StagedDir::begin(&out, keep).unwrap();
        crate::io::write_atomic(&s.path().join("b.csv"), b"B").unwrap();
        s.commit().unwrap();
        assert_eq!(fs::read_to_string(out.join("a.csv")).unwrap(), "a");
        assert_eq!(fs::read_to_string(out.join("b.csv")).unwrap(), "B");
        fs::remove_dir_all(&root).unwrap();
    }
}
