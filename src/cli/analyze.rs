//! `flexdyn analyze FILE [FILE ..]`: poles and derivatives of one or several
//! aircraft; `--csv` writes one row per pole.

use super::{emit, parse_speed, print_json};
use crate::study::{self, AnalyzeDoc, Table};
use crate::Error;
use std::path::{Path, PathBuf};

/// Poles as CSV, one row per (aircraft, model, pole): the columns are the
/// JSON fields of `models[].poles[]` plus the aircraft, model and speed.
pub fn poles_csv(docs: &[AnalyzeDoc]) -> String {
    let header = [
        "aircraft",
        "model",
        "speed",
        "speed_unit",
        "mode",
        "kind",
        "re",
        "im",
        "wn",
        "zeta",
        "frequency_hz",
        "confidence",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for d in docs {
        for m in &d.models {
            for p in &m.poles {
                rows.push(vec![
                    d.aircraft.clone(),
                    m.kind.name().to_string(),
                    format!("{:e}", m.speed),
                    d.units.speed.to_string(),
                    p.mode.clone(),
                    match p.kind {
                        crate::analysis::PoleKind::Oscillatory => "oscillatory".into(),
                        crate::analysis::PoleKind::Real => "real".into(),
                    },
                    format!("{:e}", p.re),
                    format!("{:e}", p.im),
                    format!("{:e}", p.wn),
                    format!("{:e}", p.zeta),
                    format!("{:e}", p.frequency_hz),
                    format!("{:e}", p.confidence),
                ]);
            }
        }
    }
    Table { header, rows }.to_csv()
}

/// The poles tables of several aircraft side by side: one column group per
/// aircraft (its models), one row per mode name found in any of them.
pub fn combined_poles_table(docs: &[AnalyzeDoc]) -> Table {
    let tables: Vec<Table> = docs.iter().map(AnalyzeDoc::poles_table).collect();
    let mut header = vec!["Mode".to_string()];
    let mut modes: Vec<String> = Vec::new();
    for (d, t) in docs.iter().zip(&tables) {
        header.extend(
            t.header
                .iter()
                .skip(1)
                .map(|h| format!("{}: {h}", d.aircraft)),
        );
        for r in &t.rows {
            if !modes.contains(&r[0]) {
                modes.push(r[0].clone());
            }
        }
    }
    let rows = modes
        .iter()
        .map(|mode| {
            let mut row = vec![mode.clone()];
            for t in &tables {
                let width = t.header.len() - 1;
                match t.rows.iter().find(|r| &r[0] == mode) {
                    Some(r) => row.extend(r.iter().skip(1).cloned()),
                    None => row.extend(std::iter::repeat_n("-".to_string(), width)),
                }
            }
            row
        })
        .collect();
    Table { header, rows }
}

fn write(path: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(path, text).map_err(|e| Error::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Run `analyze` on every file. One file: the document as before; several:
/// a JSON array of documents, and the tables side by side.
pub fn run(
    files: &[PathBuf],
    model: &str,
    speed: Option<&str>,
    json: bool,
    csv: Option<&Path>,
) -> Result<(), Error> {
    if let Some(p) = csv {
        super::paths::file_output("--csv", p)?;
    }
    let (kinds, lenient) = study::parse_model_list(&super::split_list(model))?;
    let mut docs = Vec::new();
    for f in files {
        let v = crate::load(f)?;
        let s = speed.map(|s| parse_speed(s, &v)).transpose()?;
        let doc = study::analyze_models(&v, &kinds, lenient, |_| s)?;
        crate::finite::check("analyze", &doc, Some(&v))?;
        docs.push(doc);
    }
    if let Some(p) = csv {
        write(p, &poles_csv(&docs))?;
    }
    match (json, docs.as_slice()) {
        (true, [one]) => print_json(one),
        (true, _) => print_json(&docs),
        (false, [one]) => {
            emit(&one.to_text());
            Ok(())
        }
        (false, _) => {
            let names: Vec<&str> = docs.iter().map(|d| d.aircraft.as_str()).collect();
            let mut s = format!(
                "{}: poles [omega (rad/s), zeta]; real poles (s, 1/s)\n\n{}\n",
                names.join(", "),
                combined_poles_table(&docs).to_text()
            );
            for d in &docs {
                if let Some(t) = d.derivatives_table() {
                    s.push_str(&format!(
                        "\n{}: rigid and static-elastically adjusted derivatives (/rad)\n\n{}\n",
                        d.aircraft,
                        t.to_text()
                    ));
                }
            }
            emit(&s);
            Ok(())
        }
    }
}
