//! Trim schedules as documents: the `flexdyn trim --json` contract, the
//! text tables, and the speed grid of `--speeds A..B --points N`.

use super::speed_unit::SpeedUnit;
use super::table::Table;
use crate::evaluate::range::SpeedRange;
use crate::fmt::sig;
use crate::trim::{TrimPoint, TrimSchedule};
use crate::vehicle::Vehicle;
use crate::Error;
use serde::Serialize;

/// `{"control", "value"}` (rad).
#[derive(Debug, Clone, Serialize)]
pub struct DeflectionDoc {
    pub control: String,
    pub value: f64,
}

/// One point of the JSON contract (angles in rad).
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct TrimPointDoc {
    pub speed: f64,
    pub speed_unit: String,
    pub alpha: f64,
    pub deflections: Vec<DeflectionDoc>,
    pub eta: Vec<f64>,
    pub CL: f64,
    pub CM: f64,
    pub CD: f64,
    pub status: String,
}

/// `{"model", "points"}`: what `flexdyn trim --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct TrimDoc {
    pub model: String,
    pub points: Vec<TrimPointDoc>,
}

/// The speeds of `--speeds A..B --points N` (file units) and the unit to
/// report them in: the suffix of `B` (`50kt..100kt` -> kt), else the file's.
pub fn speed_grid(
    v: &Vehicle<f64>,
    range: &str,
    points: usize,
) -> Result<(Vec<f64>, Option<SpeedUnit>), Error> {
    if points < 2 {
        return Err(crate::study::invalid(format!(
            "--points: expected at least 2 speeds, found {points}"
        )));
    }
    if points > 10_000 {
        return Err(crate::study::invalid(format!(
            "--points: at most 10000 speeds, found {points}"
        )));
    }
    let r = SpeedRange::parse(range, v.units)?;
    let to = range.split_once("..").map(|(_, b)| b.trim()).unwrap_or("");
    let suffix = to.trim_start_matches(|c: char| c.is_ascii_digit() || ".-+eE".contains(c));
    let unit = if suffix.trim().is_empty() {
        None
    } else {
        Some(suffix.parse::<SpeedUnit>()?)
    };
    let speeds = r.grid(points);
    for &s in &speeds {
        crate::vehicle::plausible::check_speed(v, s).map_err(|m| {
            crate::study::invalid(format!(
                "--speeds {}: {m}",
                crate::fmt::printable(range, 40)
            ))
        })?;
    }
    Ok((speeds, unit))
}

/// Speed in the display unit and its label.
pub fn display_speed(v: &Vehicle<f64>, unit: Option<SpeedUnit>, speed: f64) -> (f64, String) {
    match unit {
        Some(u) => (speed / u.to_file(v.units), u.label().to_string()),
        None => (speed, v.units.speed().to_string()),
    }
}

fn point_doc(v: &Vehicle<f64>, unit: Option<SpeedUnit>, p: &TrimPoint) -> TrimPointDoc {
    let (speed, speed_unit) = display_speed(v, unit, p.speed);
    TrimPointDoc {
        speed,
        speed_unit,
        alpha: p.alpha,
        deflections: p
            .deflections
            .iter()
            .map(|(c, d)| DeflectionDoc {
                control: c.clone(),
                value: *d,
            })
            .collect(),
        eta: p.eta.clone(),
        CL: p.cl,
        CM: p.cm,
        CD: p.cd,
        status: p.status.as_str().to_string(),
    }
}

/// The JSON contract of a schedule.
pub fn trim_doc(v: &Vehicle<f64>, unit: Option<SpeedUnit>, s: &TrimSchedule) -> TrimDoc {
    TrimDoc {
        model: s.model.name().to_string(),
        points: s.points.iter().map(|p| point_doc(v, unit, p)).collect(),
    }
}

/// The schedule table (angles in deg) and, for the elastic models, the
/// comparison with the rigid schedule.
pub fn trim_tables(v: &Vehicle<f64>, unit: Option<SpeedUnit>, s: &TrimSchedule) -> Vec<Table> {
    let (_, label) = display_speed(v, unit, v.flight.speed);
    let mut header = vec![
        format!("V ({label})"),
        "status".into(),
        "alpha (deg)".into(),
    ];
    header.extend(v.controls.iter().map(|c| format!("{} (deg)", c.name)));
    header.extend(["CL".into(), "CM".into(), "CD".into()]);
    let rows = s
        .points
        .iter()
        .map(|p| {
            let mut r = vec![
                sig(display_speed(v, unit, p.speed).0, 5),
                p.status.as_str().to_string(),
                format!("{:.3}", p.alpha.to_degrees()),
            ];
            r.extend(
                p.deflections
                    .iter()
                    .map(|d| format!("{:.3}", d.1.to_degrees())),
            );
            r.extend([
                format!("{:.5}", p.cl),
                format!("{:.2e}", p.cm),
                format!("{:.6}", p.cd),
            ]);
            r
        })
        .collect();
    let mut out = vec![Table { header, rows }];
    if s.rigid_schedule.iter().any(Option::is_some) {
        let header = vec![
            format!("V ({label})"),
            "CD optimum".into(),
            "CD rigid model".into(),
            "CD rigid schedule re-trimmed".into(),
            "drag saved".into(),
            "saved (%)".into(),
        ];
        let rows = s
            .points
            .iter()
            .zip(&s.rigid_schedule)
            .filter_map(|(p, c)| {
                let c = c.as_ref()?;
                Some(vec![
                    sig(display_speed(v, unit, p.speed).0, 5),
                    format!("{:.6}", p.cd),
                    format!("{:.6}", c.rigid.cd),
                    format!("{:.6} ({})", c.retrimmed.cd, c.retrimmed.status.as_str()),
                    format!("{:.2e}", c.drag_saved),
                    if c.retrimmed.cd.abs() > 0.0 {
                        format!("{:.2}", 100.0 * c.drag_saved / c.retrimmed.cd)
                    } else {
                        "-".into()
                    },
                ])
            })
            .collect();
        out.push(Table { header, rows });
    }
    out
}
