//! `flexdyn trim`: the minimum-drag trim flap schedule over a speed range.

use super::{emit, print_json};
use crate::model::ModelKind;
use crate::{study, Error};
use std::path::Path;

pub fn run(file: &Path, speeds: &str, points: usize, model: &str, json: bool) -> Result<(), Error> {
    let v = crate::load(file)?;
    let kind: ModelKind = model
        .parse()
        .map_err(|e| Error::usage(format!("--model: {e}")))?;
    let (grid, unit) = study::trim::speed_grid(&v, speeds, points)?;
    let schedule = crate::trim::schedule(&v, kind, &grid)?;
    let doc = study::trim::trim_doc(&v, unit, &schedule);
    crate::finite::check("trim", &doc, Some(&v))?;
    if json {
        return print_json(&doc);
    }
    let mut text = format!(
        "{}: minimum-drag trim, {} model (level flight, lift = weight, CM = 0{}); drag = profile \
         (tables){}\n\n",
        v.name,
        kind.name(),
        if kind == ModelKind::Rigid {
            ""
        } else {
            ", static modal equilibrium"
        },
        match (&v.geometry, crate::aero::without_shapeless_modes(&v).is_some()) {
            (None, _) => " only",
            (Some(_), false) => " + induced (aero layer quadratic form)",
            (Some(_), true) => " + induced (aero layer quadratic form over alpha and flaps: the modes have no shapes)",
        }
    );
    let tables = study::trim::trim_tables(&v, unit, &schedule);
    for (k, t) in tables.iter().enumerate() {
        if k == 1 {
            text.push_str(
                "\nRigid schedule (rigid-model optimum) flown by the flexible aircraft, re-trimmed \
                 with the least deflection change:\n",
            );
        }
        text.push_str(&t.to_text());
        text.push('\n');
    }
    if let Some(p) = schedule.points.iter().find(|p| p.regularization > 0.0) {
        text.push_str(&format!(
            "note: drag is linear in the deflections (no induced drag): {:e} |z|^2 added to pick \
             the least-deflection optimum\n",
            p.regularization
        ));
    }
    emit(&text);
    Ok(())
}
