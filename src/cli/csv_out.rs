//! `--csv FILE` for `params` and `tf`.

use crate::analysis::TransferFunction;
use crate::model::ModelKind;
use crate::study::Table;
use crate::vehicle::Vehicle;
use crate::Error;
use std::path::Path;

/// Write a `--csv` file (output-path rules of `cli::paths`).
pub fn write(path: &Path, text: &str) -> Result<(), Error> {
    super::paths::write_file("--csv", path, text)
}

/// `name,value,unit`: the fields of `params --json`.
pub fn params_csv(v: &Vehicle<f64>) -> String {
    Table {
        header: vec!["name".into(), "value".into(), "unit".into()],
        rows: v
            .params()
            .iter()
            .map(|p| vec![p.name.clone(), format!("{:e}", p.value), p.unit.clone()])
            .collect(),
    }
    .to_csv()
}

/// One row per zero and pole of each model's transfer function:
/// `model,speed,output,input,gain,dc_gain,root,re,im,wn,zeta` (`root` is
/// `zero` or `pole`; `dc_gain` empty with a pole at the origin).
pub fn tf_csv(models: &[(ModelKind, f64, TransferFunction)]) -> String {
    let header = [
        "model", "speed", "output", "input", "gain", "dc_gain", "root", "re", "im", "wn", "zeta",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for (kind, speed, tf) in models {
        let roots = tf
            .zeros
            .iter()
            .map(|z| ("zero", z))
            .chain(tf.poles.iter().map(|p| ("pole", p)));
        for (what, f) in roots {
            rows.push(vec![
                kind.name().to_string(),
                format!("{speed:e}"),
                tf.output.clone(),
                tf.input.clone(),
                format!("{:e}", tf.gain),
                tf.dc_gain.map(|g| format!("{g:e}")).unwrap_or_default(),
                what.to_string(),
                format!("{:e}", f.re),
                format!("{:e}", f.im),
                format!("{:e}", f.wn),
                format!("{:e}", f.zeta),
            ]);
        }
    }
    Table { header, rows }.to_csv()
}
