//! The command-line interface (thin: parse arguments, call the library,
//! print). `--json` prints exactly one JSON document on stdout; errors go to
//! stderr with exit code 1.

use crate::model::ModelKind;
use crate::study;
use crate::vehicle::Vehicle;
use crate::Error;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

mod aero;
mod analyze;
mod csv_out;
mod export;
mod gust;
mod optimize;
mod paths;
mod response;
mod run;
mod sensitivity;
mod serve;
mod tf;
mod trim;

#[cfg(test)]
mod tests {
    #[test]
    fn lists_split_at_top_level_commas_only() {
        assert_eq!(
            super::split_list("a.zeta, A[q,alpha],residue(q_cb,delta_4,aeroelastic_1),,"),
            vec![
                "a.zeta",
                "A[q,alpha]",
                "residue(q_cb,delta_4,aeroelastic_1)"
            ]
        );
    }
}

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
        /// Aircraft file(s) (TOML or JSON); several give one column group per aircraft
        /// (and a JSON array of documents).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Model(s): rigid, elastic, sea or all (comma-separated).
        #[arg(long, default_value = "all")]
        model: String,
        /// Flight speed, in the file's speed unit, or in knots with a `kt` suffix (e.g. `50kt`).
        #[arg(long)]
        speed: Option<String>,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
        /// Write the poles as CSV (one row per aircraft, model and pole).
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// List the parameter registry: every differentiable input with value and unit.
    Params {
        file: PathBuf,
        #[arg(long)]
        json: bool,
        /// Write the registry as CSV (name, value, unit).
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Export a model's A, B, C, D with state, input and output names and units.
    Export {
        /// Aircraft file (TOML or JSON).
        file: PathBuf,
        /// Model: rigid, elastic or sea.
        #[arg(long, default_value = "elastic")]
        model: String,
        /// Flight speed, in the file's speed unit, or in knots with a `kt` suffix.
        #[arg(long)]
        speed: Option<String>,
        /// json, csv, mat (MATLAB Level-5 MAT-file) or python (python-control module).
        #[arg(long)]
        format: export::Format,
        /// Output file (default: stdout; required for mat).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Exact derivatives of outputs (poles, residues, zeros, flutter speed, KS, ...) w.r.t. every parameter.
    Sensitivity(sensitivity::SensitivityArgs),
    /// Flutter and divergence speeds by a speed sweep of the fully elastic model (and the rigid one).
    Flutter {
        /// Aircraft file (TOML or JSON).
        file: PathBuf,
        /// First speed of the sweep (in --unit).
        #[arg(long, default_value_t = 30.0)]
        from: f64,
        /// Last speed of the sweep (in --unit).
        #[arg(long, default_value_t = 160.0)]
        to: f64,
        /// Speed step (in --unit); weak tracking steps are bisected further.
        #[arg(long, default_value_t = 0.5)]
        step: f64,
        /// Speed unit of --from/--to/--step and of the output: kt or fps.
        #[arg(long, default_value = "kt")]
        unit: String,
        /// `grid`: every --step; `continuation`: adaptive steps from --step
        /// (the locus at the accepted speeds only).
        #[arg(long, default_value = "grid")]
        method: String,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
        /// Write the tracked branches (speed, branch, re, im, wn, zeta) as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write root_locus.svg, v_g.svg and v_f.svg into this folder.
        #[arg(long)]
        plot: Option<PathBuf>,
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
        /// Print CSV: mode, input, output, re, im, magnitude, controllability, observability.
        #[arg(long)]
        csv: bool,
    },
    /// Transfer function of one input-output pair: poles, transmission zeros, gain, factored form.
    Tf {
        /// Aircraft file (TOML or JSON).
        file: PathBuf,
        /// Output name, e.g. `theta` or `q_cb`.
        #[arg(long)]
        output: String,
        /// Input name, e.g. `delta_4`.
        #[arg(long)]
        input: String,
        /// Model(s): rigid, elastic, sea or all (comma-separated).
        #[arg(long, default_value = "all")]
        model: String,
        /// Flight speed, in the file's speed unit, or in knots with a `kt` suffix.
        #[arg(long)]
        speed: Option<String>,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
        /// Write the zeros and poles as CSV (one row per root and model).
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Minimum-drag trim flap schedule: alpha and flap deflections (within limits) that trim level flight at each speed.
    Trim {
        /// Aircraft file (TOML or JSON).
        file: PathBuf,
        /// Speed range FROM..TO with an optional unit suffix (e.g. `50kt..100kt`).
        #[arg(long)]
        speeds: String,
        /// Number of speeds, both ends included.
        #[arg(long, default_value_t = 6)]
        points: usize,
        /// Model: sea (static-elastic, default), elastic (same static equilibrium) or rigid.
        #[arg(long, default_value = "sea")]
        model: String,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
    },
    /// Step or impulse responses of several models to one control deflection (paper Figures 4, 12, 14-17).
    Response(Box<ResponseArgs>),
    /// Gust loads: 1-cos gust peaks over gradient distances, RMS and zero-crossing rates in turbulence, PSDs.
    Gust(Box<gust::GustArgs>),
    /// JSON-lines evaluation server on stdin/stdout: values and exact Jacobians for external optimizers.
    Serve(serve::ServeArgs),
    /// Derivatives from the geometry (vortex lattice / strip theory), beside the file's tables.
    Aero {
        /// Aircraft file with a `[geometry]` section.
        file: PathBuf,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
        /// Write a complete aircraft file with the derived tables.
        #[arg(long)]
        write: Option<PathBuf>,
        /// Write planform.svg and the spanwise loading charts into this folder.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Run a study file and write `out/<study>/report.md` and results.json.
    Run {
        /// Study file (TOML).
        study: PathBuf,
        /// Output folder (default: `out/<study name>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the results document as JSON instead of the report.
        #[arg(long)]
        json: bool,
    },
    /// Run a study's `[optimize]` section: progress, history, charts, final aircraft file.
    Optimize {
        /// Study file (TOML) with an `[optimize]` section.
        study: PathBuf,
        /// Output folder (default: `out/<study name>`); holds the checkpoint.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON document (status, objective, variables, constraints, KKT).
        #[arg(long)]
        json: bool,
        /// Continue from the output folder's optimize_checkpoint.json.
        #[arg(long)]
        resume: bool,
    },
}

/// Arguments of `flexdyn response`.
#[derive(Debug, clap::Args)]
pub struct ResponseArgs {
    /// Aircraft file (TOML or JSON).
    pub file: PathBuf,
    /// Control input, e.g. `delta_3`, or the vertical gust `w_gust` (not
    /// needed with --input-csv).
    #[arg(long)]
    pub input: Option<String>,
    /// Outputs, comma-separated (e.g. `q_cb,q`).
    #[arg(long, default_value = "q_cb")]
    pub outputs: String,
    /// Model(s): rigid, elastic, sea or all (comma-separated).
    #[arg(long, default_value = "all")]
    pub models: String,
    /// Deflection in degrees (default -1, as in the paper's figures).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "deflection_rad")]
    pub deflection_deg: Option<f64>,
    /// Deflection in radians.
    #[arg(long, allow_hyphen_values = true)]
    pub deflection_rad: Option<f64>,
    /// Gust velocity of a `--input w_gust` step or impulse, positive
    /// upward: in the file's speed unit, or with a unit (`3ft/s`, `1m/s`,
    /// `2kt`); default 1 in the file's speed unit.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["deflection_deg", "deflection_rad"])]
    pub gust: Option<String>,
    /// End time (s); default 5, or the last time of --input-csv.
    #[arg(long)]
    pub t_end: Option<f64>,
    /// Simulation time step (s), exact zero-order hold.
    #[arg(long, default_value_t = 0.001)]
    pub dt: f64,
    /// step or impulse.
    #[arg(long, default_value = "step")]
    pub kind: String,
    /// Input history CSV: header `t,<input>,...`, values in rad, held between rows.
    #[arg(long)]
    pub input_csv: Option<PathBuf>,
    /// Flight speed, in the file's speed unit, or in knots with a `kt` suffix.
    #[arg(long)]
    pub speed: Option<String>,
    /// Print one JSON document.
    #[arg(long)]
    pub json: bool,
    /// Write the stored samples (model, t, outputs; state units) as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the models' responses on one chart (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write Bode magnitude (this file) and phase (`<stem>_phase.svg`) charts.
    #[arg(long)]
    pub bode: Option<PathBuf>,
    /// Output of the Bode charts (default: the first of --outputs).
    #[arg(long)]
    pub output: Option<String>,
    /// Lowest Bode frequency (rad/s).
    #[arg(long, default_value_t = 0.1)]
    pub wmin: f64,
    /// Highest Bode frequency (rad/s).
    #[arg(long, default_value_t = 1000.0)]
    pub wmax: f64,
}

/// Parse `--speed`: a number in file units, or with a unit suffix
/// (`60kt`, `30m/s`, `100fps`); checked for plausibility.
pub fn parse_speed(s: &str, v: &Vehicle<f64>) -> Result<f64, Error> {
    study::speed_unit::parse_speed(s, v)
}

/// Split a comma-separated command-line list at top-level commas (not
/// inside `[..]` or `(..)`, as in `A[q,alpha]`), dropping empty items.
pub(crate) fn split_list(s: &str) -> Vec<String> {
    crate::evaluate::split_top_level(s)
}

/// Parse one model kind.
pub(crate) fn parse_kind(s: &str) -> Result<ModelKind, Error> {
    Ok(s.parse::<ModelKind>()?)
}

/// Parse a comma-separated model list.
pub fn parse_models(s: &str) -> Result<Vec<ModelKind>, Error> {
    study::parse_kinds(&split_list(s))
}

pub(crate) fn print_json<T: serde::Serialize>(doc: &T) -> Result<(), Error> {
    let s = serde_json::to_string_pretty(doc)
        .map_err(|e| Error::usage(format!("JSON encoding failed: {e}")))?;
    emit(&format!("{s}\n"));
    Ok(())
}

/// Write to stdout; a closed pipe (`flexdyn ... | head`) is not an error.
/// Inside [`run_captured`] the text is collected instead.
pub fn emit(text: &str) {
    use std::io::Write;
    if CAPTURE.with(|c| c.borrow_mut().as_mut().map(|b| b.push_str(text)).is_some()) {
        return;
    }
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}

thread_local! {
    static CAPTURE: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// [`run`] with stdout collected and returned (in-process tests and the
/// fuzz campaign; stderr notes still go to stderr).
pub fn run_captured(cli: Cli) -> (Result<(), Error>, String) {
    CAPTURE.with(|c| *c.borrow_mut() = Some(String::new()));
    let r = run(cli);
    let out = CAPTURE.with(|c| c.borrow_mut().take()).unwrap_or_default();
    (r, out)
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Analyze {
            files,
            model,
            speed,
            json,
            csv,
        } => analyze::run(&files, &model, speed.as_deref(), json, csv.as_deref()),
        Command::Export {
            file,
            model,
            speed,
            format,
            out,
        } => export::run(&file, &model, speed.as_deref(), format, out.as_deref()),
        Command::Params { file, json, csv } => {
            let ac = crate::Aircraft::load(&file)?;
            let v = ac.vehicle();
            if let Some(p) = &csv {
                csv_out::write(p, &csv_out::params_csv(v))?;
            }
            let params = ac.parameters();
            if json {
                let list: Vec<serde_json::Value> = params
                    .iter()
                    .map(|p| serde_json::json!({"name": p.name, "value": p.value, "unit": p.unit}))
                    .collect();
                print_json(
                    &serde_json::json!({"aircraft": v.name, "units": v.units.name(), "params": list}),
                )
            } else {
                let t = study::Table {
                    header: vec!["Parameter".into(), "Value".into(), "Unit".into()],
                    rows: params
                        .iter()
                        .map(|p| vec![p.name.clone(), format!("{}", p.value), p.unit.clone()])
                        .collect(),
                };
                emit(&format!(
                    "{}: {} parameters\n{}\n",
                    v.name,
                    params.len(),
                    t.to_text()
                ));
                Ok(())
            }
        }
        Command::Sensitivity(args) => sensitivity::run(&args),
        Command::Serve(args) => serve::run(&args),
        Command::Flutter {
            file,
            from,
            to,
            step,
            unit,
            method,
            json,
            csv,
            plot,
        } => {
            if let Some(path) = &csv {
                paths::file_output("--csv", path)?;
            }
            if let Some(dir) = &plot {
                paths::dir_output("--plot", dir)?;
            }
            let v = crate::load(&file)?;
            let unit: study::flutter::SpeedUnit = unit.parse()?;
            let method = method.parse()?;
            let doc = flutter_with_progress(&v, (from, to, step), unit, method, !json)?;
            crate::finite::check("flutter", &doc, Some(&v))?;
            if let Some(path) = &csv {
                paths::write_file("--csv", path, &doc.branches_csv())?;
            }
            if let Some(dir) = &plot {
                for p in doc.write_plots(dir)? {
                    if !json {
                        eprintln!("wrote {}", p.display());
                    }
                }
            }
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
            csv,
        } => {
            let v = crate::load(&file)?;
            let kind = parse_kind(&model)?;
            let speed = speed.map(|s| parse_speed(&s, &v)).transpose()?;
            let inputs = split_list(&inputs);
            if inputs.is_empty() {
                return Err(Error::usage("--inputs: give at least one input name"));
            }
            let doc = study::residues_doc(&v, kind, speed, &output, &inputs)?;
            crate::finite::check("residues", &doc, Some(&v))?;
            if json {
                print_json(&doc)
            } else if csv {
                let header = [
                    "mode",
                    "input",
                    "output",
                    "re",
                    "im",
                    "magnitude",
                    "controllability",
                    "observability",
                ]
                .map(String::from)
                .to_vec();
                let rows = doc
                    .residues
                    .iter()
                    .map(|r| {
                        vec![
                            r.mode.clone(),
                            r.input.clone(),
                            r.output.clone(),
                            format!("{:e}", r.re),
                            format!("{:e}", r.im),
                            format!("{:e}", r.magnitude),
                            format!("{:e}", r.controllability),
                            format!("{:e}", r.observability),
                        ]
                    })
                    .collect();
                emit(&study::Table { header, rows }.to_csv());
                Ok(())
            } else {
                emit(&doc.to_text());
                Ok(())
            }
        }
        Command::Tf {
            file,
            output,
            input,
            model,
            speed,
            json,
            csv,
        } => tf::tf(&file, &output, &input, &model, speed, json, csv.as_deref()),
        Command::Response(args) => response::response(*args),
        Command::Gust(args) => gust::run(&args),
        Command::Trim {
            file,
            speeds,
            points,
            model,
            json,
        } => trim::run(&file, &speeds, points, &model, json),
        Command::Aero {
            file,
            json,
            write,
            plot,
        } => aero::run(&file, json, write.as_deref(), plot.as_deref()),
        Command::Run {
            study: path,
            out,
            json,
        } => run::run(&path, out, json),
        Command::Optimize {
            study,
            out,
            json,
            resume,
        } => optimize::run(&study, out, json, resume),
    }
}

/// The flutter sweep, with a progress bar on stderr when it is a terminal.
fn flutter_with_progress(
    v: &Vehicle<f64>,
    (from, to, step): (f64, f64, f64),
    unit: study::flutter::SpeedUnit,
    method: crate::analysis::flutter::Method,
    show: bool,
) -> Result<study::flutter::FlutterDoc, Error> {
    use std::io::IsTerminal;
    let bar = (show && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template("flutter sweep {bar:40} {pos}/{len} speeds")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut progress = |k: usize, n: usize| {
        if let Some(b) = &bar {
            b.set_length(n as u64);
            b.set_position(k as u64 + 1);
        }
    };
    let doc = study::flutter::flutter_doc_with(v, from, to, step, unit, method, &mut progress);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    doc
}
