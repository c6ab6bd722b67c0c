//! The `flutter` job: a speed sweep of the fully elastic model (and of the
//! rigid model for comparison), its instability table in the paper's units
//! (kt, Hz; paper Tables 7 and 14), branch data (JSON, CSV) and plots
//! (velocity root locus as paper Figures 5 and 18, V-g, V-f).

use super::analyze::UnitsDoc;
use super::table::Table;
use crate::analysis::flutter::{
    flutter, Branch, Direction, FlutterSweep, InstabilityPoint, Method, PointKind, SweepOptions,
    TrackingStatus, NOTE,
};
use crate::model::ModelKind;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::Serialize;
use std::f64::consts::PI;

mod plots;

pub use super::speed_unit::SpeedUnit;

/// One instability point, in the report's units.
#[derive(Debug, Clone, Serialize)]
pub struct PointDoc {
    pub kind: PointKind,
    pub branch: String,
    pub speed: f64,
    pub speed_unit: &'static str,
    pub frequency_hz: f64,
    pub direction: Direction,
    pub converged: bool,
}

/// Tracked branches of one model.
#[derive(Debug, Clone, Serialize)]
pub struct BranchesDoc {
    /// The tracked speeds: the grid plus bisection points (`grid`), or the
    /// accepted steps (`continuation`: not the user's grid).
    pub speeds: Vec<f64>,
    /// One entry per tracked branch, over [`BranchesDoc::speeds`].
    pub branches: Vec<Branch>,
    /// Bisection points the tracker added.
    pub refinements: usize,
    /// Speeds where tracking stayed weak (e.g. a pair splitting into two
    /// real roots, where the eigenvectors become parallel).
    pub weak_steps: Vec<f64>,
    /// Resolved, weak at isolated steps, or degenerate (bisection budget
    /// spent; `from_speed` in the document's unit).
    pub tracking: TrackingStatus,
}

/// Rigid-model comparison.
#[derive(Debug, Clone, Serialize)]
pub struct RigidDoc {
    pub model: &'static str,
    pub points: Vec<PointDoc>,
}

/// The `flutter` document (`flexdyn flutter --json`).
#[derive(Debug, Clone, Serialize)]
pub struct FlutterDoc {
    pub aircraft: String,
    pub units: UnitsDoc,
    pub model: &'static str,
    pub density: f64,
    pub density_unit: &'static str,
    pub note: &'static str,
    pub speed_unit: &'static str,
    pub from: f64,
    pub to: f64,
    pub step: f64,
    /// `grid` or `continuation` (how `tracked.speeds` were chosen; with
    /// `continuation`, `step` is the first and the smallest-but-bisected step).
    pub method: Method,
    /// Every crossing of the imaginary axis, by speed. Empty: none in range.
    pub points: Vec<PointDoc>,
    pub tracked: BranchesDoc,
    pub rigid: RigidDoc,
    /// Study reports only: exact sensitivity of the first destabilizing
    /// flutter point (the critical one) to every parameter.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_sensitivity: Option<CriticalSensitivity>,
    #[serde(skip)]
    unit: SpeedUnit,
    /// The elastic crossings in analysis units (for gradients).
    #[serde(skip)]
    raw_points: Vec<InstabilityPoint>,
}

/// Sensitivity of the critical flutter point: `dV*/dp` (in the document's
/// speed unit) and `(p / V*) dV*/dp`, largest first.
#[derive(Debug, Clone, Serialize)]
pub struct CriticalSensitivity {
    pub branch: String,
    pub speed: f64,
    pub sensitivities: Vec<crate::evaluate::sensitivity::SensitivityEntry>,
}

fn point_doc(p: &InstabilityPoint, f: f64, unit: SpeedUnit) -> PointDoc {
    PointDoc {
        kind: p.kind,
        branch: p.branch.clone(),
        speed: p.speed / f,
        speed_unit: unit.label(),
        frequency_hz: p.frequency_hz,
        direction: p.direction,
        converged: p.converged,
    }
}

fn branches_doc(s: &FlutterSweep, f: f64) -> BranchesDoc {
    BranchesDoc {
        speeds: s.speeds.iter().map(|x| x / f).collect(),
        branches: s.branches.clone(),
        refinements: s.refinements,
        weak_steps: {
            let mut w: Vec<f64> = s.weak_steps.iter().map(|x| x / f).collect();
            w.dedup_by(|a, b| (*a - *b).abs() < 0.05);
            w
        },
        tracking: match s.tracking.clone() {
            TrackingStatus::Degenerate {
                refinements,
                budget,
                weak_steps,
                from_speed,
            } => TrackingStatus::Degenerate {
                refinements,
                budget,
                weak_steps,
                from_speed: from_speed / f,
            },
            other => other,
        },
    }
}

