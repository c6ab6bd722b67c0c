//! Output paths given on the command line (`--csv FILE`, `--plot FILE.svg`,
//! `--bode FILE.svg`, `flutter --plot DIR`, `run --out DIR`), checked before
//! anything is computed or written.
//!
//! The rule (README "Commands"): flexdyn creates at most one missing
//! folder around an output, besides a folder output itself: a file's
//! folder (`--plot new/x.svg` when `.` exists), or a folder output and its
//! parent (`--out target/ci-out/maewing2` when `target` exists). Anything
//! above must exist: `--plot /nonexistent/dir/x.svg` is an error, never a
//! `mkdir -p` from the filesystem root.

use crate::Error;
use std::path::Path;

fn shown(p: &Path) -> String {
    crate::fmt::printable(&p.display().to_string(), 200)
}

/// The folder a relative or absolute path lives in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// `folder` exists, or may be created because its own parent exists.
fn creatable(option: &str, output: &Path, folder: &Path) -> Result<(), Error> {
    if folder.is_dir() {
        return Ok(());
    }
    if folder.exists() {
        return Err(Error::usage(format!(
            "{option} {}: {} exists and is not a folder",
            shown(output),
            shown(folder)
        )));
    }
    let above = parent_of(folder);
    if !above.is_dir() {
        return Err(Error::usage(format!(
            "{option} {}: the folder {} does not exist (flexdyn creates at most one missing \
             folder for an output; create the rest first)",
            shown(output),
            shown(above)
        )));
    }
    Ok(())
}

/// `option PATH` names a file to write: it must not be a folder, and its
/// folder must exist or be creatable (its parent exists).
pub fn file_output(option: &str, path: &Path) -> Result<(), Error> {
    if path.as_os_str().is_empty() {
        return Err(Error::usage(format!("{option}: give a file name")));
    }
    if path.is_dir() {
        return Err(Error::usage(format!(
            "{option} {}: is a folder; give a file name",
            shown(path)
        )));
    }
    creatable(option, path, parent_of(path))
}

/// `option DIR` names a folder to write into: it may exist, or be created
/// with its parent if that is missing (the grandparent must exist).
pub fn dir_output(option: &str, dir: &Path) -> Result<(), Error> {
    if dir.as_os_str().is_empty() {
        return Err(Error::usage(format!("{option}: give a folder")));
    }
    if dir.is_dir() {
        return Ok(());
    }
    if dir.exists() {
        return Err(Error::usage(format!(
            "{option} {}: exists and is not a folder",
            shown(dir)
        )));
    }
    creatable(option, dir, parent_of(dir))
}

/// Create the missing folders `check` allowed for an output in `folder`.
fn create(folder: &Path) -> Result<(), Error> {
    if !folder.is_dir() {
        std::fs::create_dir_all(folder).map_err(|e| Error::Write {
            path: shown(folder),
            message: e.to_string(),
        })?;
    }
    Ok(())
}

/// Create `dir` (and its missing parent, as [`dir_output`] allows).
pub fn make_dir(option: &str, dir: &Path) -> Result<(), Error> {
    dir_output(option, dir)?;
    create(dir)
}

/// Create the missing parent of folder output `dir` (as [`dir_output`]
/// allows), not `dir` itself.
pub fn make_parent(option: &str, dir: &Path) -> Result<(), Error> {
    dir_output(option, dir)?;
    create(parent_of(dir))
}

/// Write a text file checked by [`file_output`] (its folder created if
/// missing).
pub fn write_file(option: &str, path: &Path, text: &str) -> Result<(), Error> {
    file_output(option, path)?;
    create(parent_of(path))?;
    std::fs::write(path, text).map_err(|e| Error::Write {
        path: shown(path),
        message: e.to_string(),
    })
}
