//! `flexdyn optimize STUDY [--json] [--resume] [--out DIR]`: the study's
//! `[optimize]` section with a progress bar (objective, violation, KKT
//! residual), written atomically into `out/<study>/` (or `--out DIR`) with
//! its checkpoint `optimize_checkpoint.json`, which `--resume` continues.

use super::paths::make_dir;
use super::{emit, print_json};
use crate::optimize::{CheckpointOptions, SqpState};
use crate::study::optimize::{optimize_study, OptimizeStudyError, RunOptions, CHECKPOINT};
use crate::{study, Error};
use argmin::core::observers::Observe;
use argmin::core::KV;
use std::path::{Path, PathBuf};

/// The progress bar: one tick per SQP iteration.
struct Progress(indicatif::ProgressBar);

impl Observe<SqpState> for Progress {
    fn observe_iter(&mut self, st: &SqpState, _kv: &KV) -> Result<(), argmin::core::Error> {
        self.0.set_position(st.iter);
        self.0.set_message(format!(
            "objective {:.6e}  violation {:.1e}  KKT {:.1e}",
            st.objective, st.violation, st.kkt.max
        ));
        Ok(())
    }
    fn observe_final(&mut self, _st: &SqpState) -> Result<(), argmin::core::Error> {
        self.0.finish_and_clear();
        Ok(())
    }
}

pub fn run(path: &Path, out: Option<PathBuf>, json: bool, resume: bool) -> Result<(), Error> {
    use std::io::IsTerminal;
    if let Some(dir) = &out {
        super::paths::dir_output("--out", dir)?;
    }
    let s = study::load(path)?;
    let dir = match out {
        Some(d) => d,
        None => {
            make_dir("out", Path::new("out"))?;
            PathBuf::from("out").join(&s.study.name)
        }
    };
    super::paths::make_parent("--out", &dir)?;
    study::output::prepare_live_dir(&dir)?;
    let cp = dir.join(CHECKPOINT);
    if resume && !cp.is_file() && !json {
        eprintln!(
            "no checkpoint {}: starting from the aircraft file's design",
            cp.display()
        );
    }
    let mut options = RunOptions {
        checkpoint: Some(CheckpointOptions::new(cp.clone()).with_resume(resume)),
        observers: Vec::new(),
    };
    if std::io::stderr().is_terminal() {
        let max = s
            .study
            .optimize
            .as_ref()
            .and_then(|o| o.max_iterations)
            .unwrap_or(100);
        let bar = indicatif::ProgressBar::new(max);
        bar.set_style(
            indicatif::ProgressStyle::with_template("optimize {bar:30} {pos}/{len} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        options.observers.push(Box::new(Progress(bar)));
    }
    let (mut results, report) = optimize_study(&s, options)?;
    if let Some(doc) = results.optimize.as_mut() {
        doc.checkpoint = crate::vehicle::input::read_bounded(
            &cp,
            crate::vehicle::input::FILE_LIMIT,
            "checkpoint files",
        )
        .ok();
    }
    study::write_outputs(&dir, &results, &report)?;
    if json {
        match &results.optimize {
            Some(doc) => print_json(&doc.to_json()),
            None => Err(OptimizeStudyError::NoResults.into()),
        }
    } else {
        emit(&report);
        eprintln!(
            "wrote {}/report.md and the optimization files",
            dir.display()
        );
        Ok(())
    }
}
