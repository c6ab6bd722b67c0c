//! `flexdyn run`: a study file into `out/<study>/` (or `--out DIR`),
//! written atomically (`study::output`).

use super::paths::make_dir;
use super::{emit, print_json};
use crate::{Error, Study};
use std::path::{Path, PathBuf};

pub fn run(path: &Path, out: Option<PathBuf>, json: bool) -> Result<(), Error> {
    if let Some(dir) = &out {
        super::paths::dir_output("--out", dir)?;
    }
    let s = Study::load(path)?;
    let outcome = s.run()?;
    let dir = match out {
        Some(d) => d,
        None => {
            // the default: out/<name> in the working directory (the name is
            // a plain file name, checked on load)
            make_dir("out", Path::new("out"))?;
            PathBuf::from("out").join(&s.loaded().study.name)
        }
    };
    super::paths::make_parent("--out", &dir)?;
    outcome.write(&dir)?;
    if json {
        print_json(&outcome.results)
    } else {
        emit(&outcome.report);
        eprintln!(
            "wrote {}/report.md and {}/results.json",
            dir.display(),
            dir.display()
        );
        Ok(())
    }
}
