//! `flexdyn export FILE [--model rigid|elastic|sea] [--speed V] --format
//! json|csv|mat|python [--out PATH]`: a model's A, B, C, D with names and
//! units (library: [`crate::report::export`]).

use super::{emit, parse_kind, parse_speed};
use crate::report::export::ExportDoc;
use crate::Error;
use std::path::Path;

/// Export formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Json,
    Csv,
    Mat,
    Python,
}

pub fn run(
    file: &Path,
    model: &str,
    speed: Option<&str>,
    format: Format,
    out: Option<&Path>,
) -> Result<(), Error> {
    if let Some(p) = out {
        super::paths::file_output("--out", p)?;
    }
    let v = crate::load(file)?;
    let kind = parse_kind(model)?;
    let v = match speed.map(|s| parse_speed(s, &v)).transpose()? {
        Some(s) => v.at_speed(s),
        None => v,
    };
    let m = crate::model::assemble(&v, kind)?;
    let doc = ExportDoc::new(&v, &m);
    crate::finite::check("export", &doc, Some(&v))?;
    let bytes = match format {
        Format::Json => doc.to_json().into_bytes(),
        Format::Csv => doc.to_csv().into_bytes(),
        Format::Python => doc.to_python().into_bytes(),
        Format::Mat => doc.to_mat(),
    };
    match out {
        Some(p) => std::fs::write(p, &bytes).map_err(|e| Error::Write {
            path: p.display().to_string(),
            message: e.to_string(),
        }),
        None if format == Format::Mat => Err(Error::usage(
            "--format mat writes a binary file: give --out FILE.mat",
        )),
        None => {
            emit(&String::from_utf8_lossy(&bytes));
            Ok(())
        }
    }
}
