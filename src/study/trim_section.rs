//! `[trim]` study section: minimum-drag trim schedules over a speed range,
//! compared with the rigid schedule, with charts (deflection vs speed per
//! flap, drag vs speed, span loading at one speed).

use super::trim::{display_speed, speed_grid, trim_doc, trim_tables, TrimDoc};
use crate::model::ModelKind;
use crate::report::plot::{line_chart, Axes, Series};
use crate::trim::{self, DragModel, TrimPoint};
use crate::vehicle::file::Section;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[trim]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimSpec {
    /// `FROM..TO` with an optional unit suffix, e.g. `"30kt..60kt"`.
    pub speeds: String,
    #[serde(default = "six")]
    pub points: usize,
    /// Models to schedule (default `["sea", "rigid"]`).
    #[serde(default = "sea_rigid")]
    pub models: Vec<String>,
    /// Speed of the span-loading chart (default: the middle grid speed).
    pub loading_speed: Option<String>,
}

fn six() -> usize {
    6
}
fn sea_rigid() -> Vec<String> {
    vec!["sea".into(), "rigid".into()]
}

pub(crate) const TRIM_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<TrimSpec>,
    children: &[],
};

/// Drag of the flexible optimum against the rigid schedule at one speed.
#[derive(Debug, Clone, Serialize)]
pub struct DragComparisonDoc {
    pub speed: f64,
    pub model: String,
    pub cd_optimum: f64,
    /// What the rigid model predicts for its own optimum.
    pub cd_rigid_model: f64,
    /// The rigid deflections re-trimmed on the flexible aircraft.
    pub cd_rigid_schedule: f64,
    pub drag_saved: f64,
    pub retrim_status: String,
    /// The uniform-flap baseline's drag and common deflection (rad), where
    /// one common deflection trims.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cd_uniform: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uniform_deflection: Option<f64>,
}

/// Span loading `c_l c / cbar` at one speed (geometry only).
#[derive(Debug, Clone, Serialize)]
pub struct LoadingDoc {
    pub speed: f64,
    /// Unit of `y` (the file's length unit).
    pub length_unit: String,
    pub y: Vec<f64>,
    pub optimum: Vec<f64>,
    pub rigid_schedule: Vec<f64>,
}

/// What the section produced.
#[derive(Debug, Clone, Serialize)]
pub struct TrimSectionDoc {
    pub aircraft: String,
    pub speed_unit: String,
    pub schedules: Vec<TrimDoc>,
    pub comparison: Vec<DragComparisonDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loading: Option<LoadingDoc>,
}

pub const DEFLECTION_CHART: &str = "trim_deflections.svg";
pub const DRAG_CHART: &str = "trim_drag.svg";
pub const LOADING_CHART: &str = "trim_loading.svg";

fn loading_of(
    v: &Vehicle<f64>,
    d: &crate::aero::AeroDerivatives<f64>,
    p: &TrimPoint,
) -> (Vec<f64>, Vec<f64>) {
    let lat = &d.lattice;
    let cref = v.reference.chord;
    let mut total = crate::aero::Loading::zeros(lat.ns);
    for (name, l) in &d.loadings {
        let a = if name == "alpha" {
            p.alpha
        } else if let Some(k) = p.deflections.iter().position(|x| &x.0 == name) {
            p.deflections[k].1
        } else if let Some(m) = name.strip_prefix("eta:") {
            v.modes
                .iter()
                .position(|x| x.name == m)
                .and_then(|i| p.eta.get(i).copied())
                .unwrap_or(0.0)
        } else {
            0.0
        };
        total.add_scaled(&a, l);
    }
    let mut y = Vec::with_capacity(2 * lat.ns);
    let mut c = Vec::with_capacity(2 * lat.ns);
    for k in (0..lat.ns).rev() {
        y.push(-lat.strip_y[k]);
        c.push(total.lift_l[k] / (lat.strip_dy[k] * cref));
    }
    for k in 0..lat.ns {
        y.push(lat.strip_y[k]);
        c.push(total.lift_r[k] / (lat.strip_dy[k] * cref));
    }
    (y, c)
}

