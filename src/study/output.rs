//! Writing a study's outputs atomically: everything goes into a temporary
//! sibling folder `.<name>.tmp-<pid>`, which then replaces `<name>` by
//! rename. A run interrupted at any point (Ctrl-C, a kill, a full disk)
//! leaves the previous output as it was; files of an earlier run that this
//! run does not write disappear with the old folder.
//!
//! No signal handler is needed for that: SIGINT's default action stops the
//! process, and until the final rename every write went to the temporary
//! folder. The one window is between the two renames (old folder to
//! `.<name>.old-<pid>`, new folder to `<name>`, microseconds): an interrupt
//! there leaves the previous output complete in `.<name>.old-<pid>`, and
//! the next run puts it back before anything else. Leftover temporary
//! folders are removed by the next run.
//!
//! A folder is only replaced if flexdyn wrote it (it holds the marker file
//! [`MARKER`]) or it is empty: `--out ~/Documents` is refused, never
//! emptied.

use super::StudyResults;
use crate::Error;
use std::path::{Path, PathBuf};

/// Marker file in every study output folder.
pub const MARKER: &str = ".flexdyn-study";

fn werr(p: &Path, e: impl std::fmt::Display) -> Error {
    Error::Write {
        path: crate::fmt::printable(&p.display().to_string(), 200),
        message: e.to_string(),
    }
}

/// The folder `dir` lives in and its last component.
fn split(dir: &Path) -> Result<(PathBuf, String), Error> {
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| *n != "." && *n != "..")
        .ok_or_else(|| {
            crate::study::invalid(format!(
                "output folder `{}` must end in a folder name (not `.`, `..` or `/`)",
                crate::fmt::printable(&dir.display().to_string(), 200)
            ))
        })?;
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name.to_string()))
}

/// Put back a previous output left in `.<name>.old-*` by an interrupted
/// swap, and remove leftover temporary folders of `name`.
fn recover(parent: &Path, name: &str, dir: &Path) -> Result<(), Error> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(());
    };
    let tmp = format!(".{name}.tmp-");
    let old = format!(".{name}.old-");
    let mut olds = Vec::new();
    for e in entries.flatten() {
        let fname = e.file_name().to_string_lossy().to_string();
        if fname.starts_with(&tmp) {
            std::fs::remove_dir_all(e.path()).map_err(|x| werr(&e.path(), x))?;
        } else if fname.starts_with(&old) {
            olds.push(e.path());
        }
    }
    for o in olds {
        if !dir.exists() {
            std::fs::rename(&o, dir).map_err(|x| werr(&o, x))?;
        } else {
            std::fs::remove_dir_all(&o).map_err(|x| werr(&o, x))?;
        }
    }
    Ok(())
}

/// Whether `dir` may be replaced: missing, empty, or written by flexdyn.
fn replaceable(dir: &Path) -> Result<(), Error> {
    if !dir.exists() {
        return Ok(());
    }
    if !dir.is_dir() {
        return Err(werr(dir, "exists and is not a folder"));
    }
    let empty = std::fs::read_dir(dir)
        .map_err(|e| werr(dir, e))?
        .next()
        .is_none();
    if empty || dir.join(MARKER).is_file() {
        Ok(())
    } else {
        Err(werr(
            dir,
            format!(
                "refusing to replace this folder: flexdyn did not write it (no {MARKER} file); \
                 choose a new or empty folder"
            ),
        ))
    }
}

/// Write every file of the results into `dir` (which exists and is empty).
/// `stop_after` (tests only) returns after that many stages, as a kill
/// there would.
fn write_all(
    dir: &Path,
    results: &StudyResults,
    report: &str,
    stop_after: Option<usize>,
) -> Result<bool, Error> {
    let mut stage = 0usize;
    let mut next = || {
        stage += 1;
        stop_after.is_some_and(|n| stage > n)
    };
    if next() {
        return Ok(false);
    }
    let rp = dir.join("report.md");
    std::fs::write(&rp, report).map_err(|e| werr(&rp, e))?;
    if next() {
        return Ok(false);
    }
    let jp = dir.join("results.json");
    let json = serde_json::to_string_pretty(&results.for_json()).map_err(|e| werr(&jp, e))?;
    std::fs::write(&jp, json).map_err(|e| werr(&jp, e))?;
    if let Some(f) = &results.flutter {
        if next() {
            return Ok(false);
        }
        f.write_plots(dir)?;
    }
    if let Some(sv) = &results.sensitivity {
        if next() {
            return Ok(false);
        }
        sv.write_plots(dir)?;
    }
    for r in &results.response {
        if next() {
            return Ok(false);
        }
        r.write_plots(dir)?;
    }
    if let Some(o) = &results.optimize {
        if next() {
            return Ok(false);
        }
        o.write_files(dir)?;
    }
    if let Some(t) = &results.trim {
        if next() {
            return Ok(false);
        }
        t.write_plots(dir)?;
    }
    if let Some(b) = &results.blend {
        if next() {
            return Ok(false);
        }
        b.write_plots(dir)?;
    }
    if let Some(r) = &results.residues {
        if next() {
            return Ok(false);
        }
        let path = dir.join(super::residues::RESIDUE_CHART);
        std::fs::write(&path, r.chart()?).map_err(|e| werr(&path, e))?;
    }
    if next() {
        return Ok(false);
    }
    let mp = dir.join(MARKER);
    std::fs::write(&mp, format!("flexdyn {}\n", env!("CARGO_PKG_VERSION")))
        .map_err(|e| werr(&mp, e))?;
    Ok(true)
}

