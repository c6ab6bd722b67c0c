//! The command-line interface (thin: parse arguments, call the library,
//! print). `--json` prints exactly one JSON document on stdout; errors go to
//! stderr with exit code 1.

use crate::model::ModelKind;
use crate::study;
use crate::vehicle::{self, Vehicle};
use crate::Error;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "flexdyn",
    version,
    about = "Flight dynamics and aeroelastic stability of flexible aircraft (mean-axis method, AIAA 2018-3425)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Poles of the rigid, fully elastic and SEA models, and the rigid vs SEA derivatives.
    Analyze {
        /// Aircraft file (TOML or JSON).
        file: PathBuf,
        /// Model(s): rigid, elastic, sea or all (comma-separated).
        #[arg(long, default_value = "all")]
        model: String,
        /// Flight speed, in the file's speed unit, or in knots with a `kt` suffix (e.g. `50kt`).
        #[arg(long)]
        speed: Option<String>,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
    },
    /// Impulse residues of one output from several inputs (paper Eqs. 42-46, Table 11).
    Residues {
        /// Aircraft file (TOML or JSON).
        file: PathBuf,
        /// Output name, e.g. `q` or `q_cb`.
        #[arg(long)]
        output: String,
        /// Input names, comma-separated (e.g. `delta_2,delta_3`).
        #[arg(long)]
        inputs: String,
        /// Model: rigid, elastic or sea.
        #[arg(long, default_value = "elastic")]
        model: String,
        /// Flight speed, in the file's speed unit, or in knots with a `kt` suffix.
        #[arg(long)]
        speed: Option<String>,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
    },
    /// Run a study file and write out/<study>/report.md and results.json.
    Run {
        /// Study file (TOML).
        study: PathBuf,
        /// Output folder (default: out/<study name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the results document as JSON instead of the report.
        #[arg(long)]
        json: bool,
    },
}

/// Parse `--speed`: a number in file units, or `<number>kt`.
pub fn parse_speed(s: &str, v: &Vehicle<f64>) -> Result<f64, Error> {
    let t = s.trim();
    let (num, factor) = match t.strip_suffix("kt").or_else(|| t.strip_suffix("kts")) {
        Some(n) => (n.trim(), v.units.speed_per_kt()),
        None => (t, 1.0),
    };
    let x: f64 = num.parse().map_err(|_| {
        Error::usage(format!(
            "--speed: expected a number (file units) or `<number>kt`, found `{s}`"
        ))
    })?;
    if !(x.is_finite() && x > 0.0) {
        return Err(Error::usage(format!(
            "--speed: expected a positive speed, found `{s}`"
        )));
    }
    Ok(x * factor)
}

/// Parse a comma-separated model list.
pub fn parse_models(s: &str) -> Result<Vec<ModelKind>, Error> {
    let list: Vec<String> = s
        .split(',')
        .map(|x| x.trim().to_string())
        .filter(|x| !x.is_empty())
        .collect();
    study::parse_kinds(&list)
}

fn print_json<T: serde::Serialize>(doc: &T) -> Result<(), Error> {
    let s = serde_json::to_string_pretty(doc)
        .map_err(|e| Error::usage(format!("JSON encoding failed: {e}")))?;
    emit(&format!("{s}\n"));
    Ok(())
}

/// Write to stdout; a closed pipe (`flexdyn ... | head`) is not an error.
pub fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Analyze {
            file,
            model,
            speed,
            json,
        } => {
            let v = vehicle::load(&file)?;
            let kinds = parse_models(&model)?;
            let speed = speed.map(|s| parse_speed(&s, &v)).transpose()?;
            let doc = study::analyze(&v, &kinds, |_| speed)?;
            if json {
                print_json(&doc)
            } else {
                emit(&doc.to_text());
                Ok(())
            }
        }
        Command::Residues {
            file,
            output,
            inputs,
            model,
            speed,
            json,
        } => {
            let v = vehicle::load(&file)?;
            let kind = ModelKind::parse(&model).ok_or_else(|| {
                Error::usage(format!(
                    "--model: expected rigid, elastic or sea, found `{model}`"
                ))
            })?;
            let speed = speed.map(|s| parse_speed(&s, &v)).transpose()?;
            let inputs: Vec<String> = inputs
                .split(',')
                .map(|x| x.trim().to_string())
                .filter(|x| !x.is_empty())
                .collect();
            if inputs.is_empty() {
                return Err(Error::usage("--inputs: give at least one input name"));
            }
            let doc = study::residues_doc(&v, kind, speed, &output, &inputs)?;
            if json {
                print_json(&doc)
            } else {
                emit(&doc.to_text());
                Ok(())
            }
        }
        Command::Run {
            study: path,
            out,
            json,
        } => {
            let s = study::load(&path)?;
            let (results, report) = study::run(&s)?;
            let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&s.study.name));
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
    }
}
