//! `flexdyn tf`: one input-output transfer function per model.

use super::{emit, parse_speed, print_json, split_list};
use crate::{study, Error};
use std::path::Path;

pub fn tf(
    file: &Path,
    output: &str,
    input: &str,
    model: &str,
    speed: Option<String>,
    json: bool,
    csv: Option<&Path>,
) -> Result<(), Error> {
    if let Some(p) = csv {
        super::paths::file_output("--csv", p)?;
    }
    let v = crate::load(file)?;
    let (kinds, lenient) = study::parse_model_list(&split_list(model))?;
    let speed = speed.map(|s| parse_speed(&s, &v)).transpose()?;
    let veh = match speed {
        Some(s) => v.at_speed(s),
        None => v.clone(),
    };
    let (out_shown, in_shown) = (
        crate::fmt::printable(output, 60),
        crate::fmt::printable(input, 60),
    );
    let veh = crate::model::accelerometer::with_requested(&veh, &[output])?.unwrap_or(veh);
    let mut models = Vec::new();
    let mut tfs = Vec::new();
    let mut skipped = Vec::new();
    let mut text = format!(
        "{}: {out_shown}/{in_shown} at V = {} {}; [a] = (s + a), [zeta, omega] = (s^2 + 2 zeta omega s + omega^2)\n\n",
        v.name,
        crate::fmt::sig(veh.flight.speed, 6),
        v.units.speed()
    );
    for &kind in &kinds {
        let built = crate::model::assemble(&veh, kind)
            .map_err(Error::from)
            .and_then(|m| Ok((crate::analysis::transfer_function(&m, output, input)?, m)));
        let (tf, m) = match built {
            Ok(x) => x,
            Err(e) if lenient && kinds.len() > 1 => {
                skipped.push(study::response::Skipped {
                    kind,
                    reason: e.to_string(),
                });
                continue;
            }
            Err(e) => return Err(e),
        };
        // before serde_json::json! would turn a non-finite number into null
        crate::finite::check(&format!("tf ({} model)", kind.name()), &tf, Some(&v))?;
        text.push_str(&format!(
            "{:<28} {}\n{:<28} DC gain {}\n",
            kind.title(),
            tf.factored(),
            "",
            tf.dc_gain
                .map(|g| format!("{g:.6}"))
                .unwrap_or_else(|| "- (pole at the origin)".into())
        ));
        models.push(serde_json::json!({"kind": kind, "speed": m.speed, "density": m.density, "tf": tf, "factored": tf.factored()}));
        tfs.push((kind, m.speed, tf));
    }
    if models.is_empty() {
        let why: Vec<String> = skipped
            .iter()
            .map(|s| format!("{}: {}", s.kind.name(), s.reason))
            .collect();
        return Err(Error::usage(format!(
            "no model has this transfer function ({})",
            why.join("; ")
        )));
    }
    text.push_str(&study::response::skipped_notes(&skipped));
    if let Some(p) = csv {
        super::csv_out::write(p, &super::csv_out::tf_csv(&tfs))?;
    }
    let doc = serde_json::json!({
        "aircraft": v.name,
        "units": v.units.name(),
        "output": output,
        "input": input,
        "models": models,
        "skipped": skipped,
    });
    if json {
        print_json(&doc)
    } else {
        emit(&text);
        Ok(())
    }
}