/// Write the report and results of a study into `dir`, atomically (module
/// docs). The folder containing `dir` must exist.
pub fn write_outputs(dir: &Path, results: &StudyResults, report: &str) -> Result<(), Error> {
    write_outputs_stopping(dir, results, report, None)
}

/// [`write_outputs`] stopped after `stages` write stages without cleaning
/// up, as a kill at that point would: for crash-consistency tests.
#[doc(hidden)]
pub fn write_outputs_stopping(
    dir: &Path,
    results: &StudyResults,
    report: &str,
    stop_after: Option<usize>,
) -> Result<(), Error> {
    crate::finite::check("study results", results, None)?;
    let (parent, name) = split(dir)?;
    if !parent.is_dir() {
        return Err(werr(&parent, "the folder does not exist"));
    }
    recover(&parent, &name, dir)?;
    replaceable(dir)?;
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::create_dir(&tmp).map_err(|e| werr(&tmp, e))?;
    match write_all(&tmp, results, report, stop_after) {
        Ok(true) => {}
        Ok(false) => return Ok(()), // "killed": the temporary folder stays
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(e);
        }
    }
    if dir.exists() {
        let old = parent.join(format!(".{name}.old-{}", std::process::id()));
        std::fs::rename(dir, &old).map_err(|e| werr(dir, e))?;
        if let Err(e) = std::fs::rename(&tmp, dir) {
            let _ = std::fs::rename(&old, dir);
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(werr(dir, e));
        }
        std::fs::remove_dir_all(&old).map_err(|e| werr(&old, e))?;
    } else {
        std::fs::rename(&tmp, dir).map_err(|e| werr(dir, e))?;
    }
    Ok(())
}

/// Make `dir` ready to receive files while a run is going on (the
/// optimizer's checkpoint): created with the [`MARKER`] when missing, left
/// as it is when flexdyn wrote it; refused otherwise. The final
/// [`write_outputs`] replaces it as usual.
pub fn prepare_live_dir(dir: &Path) -> Result<(), Error> {
    let (parent, name) = split(dir)?;
    if !parent.is_dir() {
        return Err(werr(&parent, "the folder does not exist"));
    }
    recover(&parent, &name, dir)?;
    replaceable(dir)?;
    std::fs::create_dir_all(dir).map_err(|e| werr(dir, e))?;
    let mp = dir.join(MARKER);
    if !mp.is_file() {
        std::fs::write(&mp, format!("flexdyn {}\n", env!("CARGO_PKG_VERSION")))
            .map_err(|e| werr(&mp, e))?;
    }
    Ok(())
}

/// The rule for names that become file or folder names (study `name`,
/// `[[response]].name`).
pub const FILE_NAME_RULE: &str = "a plain file name: 1-64 characters, ASCII letters, digits, `.`, \
     `_` or `-`, starting with a letter or digit (no `/`, `\\`, spaces, `.` or `..`)";

/// Check a name against [`FILE_NAME_RULE`].
pub fn check_file_name(name: &str) -> Result<(), String> {
    let ok = (1..=64).contains(&name.len())
        && name.starts_with(|c: char| c.is_ascii_alphanumeric())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "`{}` is not allowed: expected {FILE_NAME_RULE}",
            crate::fmt::printable(name, 80)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::check_file_name;

    #[test]
    fn only_plain_names() {
        for ok in ["maewing1", "fig4_q_cb_delta_3", "a.b-c", "X", "1st"] {
            assert!(check_file_name(ok).is_ok(), "{ok}");
        }
        for bad in [
            "",
            ".",
            "..",
            "../../tmp/x",
            "/abs",
            "/../../../../X",
            "a/b",
            "a\\b",
            "a b",
            ".hidden",
            "-rf",
            "é",
            "a\u{1b}",
            &"x".repeat(65),
        ] {
            assert!(check_file_name(bad).is_err(), "{bad}");
        }
    }
}