/// Sweep `v` from `from` to `to` by `step` (in `unit`) on the grid;
/// `progress(k, n)` is called along the elastic sweep.
pub fn flutter_doc(
    v: &Vehicle<f64>,
    from: f64,
    to: f64,
    step: f64,
    unit: SpeedUnit,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<FlutterDoc, Error> {
    flutter_doc_with(v, from, to, step, unit, Method::Grid, progress)
}

/// [`flutter_doc`] by `method` (both models).
pub fn flutter_doc_with(
    v: &Vehicle<f64>,
    from: f64,
    to: f64,
    step: f64,
    unit: SpeedUnit,
    method: Method,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<FlutterDoc, Error> {
    super::speed_unit::check_sweep(from, to, step, unit)?;
    let f = unit.to_file(v.units);
    let mut opts = SweepOptions::new(from * f, to * f, step * f);
    opts.method = method;
    // 1e-7 of the unit: below the 1e-6 kt the table promises
    opts.tol = 1e-7 * f;
    let el = flutter(v, ModelKind::Elastic, &opts, progress)?;
    let rg = flutter(v, ModelKind::Rigid, &opts, &mut |_, _| {})?;
    Ok(FlutterDoc {
        aircraft: v.name.clone(),
        units: UnitsDoc::of(v),
        model: "elastic",
        density: v.density(),
        density_unit: v.units.density(),
        note: NOTE,
        speed_unit: unit.label(),
        from,
        to,
        step,
        method,
        points: el.points.iter().map(|p| point_doc(p, f, unit)).collect(),
        tracked: branches_doc(&el, f),
        rigid: RigidDoc {
            model: "rigid",
            points: rg.points.iter().map(|p| point_doc(p, f, unit)).collect(),
        },
        critical_sensitivity: None,
        unit,
        raw_points: el.points.clone(),
    })
}

impl FlutterDoc {
    /// The instability table (paper Tables 7 and 14 style).
    pub fn points_table(&self) -> Table {
        let u = self.unit.label();
        let header = [
            "Model".to_string(),
            "Branch".into(),
            "Kind".into(),
            "Direction".into(),
            format!("Speed ({u})"),
            "Frequency (Hz)".into(),
        ]
        .to_vec();
        let row = |model: &str, p: &PointDoc| {
            vec![
                model.to_string(),
                p.branch.clone(),
                p.kind.name().into(),
                format!(
                    "{}{}",
                    p.direction.name(),
                    if p.converged { "" } else { " (not converged)" }
                ),
                format!("{:.6}", p.speed),
                match p.kind {
                    k if k.oscillatory() => format!("{:.4}", p.frequency_hz),
                    _ => "-".into(),
                },
            ]
        };
        let mut rows: Vec<Vec<String>> = self.points.iter().map(|p| row("elastic", p)).collect();
        rows.extend(self.rigid.points.iter().map(|p| row("rigid", p)));
        Table { header, rows }
    }

    /// A one-paragraph summary plus the table.
    pub fn to_text(&self) -> String {
        let how = match self.method {
            Method::Grid => format!("by {} {}", self.step, self.unit.label()),
            Method::Continuation => format!(
                "by continuation from a {} {} step ({} accepted speeds)",
                self.step,
                self.unit.label(),
                self.tracked.speeds.len()
            ),
        };
        let mut s = format!(
            "{}: flutter sweep {}-{} {u} {how}, density {:.7} {}\n({})\n\n",
            self.aircraft,
            self.from,
            self.to,
            self.density,
            self.density_unit,
            self.note,
            u = self.unit.label()
        );
        if self.points.is_empty() && self.rigid.points.is_empty() {
            s.push_str("No crossing of the imaginary axis in range.\n");
        } else {
            if self.points.is_empty() {
                s.push_str("Fully elastic model: no crossing of the imaginary axis in range.\n");
            }
            s.push_str(&self.points_table().to_text());
            s.push('\n');
        }
        if let TrackingStatus::Degenerate {
            refinements,
            budget,
            from_speed,
            ..
        } = self.tracked.tracking
        {
            s.push_str(&format!(
                "\nTracking degenerate: the bisection budget ({refinements} of {budget}) ran out at {from_speed:.2} {}; eigenvector correlation does not resolve the branches (nearly repeated eigenvalues or degenerate input), so branch identities and crossings from there on are not reliable.\n",
                self.unit.label()
            ));
        } else if !self.tracked.weak_steps.is_empty() {
            s.push_str(&format!(
                "\nTracking weak (correlation < 0.8 after refinement) near {} {}: pairs splitting into real roots.\n",
                self.tracked
                    .weak_steps
                    .iter()
                    .map(|x| format!("{x:.2}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                self.unit.label()
            ));
        }
        s
    }

    /// Branch data as CSV: one row per (speed, branch).
    pub fn branches_csv(&self) -> String {
        let header = [
            format!("speed_{}", self.unit.label().replace('/', "p")),
            "branch".into(),
            "re".into(),
            "im".into(),
            "wn".into(),
            "zeta".into(),
            "frequency_hz".into(),
        ]
        .to_vec();
        let mut rows = Vec::new();
        for (k, v) in self.tracked.speeds.iter().enumerate() {
            for b in &self.tracked.branches {
                rows.push(vec![
                    format!("{v}"),
                    b.name.clone(),
                    format!("{}", b.re[k]),
                    format!("{}", b.im[k]),
                    format!("{}", b.wn[k]),
                    format!("{}", b.zeta[k]),
                    format!("{}", b.im[k].abs() / (2.0 * PI)),
                ]);
            }
        }
        Table { header, rows }.to_csv()
    }
}

/// `[flutter]` section of a study file: the sweep and paper values to
/// compare with.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlutterSpec {
    #[serde(default = "default_from")]
    pub from: f64,
    #[serde(default = "default_to")]
    pub to: f64,
    #[serde(default = "default_step")]
    pub step: f64,
    /// `kt` (default) or `fps`.
    #[serde(default = "default_unit")]
    pub unit: String,
    /// `grid` (default) or `continuation` (`flexdyn flutter --method`).
    #[serde(default = "default_method")]
    pub method: String,
    /// Paper flutter points to compare with.
    #[serde(default)]
    pub paper: Vec<PaperFlutter>,
}

fn default_from() -> f64 {
    30.0
}
fn default_to() -> f64 {
    160.0
}
fn default_step() -> f64 {
    0.5
}
fn default_unit() -> String {
    "kt".into()
}
fn default_method() -> String {
    "grid".into()
}

/// A flutter point printed in the paper (speed in the section's unit).
#[derive(Debug, Clone, serde::Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperFlutter {
    /// flexdyn branch to compare with, e.g. `aeroelastic_1`.
    pub branch: String,
    pub speed: f64,
    pub frequency_hz: Option<f64>,
    pub source: String,
}

const PAPER_FLUTTER_KEYS: crate::vehicle::file::Section = crate::vehicle::file::Section {
    keys: crate::vehicle::file::fields_of::<PaperFlutter>,
    children: &[],
};
/// Key schema of `[flutter]` (for the study file's unknown-key check).
pub(crate) const FLUTTER_KEYS: crate::vehicle::file::Section = crate::vehicle::file::Section {
    keys: crate::vehicle::file::fields_of::<FlutterSpec>,
    children: &[("paper", &PAPER_FLUTTER_KEYS)],
};

/// Gradient of the first destabilizing flutter point, ranked; `None` when
/// there is no flutter in range.
fn critical_sensitivity(
    v: &Vehicle<f64>,
    doc: &FlutterDoc,
) -> Result<Option<CriticalSensitivity>, Error> {
    let Some(p) = doc.raw_points.iter().find(|p| {
        p.kind == PointKind::Flutter && p.direction == Direction::Destabilizing && p.converged
    }) else {
        return Ok(None);
    };
    let g = crate::evaluate::sensitivity::point_gradient(v, ModelKind::Elastic, p)?;
    let f = doc.unit.to_file(v.units);
    let values: Vec<f64> = v.params().iter().map(|q| q.value).collect();
    let mut sensitivities: Vec<crate::evaluate::sensitivity::SensitivityEntry> = g
        .names
        .iter()
        .zip(&g.speed)
        .zip(&values)
        .map(
            |((name, d), x)| crate::evaluate::sensitivity::SensitivityEntry {
                param: name.clone(),
                value: *x,
                derivative: d / f,
                normalized: x / p.speed * d,
            },
        )
        .collect();
    sensitivities.sort_by(|a, b| b.normalized.abs().total_cmp(&a.normalized.abs()));
    Ok(Some(CriticalSensitivity {
        branch: p.branch.clone(),
        speed: p.speed / f,
        sensitivities,
    }))
}

impl FlutterSpec {
    /// Run the section: the document, its Markdown and the paper comparison
    /// (first destabilizing flutter point on each named branch).
    pub fn run(
        &self,
        v: &Vehicle<f64>,
    ) -> Result<(FlutterDoc, String, Vec<super::Comparison>), Error> {
        let unit: SpeedUnit = self.unit.parse()?;
        let method: Method = self.method.parse()?;
        let doc = flutter_doc_with(
            v,
            self.from,
            self.to,
            self.step,
            unit,
            method,
            &mut |_, _| {},
        )?;
        let u = unit.label();
        let mut md = format!(
            "## Flutter\n\nSpeed sweep {}-{} {u} {} (refined where tracking is weak; \
             crossings refined to 1e-6 {u}), density {:.7} {}; {}.\n\n",
            self.from,
            self.to,
            match method {
                Method::Grid => format!("by {} {u}", self.step),
                Method::Continuation => format!(
                    "by continuation from a {} {u} step ({} accepted speeds)",
                    self.step,
                    doc.tracked.speeds.len()
                ),
            },
            doc.density,
            doc.density_unit,
            NOTE
        );
        if doc.points.is_empty() {
            md.push_str("Fully elastic model: no crossing of the imaginary axis in range.\n\n");
        }
        md.push_str(&doc.points_table().to_markdown());
        md.push_str("\n\n");
        let mut cmp = Vec::new();
        for p in &self.paper {
            let Some(found) = doc.points.iter().find(|x| {
                x.branch == p.branch
                    && x.kind == PointKind::Flutter
                    && x.direction == Direction::Destabilizing
            }) else {
                continue;
            };
            cmp.push(super::Comparison {
                model: "elastic".into(),
                quantity: format!("flutter.{}.speed_{}", p.branch, u.replace('/', "p")),
                paper: p.speed,
                flexdyn: found.speed,
                source: p.source.clone(),
            });
            if let Some(f) = p.frequency_hz {
                cmp.push(super::Comparison {
                    model: "elastic".into(),
                    quantity: format!("flutter.{}.frequency_hz", p.branch),
                    paper: f,
                    flexdyn: found.frequency_hz,
                    source: p.source.clone(),
                });
            }
        }
        if !cmp.is_empty() {
            md.push_str("### Flutter against the paper\n\n");
            md.push_str(&super::comparison_table(&cmp).to_markdown());
            md.push_str("\n\n");
        }
        md.push_str("![velocity root locus](root_locus.svg)\n\n");
        if doc.zoom_window().is_some() {
            md.push_str(
                "Zoom on the oscillatory roots (real roots far to the left run off this chart):\n\n\
                 ![velocity root locus, oscillatory roots](root_locus_zoom.svg)\n\n",
            );
        }
        md.push_str(
            "V-g and V-f: one line per complex-conjugate pair (its `Im >= 0` member) or real \
             root (damping ratio -1 or +1, 0 Hz); diamonds mark the crossings.\n\n\
             ![V-g](v_g.svg)\n\n![V-f](v_f.svg)\n\n",
        );
        let mut doc = doc;
        if let Some(cs) = critical_sensitivity(v, &doc)? {
            md.push_str(&format!(
                "### Sensitivity of the critical flutter speed\n\nExact derivatives (implicit \
                 function theorem through the lifted critical eigenvalue) of the {} crossing at \
                 {:.3} {u}; the 10 largest normalized sensitivities `(p / V*) dV*/dp`.\n\n",
                cs.branch, cs.speed
            ));
            let rows = super::sensitivity::rows(&cs.sensitivities, 10);
            let header = [
                "Parameter",
                "Value",
                &format!("dV*/dp ({u} per unit)"),
                "(p/V*) dV*/dp",
            ]
            .map(String::from)
            .to_vec();
            md.push_str(&Table { header, rows }.to_markdown());
            md.push_str("\n\n");
            doc.critical_sensitivity = Some(cs);
        }
        Ok((doc, md, cmp))
    }
}
