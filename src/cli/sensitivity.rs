//! `flexdyn sensitivity`: exact derivatives of outputs on the evaluation
//! path, ranked by normalized sensitivity.

use super::{emit, parse_kind, print_json, split_list};
use crate::evaluate::sensitivity::{jacobian_with, OutputSensitivity};
use crate::evaluate::SpeedRange;
use crate::model::ModelKind;
use crate::study;
use crate::vehicle::Vehicle;
use crate::Error;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct SensitivityArgs {
    /// Aircraft file (TOML or JSON).
    pub file: PathBuf,
    /// Comma-separated outputs, e.g. short_period.zeta,residue(q_cb,delta_4,aeroelastic_1),flutter.speed.
    #[arg(long)]
    pub of: String,
    /// Model: rigid, elastic or sea.
    #[arg(long, default_value = "elastic")]
    pub model: String,
    /// Speed range for sweep outputs (flutter.speed, divergence.speed, ks_damping), e.g. 30kt..150kt.
    #[arg(long)]
    pub range: Option<String>,
    /// Only these parameters (comma-separated registry names); default all.
    #[arg(long)]
    pub params: Option<String>,
    /// Show the N largest normalized sensitivities per output.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    #[arg(long)]
    pub json: bool,
    /// Print CSV (output, param, value, derivative, normalized).
    #[arg(long)]
    pub csv: bool,
    /// Write a tornado chart (SVG) of the first output's top sensitivities.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn run(args: &SensitivityArgs) -> Result<(), Error> {
    if let Some(p) = &args.plot {
        super::paths::file_output("--plot", p)?;
    }
    let v = crate::load(&args.file)?;
    let kind = parse_kind(&args.model)?;
    let outputs = split_list(&args.of);
    if outputs.is_empty() {
        return Err(Error::usage(
            "--of: give at least one output, e.g. short_period.zeta",
        ));
    }
    let range = args
        .range
        .as_deref()
        .map(|r| SpeedRange::parse(r, v.units))
        .transpose()?;
    let plist = args.params.as_deref().map(split_list);
    let jac = jacobian_with(&v, kind, &outputs, plist.as_deref(), range.as_ref())?;
    let ranked = jac.ranked();
    crate::finite::check("sensitivity", &ranked, Some(&v))?;
    if let (Some(path), Some(first)) = (&args.plot, ranked.first()) {
        tornado(path, first, kind, args.top)?;
    }
    if args.json {
        return print_json(&serde_json::json!({
            "aircraft": v.name,
            "model": kind,
            "units": v.units.name(),
            "speed": v.flight.speed,
            "speed_unit": v.units.speed(),
            "density": v.density(),
            "range": range.as_ref().map(|r| &r.text),
            "outputs": ranked,
        }));
    }
    if args.csv {
        emit(&csv(&ranked));
        return Ok(());
    }
    emit(&text(&v, kind, &ranked, args.top));
    Ok(())
}

fn tornado(
    path: &std::path::Path,
    first: &OutputSensitivity,
    kind: ModelKind,
    top: usize,
) -> Result<(), Error> {
    let rows: Vec<_> = first.sensitivities.iter().take(top.max(1)).collect();
    let labels: Vec<String> = rows.iter().map(|e| e.param.clone()).collect();
    let values: Vec<f64> = rows.iter().map(|e| e.normalized).collect();
    let title = format!(
        "{}: normalized sensitivity, {} model",
        first.name,
        kind.name()
    );
    let axes = crate::report::plot::Axes::new(&title, "(p / y) dy/dp", "parameter");
    let svg = crate::report::plot::tornado(&axes, &labels, &values)
        .map_err(|e| Error::usage(format!("plot: {e}")))?;
    crate::report::plot::write_svg(path, &svg).map_err(|e| Error::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn csv(ranked: &[OutputSensitivity]) -> String {
    let mut rows = Vec::new();
    for o in ranked {
        for e in &o.sensitivities {
            rows.push(vec![
                o.name.clone(),
                e.param.clone(),
                format!("{}", e.value),
                format!("{:e}", e.derivative),
                format!("{:e}", e.normalized),
            ]);
        }
    }
    let header = ["output", "param", "value", "derivative", "normalized"]
        .map(String::from)
        .to_vec();
    study::Table { header, rows }.to_csv()
}

fn text(v: &Vehicle<f64>, kind: ModelKind, ranked: &[OutputSensitivity], top: usize) -> String {
    let mut s = String::new();
    for o in ranked {
        s.push_str(&format!(
            "{} = {:.6} ({} model, V = {} {}); top {} of {} parameters by |(p/y) dy/dp|\n",
            o.name,
            o.value,
            kind.name(),
            v.flight.speed,
            v.units.speed(),
            top.min(o.sensitivities.len()),
            o.sensitivities.len()
        ));
        let header = ["Parameter", "Value", "dy/dp", "(p/y) dy/dp"]
            .map(String::from)
            .to_vec();
        let rows = study::sensitivity::rows(&o.sensitivities, top);
        s.push_str(&study::Table { header, rows }.to_text());
        s.push_str("\n\n");
    }
    s
}
