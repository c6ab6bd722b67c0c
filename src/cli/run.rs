//! `flexdyn run`: a study file into `out/<study>/` (or `--out DIR`),
//! written atomically (`study::output`).

use super::paths::make_dir;
use super::{emit, print_json};
use crate::{study, Error};
use std::path::{Path, PathBuf};

pub fn run(path: &Path, out: Option<PathBuf>, json: bool) -> Result<(), Error> {
    if let Some(dir) = &out {
        super::paths::dir_output("--out", dir)?;
    }
    let s = study::load(path)?;
    let (results, report) = study::run(&s)?;
    let dir = match out {
        Some(d) => d,
        None => {
            // the default: out/<name> in the working directory (the name is
            // a plain file name, checked on load)
            make_dir("out", Path::new("out"))?;
            PathBuf::from("out").join(&s.study.name)
        }
    };
    super::paths::make_parent("--out", &dir)?;
    study::write_outputs(&dir, &results, &report)?;
    if json {
        print_json(&results)
    } else {
        emit(&report);
        eprintln!(
            "wrote {}/report.md and {}/results.json",
            dir.display(),
            dir.display()
        );
        Ok(())
    }
}