impl TrimSpec {
    pub fn run(&self, v: &Vehicle<f64>) -> Result<(TrimSectionDoc, String), Error> {
        let (kinds, _) = super::parse_model_list(&self.models)?;
        let (grid, unit) = speed_grid(v, &self.speeds, self.points)?;
        let aero = DragModel::of(v)?;
        let drag = aero.as_ref().map(|(d, _)| d);
        let (_, label) = display_speed(v, unit, v.flight.speed);
        let mut md = format!(
            "## Minimum-drag trim schedule\n\nAt each speed, alpha and the symmetric flap \
             deflections within their limits that trim level flight (lift = weight, CM = 0) with \
             the static modal equilibrium, minimizing drag = profile drag from the tables{} \
             (a QP, clarabel). Angles in deg. The rigid schedule is the rigid model's optimum; \
             flown by the flexible aircraft it is re-trimmed with the least deflection change.\n\n",
            if drag.is_some() {
                " + the aero layer's induced-drag quadratic form"
            } else {
                " only (no geometry: linear drag, an LP with 1e-6 |z|^2 regularization)"
            }
        );
        let mut schedules = Vec::new();
        let mut comparison = Vec::new();
        let mut loading = None;
        for kind in kinds {
            let s = trim::schedule_with(v, kind, drag, &grid)?;
            md.push_str(&format!("### {} model\n\n", kind.title()));
            for t in trim_tables(v, unit, &s) {
                md.push_str(&t.to_markdown());
                md.push_str("\n\n");
            }
            let mut uniform_rows = Vec::new();
            for (p, c) in s.points.iter().zip(&s.rigid_schedule) {
                let u = match (kind, p.status.is_optimal()) {
                    (ModelKind::Rigid, _) | (_, false) => None,
                    _ => trim::uniform_trim(v, kind, drag, p.speed)?,
                };
                if let Some(u) = &u {
                    uniform_rows.push(vec![
                        crate::fmt::sig(display_speed(v, unit, p.speed).0, 4),
                        format!("{:.6}", p.cd),
                        format!("{:.6}", u.cd),
                        format!(
                            "{:.3}{}",
                            u.delta.to_degrees(),
                            if u.within_limits {
                                ""
                            } else {
                                " (beyond a limit)"
                            }
                        ),
                        format!("{:.2}", 100.0 * (u.cd - p.cd) / u.cd),
                    ]);
                }
                if let Some(c) = c {
                    comparison.push(DragComparisonDoc {
                        cd_uniform: u.map(|u| u.cd),
                        uniform_deflection: u.map(|u| u.delta),
                        speed: display_speed(v, unit, p.speed).0,
                        model: kind.name().into(),
                        cd_optimum: p.cd,
                        cd_rigid_model: c.rigid.cd,
                        cd_rigid_schedule: c.retrimmed.cd,
                        drag_saved: c.drag_saved,
                        retrim_status: c.retrimmed.status.as_str().into(),
                    });
                }
            }
            if !uniform_rows.is_empty() {
                md.push_str(&format!(
                    "Uniform-flap baseline ({} model): every flap at one common deflection, alpha \
                     and that deflection trimming lift and moment, under the same drag model:\n\n{}\n\n",
                    kind.name(),
                    crate::study::Table {
                        header: [
                            "V",
                            "CD optimum",
                            "CD uniform flaps",
                            "uniform deflection (deg)",
                            "saved (%)",
                        ]
                        .map(String::from)
                        .to_vec(),
                        rows: uniform_rows,
                    }
                    .to_markdown()
                ));
            }
            if loading.is_none() && kind != ModelKind::Rigid {
                if let Some((_, d)) = &aero {
                    let speed = match &self.loading_speed {
                        Some(t) => super::speed_unit::parse_speed(t, v)?,
                        None => grid[grid.len() / 2],
                    };
                    let p = trim::trim_point(v, kind, drag, speed)?;
                    let r = trim::trim_point(v, ModelKind::Rigid, drag, speed)?;
                    let vs = v.at_speed(speed);
                    let data = trim::trim_data(&vs, kind, drag)?;
                    let rt = trim::retrim_rigid(&vs, &data, &r);
                    let (y, opt) = loading_of(v, d, &p);
                    let (_, rig) = loading_of(v, d, &rt);
                    loading = Some(LoadingDoc {
                        speed: display_speed(v, unit, speed).0,
                        length_unit: v.units.length().to_string(),
                        y,
                        optimum: opt,
                        rigid_schedule: rig,
                    });
                }
            }
            schedules.push(trim_doc(v, unit, &s));
        }
        md.push_str(&format!(
            "![deflections]({DEFLECTION_CHART})\n\n![drag]({DRAG_CHART})\n\n"
        ));
        if let Some(l) = &loading {
            md.push_str(&format!(
                "Span loading at {} {label} (SEA optimum and the re-trimmed rigid schedule):\n\n\
                 ![span loading]({LOADING_CHART})\n\n",
                crate::fmt::sig(l.speed, 4)
            ));
        }
        Ok((
            TrimSectionDoc {
                aircraft: v.name.clone(),
                speed_unit: label,
                schedules,
                comparison,
                loading,
            },
            md,
        ))
    }
}

