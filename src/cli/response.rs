//! `flexdyn response`: step, impulse or input-history responses of several
//! models (paper Figures 4, 12, 14-17).

use super::paths::{file_output, write_file};
use super::{emit, parse_speed, print_json, split_list, ResponseArgs};
use crate::study::response::{InputHistory, ResponseKind, ResponseSpec};
use crate::{study, vehicle, Error};

pub fn response(args: ResponseArgs) -> Result<(), Error> {
    let ResponseArgs {
        file,
        input,
        outputs,
        models,
        deflection_deg,
        deflection_rad,
        gust,
        t_end,
        dt,
        kind,
        input_csv,
        speed,
        json,
        csv,
        plot,
        bode,
        output,
        wmin,
        wmax,
    } = args;
    for (opt, p) in [("--csv", &csv), ("--plot", &plot), ("--bode", &bode)] {
        if let Some(p) = p {
            file_output(opt, p)?;
        }
    }
    let v = crate::load(&file)?;
    let history = match &input_csv {
        Some(p) => {
            let name = crate::fmt::printable(&p.display().to_string(), 200);
            let text = vehicle::input::read_bounded(
                p,
                vehicle::input::CSV_LIMIT,
                "input histories (--input-csv)",
            )
            .map_err(|e| match e {
                vehicle::input::ReadError::Io(e) => {
                    Error::usage(format!("{name}: cannot read: {e}"))
                }
                other => Error::usage(format!("{name}: {other}")),
            })?;
            Some(InputHistory::parse(&name, &text)?)
        }
        None => None,
    };
    let input = match (input, &history) {
        (Some(i), _) => i,
        (None, Some(h)) => h.columns.first().cloned().unwrap_or_default(),
        (None, None) => {
            return Err(Error::usage(
                "give --input <control> (e.g. delta_3) or --input-csv FILE",
            ))
        }
    };
    let gust_input = input == crate::model::gust::GUST_INPUT;
    let (deflection, deflection_unit) =
        match (gust_input, gust, deflection_deg, deflection_rad) {
            (true, Some(g), _, _) => (
                study::speed_unit::parse_gust("--gust", &g, &v)?,
                v.units.speed(),
            ),
            (true, None, None, None) => (1.0, v.units.speed()),
            (true, None, _, _) => {
                return Err(Error::usage(
                    "--deflection-deg/--deflection-rad: the gust input w_gust takes --gust <speed>",
                ))
            }
            (false, Some(_), _, _) => return Err(Error::usage(
                "--gust: a gust velocity is for --input w_gust (a control takes --deflection-deg)",
            )),
            (false, None, _, Some(r)) => (r, "rad"),
            (false, None, Some(d), None) => (d, "deg"),
            (false, None, None, None) => (-1.0, "deg"),
        };
    if !deflection.is_finite() {
        return Err(Error::usage("--deflection: expected a finite number"));
    }
    let (t_end, t_end_from) = match (t_end, &history) {
        (Some(t), _) => (t, "--t-end".to_string()),
        (None, Some(h)) => (h.t_last(), format!("the last time of {}", h.file)),
        (None, None) => (5.0, "--t-end (default)".to_string()),
    };
    let (models, lenient) = study::parse_model_list(&split_list(&models))?;
    let spec = ResponseSpec {
        input,
        outputs: split_list(&outputs),
        models,
        deflection,
        deflection_unit,
        t_end,
        dt,
        kind: ResponseKind::parse(&kind)?,
        history,
        speed: speed.map(|s| parse_speed(&s, &v)).transpose()?,
        t_end_from,
        dt_from: "--dt".into(),
        lenient,
    };
    if spec.outputs.is_empty() {
        return Err(Error::usage(
            "--outputs: give at least one output, e.g. q_cb",
        ));
    }
    if spec.models.is_empty() {
        return Err(Error::usage("--models: give at least one model"));
    }
    let doc = study::response::response_doc(&v, &spec)?;
    crate::finite::check("response", &doc, Some(&v))?;
    if let Some(path) = &csv {
        write_file("--csv", path, &doc.to_csv())?;
    }
    if let Some(path) = &plot {
        doc.write_plot(path)?;
        if !json {
            eprintln!("wrote {}", path.display());
        }
    }
    if let Some(path) = &bode {
        let out = output
            .or_else(|| spec.outputs.first().cloned())
            .unwrap_or_default();
        for p in doc.write_bode(path, &out, wmin, wmax)? {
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
