//! A JSON file checkpoint for argmin's `Executor` (argmin 0.11 defines the
//! [`Checkpoint`] trait; the file backend lives in a separate crate, so this
//! one is ours). The file holds `{"solver": .., "state": ..}` and is written
//! to a temporary file first and then renamed, so an interrupted write never
//! leaves a truncated checkpoint.

use argmin::core::checkpointing::{Checkpoint, CheckpointingFrequency};
use argmin::core::Error;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct JsonCheckpoint {
    pub path: PathBuf,
    pub frequency: CheckpointingFrequency,
    /// When false, [`Checkpoint::load`] ignores an existing file (a fresh run
    /// that overwrites it); when true, the `Executor` resumes from it.
    pub resume: bool,
}

#[derive(Serialize)]
struct Out<'a, S, I> {
    solver: &'a S,
    state: &'a I,
}

#[derive(Deserialize)]
struct In<S, I> {
    solver: S,
    state: I,
}

impl JsonCheckpoint {
    pub fn new(path: impl Into<PathBuf>, frequency: CheckpointingFrequency, resume: bool) -> Self {
        JsonCheckpoint {
            path: path.into(),
            frequency,
            resume,
        }
    }

    /// Reads a checkpoint file; `Ok(None)` when it does not exist.
    pub fn read<S: DeserializeOwned, I: DeserializeOwned>(
        path: &Path,
    ) -> Result<Option<(S, I)>, String> {
        if !path.exists() {
            return Ok(None);
        }
        let text = crate::vehicle::input::read_bounded(
            path,
            crate::vehicle::input::FILE_LIMIT,
            "checkpoint files",
        )
        .map_err(|e| e.to_string())?;
        let v: In<S, I> =
            serde_json::from_str(&text).map_err(|e| format!("not a valid checkpoint: {e}"))?;
        Ok(Some((v.solver, v.state)))
    }
}

impl<S: Serialize + DeserializeOwned, I: Serialize + DeserializeOwned> Checkpoint<S, I>
    for JsonCheckpoint
{
    fn save(&self, solver: &S, state: &I) -> Result<(), Error> {
        let text = serde_json::to_string(&Out { solver, state })?;
        let tmp = self.path.with_extension("tmp");
        if let Some(dir) = self.path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, &self.path)?;
        Ok(())
    }

    fn load(&self) -> Result<Option<(S, I)>, Error> {
        if !self.resume {
            return Ok(None);
        }
        JsonCheckpoint::read(&self.path)
            .map_err(|m| Error::msg(format!("checkpoint {}: {m}", self.path.display())))
    }

    fn frequency(&self) -> CheckpointingFrequency {
        self.frequency
    }
}