impl TrimSectionDoc {
    fn charts(&self) -> Result<Vec<(&'static str, String)>, Error> {
        let perr = |e: crate::report::plot::PlotError| crate::study::chart("trim chart", e);
        let u = &self.speed_unit;
        let mut series = Vec::new();
        for s in &self.schedules {
            let Some(first) = s.points.first() else {
                continue;
            };
            for (j, d) in first.deflections.iter().enumerate() {
                let (x, y) = s
                    .points
                    .iter()
                    .map(|p| (p.speed, p.deflections[j].value.to_degrees()))
                    .unzip();
                series.push(Series::new(format!("{} ({})", d.control, s.model), x, y));
            }
        }
        let axes = Axes::new(
            format!("{}: minimum-drag flap schedule", self.aircraft),
            format!("speed [{u}]"),
            "deflection [deg]",
        )
        .points()
        .hline(0.0);
        let mut out = vec![(DEFLECTION_CHART, line_chart(&axes, &series).map_err(perr)?)];
        let mut drag = Vec::new();
        for s in &self.schedules {
            let (x, y) = s.points.iter().map(|p| (p.speed, p.CD)).unzip();
            drag.push(Series::new(format!("optimum ({})", s.model), x, y));
        }
        if !self.comparison.is_empty() {
            let (x, y) = self
                .comparison
                .iter()
                .map(|c| (c.speed, c.cd_rigid_schedule))
                .unzip();
            drag.push(Series::new("rigid schedule, re-trimmed flexible", x, y));
        }
        let axes = Axes::new(
            format!("{}: trim drag", self.aircraft),
            format!("speed [{u}]"),
            "CD",
        )
        .points();
        out.push((DRAG_CHART, line_chart(&axes, &drag).map_err(perr)?));
        if let Some(l) = &self.loading {
            let axes = Axes::new(
                format!(
                    "{}: span loading at {} {u}",
                    self.aircraft,
                    crate::fmt::sig(l.speed, 4)
                ),
                format!("y [{}]", l.length_unit),
                "c_l c / cbar",
            )
            .hline(0.0);
            let series = [
                Series::new("minimum-drag trim", l.y.clone(), l.optimum.clone()),
                Series::new(
                    "rigid schedule, re-trimmed",
                    l.y.clone(),
                    l.rigid_schedule.clone(),
                ),
            ];
            out.push((LOADING_CHART, line_chart(&axes, &series).map_err(perr)?));
        }
        Ok(out)
    }

    /// Write the charts into `dir`.
    pub fn write_plots(&self, dir: &Path) -> Result<(), Error> {
        for (name, svg) in self.charts()? {
            let p = dir.join(name);
            crate::error::write_file(&p, svg)?;
        }
        Ok(())
    }
}
