//! Gust loads of several models (`flexdyn gust`, `[optimize.gust]`): each
//! output's peak response to the 1-cos vertical gust over a sweep of
//! gradient distances (the tuned-gust envelope, its critical gust), its RMS
//! and zero-crossing rate in continuous turbulence, and its power spectral
//! density ([`crate::analysis::gust`], [`crate::analysis::turbulence`]).
//!
//! Values are in state units (rad, rad/s, the file's speed unit; `nz(..)`
//! in the file's length unit per s^2), lengths and speeds in the file's
//! units.

use crate::analysis::gust::{self, OneMinusCosine};
use crate::analysis::turbulence::{self, Turbulence};
use crate::model::{assemble, ModelKind, StateSpace};
use crate::report::plot::{self, Axes, Series};
use crate::study::analyze::UnitsDoc;
use crate::study::response::{output_unit, Skipped};
use crate::study::table::Table;
use crate::vehicle::{Air, Vehicle};
use crate::Error;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Frequencies of the spectral densities (log-spaced).
const PSD_POINTS: usize = 200;
/// Stored samples of a time response in a chart.
const CHART_POINTS: usize = 1500;

/// What to compute.
#[derive(Debug, Clone)]
pub struct GustSpec {
    pub outputs: Vec<String>,
    pub models: Vec<ModelKind>,
    /// The model list was `all`: a model that cannot be built or lacks an
    /// output is skipped with a note.
    pub lenient: bool,
    /// Speed override, file units.
    pub speed: Option<f64>,
    /// ISA altitude override, file length unit (the density follows).
    pub altitude: Option<f64>,
    /// Design gust velocity `U_ds` (file speed unit); `None`: 14 CFR
    /// 25.341(a) at the altitude with `f_g`.
    pub velocity: Option<f64>,
    /// Flight-profile alleviation factor of the rule.
    pub f_g: f64,
    /// Gradient distances `H`, file length unit.
    pub h: Vec<f64>,
    pub turbulence: Turbulence,
    /// Frequency range of the spectral densities, rad/s.
    pub omega: (f64, f64),
}

impl GustSpec {
    /// The defaults for `v`: the rule's tuning range of H, von Karman
    /// turbulence of unit RMS and L = 2,500 ft, densities 0.1-1000 rad/s.
    pub fn new(v: &Vehicle<f64>, outputs: Vec<String>) -> Self {
        GustSpec {
            outputs,
            models: vec![ModelKind::Elastic],
            lenient: false,
            speed: None,
            altitude: None,
            velocity: None,
            f_g: 1.0,
            h: gust::tuning_distances(v.units.length_to_m()),
            turbulence: Turbulence {
                spectrum: turbulence::Spectrum::VonKarman,
                sigma: 1.0,
                scale: turbulence::DEFAULT_SCALE_FT * crate::vehicle::units::FT
                    / v.units.length_to_m(),
            },
            omega: (0.1, 1000.0),
        }
    }
}

/// One 1-cos gust's peak.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct GustPeakDoc {
    /// Gradient distance, file length unit.
    pub h: f64,
    /// Design velocity `U_ds`, file speed unit.
    pub u: f64,
    /// The output's value of largest magnitude (signed).
    pub peak: f64,
    /// Its time after the gust's start, s.
    pub t_peak: f64,
}

/// One output of one model.
#[derive(Debug, Clone, Serialize)]
pub struct OutputGustDoc {
    pub output: String,
    pub unit: String,
    /// The tuned-gust sweep, one entry per H.
    pub one_minus_cosine: Vec<GustPeakDoc>,
    /// The gust of the sweep with the largest `|peak|`.
    pub critical: GustPeakDoc,
    /// RMS in the turbulence (`None` with a note when undefined).
    pub rms: Option<f64>,
    /// Mean zero-crossing rate, Hz (`None` with a note when undefined).
    pub n0: Option<f64>,
    /// One-sided PSD at `GustDoc::omega`, unit^2 per rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub psd: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// One model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelGustDoc {
    pub kind: ModelKind,
    /// Every pole in the open left half-plane (else RMS is undefined).
    pub stable: bool,
    pub outputs: Vec<OutputGustDoc>,
    #[serde(skip)]
    pub(crate) model: StateSpace<f64>,
}

/// The gusts of a document.
#[derive(Debug, Clone, Serialize)]
pub struct GustInputDoc {
    /// `given` or `14 CFR 25.341(a)`.
    pub velocity: String,
    /// The rule's flight-profile alleviation factor (with the rule).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f_g: Option<f64>,
    /// Gradient distances, file length unit.
    pub h: Vec<f64>,
    /// Design velocity at each H, file speed unit.
    pub u: Vec<f64>,
}

/// The turbulence of a document.
#[derive(Debug, Clone, Serialize)]
pub struct TurbulenceDoc {
    pub spectrum: &'static str,
    /// RMS gust velocity, file speed unit.
    pub sigma: f64,
    /// Scale length, file length unit.
    pub scale: f64,
}

/// The `flexdyn gust --json` document.
#[derive(Debug, Clone, Serialize)]
pub struct GustDoc {
    pub aircraft: String,
    pub units: UnitsDoc,
    /// Flight speed, file units.
    pub speed: f64,
    pub density: f64,
    /// ISA altitude, file length unit (when the file gives one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitude: Option<f64>,
    pub gust: GustInputDoc,
    pub turbulence: TurbulenceDoc,
    /// Frequencies of the spectral densities, rad/s.
    pub omega: Vec<f64>,
    pub models: Vec<ModelGustDoc>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<Skipped>,
}

fn check_spec(v: &Vehicle<f64>, spec: &GustSpec) -> Result<(), Error> {
    fn invalid(m: impl Into<String>) -> Error {
        crate::study::invalid(m)
    }
    if spec.outputs.is_empty() {
        return Err(invalid("outputs: give at least one output, e.g. q_cb"));
    }
    if spec.models.is_empty() {
        return Err(invalid("models: give at least one model"));
    }
    if spec.h.is_empty() || spec.h.len() > 1000 {
        return Err(invalid(format!(
            "H: expected 1 to 1000 gradient distances, found {}",
            spec.h.len()
        )));
    }
    if let Some(h) = spec.h.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
        return Err(invalid(format!(
            "H: expected positive gradient distances ({}), found {}",
            v.units.length(),
            crate::fmt::sig(*h, 4)
        )));
    }
    let t = &spec.turbulence;
    for (what, x) in [
        ("sigma (RMS gust velocity)", t.sigma),
        ("L (scale length)", t.scale),
    ] {
        if !(x.is_finite() && x > 0.0) {
            return Err(invalid(format!(
                "{what}: expected a positive number, found {}",
                crate::fmt::sig(x, 4)
            )));
        }
    }
    if !(spec.f_g.is_finite() && spec.f_g > 0.0) {
        return Err(invalid(format!(
            "Fg: expected a positive alleviation factor, found {}",
            crate::fmt::sig(spec.f_g, 4)
        )));
    }
    let (lo, hi) = spec.omega;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(invalid(format!(
            "frequency range: expected 0 < wmin < wmax (rad/s), found {} .. {}",
            crate::fmt::sig(lo, 4),
            crate::fmt::sig(hi, 4)
        )));
    }
    Ok(())
}

/// The vehicle at the spec's speed and altitude, with its accelerometers.
fn flight(v: &Vehicle<f64>, spec: &GustSpec) -> Result<Vehicle<f64>, Error> {
    let mut veh = v.clone();
    if let Some(a) = spec.altitude {
        let m = a * v.units.length_to_m();
        let (lo, hi) = (
            crate::vehicle::atmosphere::H_MIN,
            crate::vehicle::atmosphere::H_MAX,
        );
        if !(m.is_finite() && (lo..=hi).contains(&m)) {
            return Err(crate::study::invalid(format!(
                "altitude: expected an ISA altitude from {} to {} {}, found {}",
                crate::fmt::sig(lo / v.units.length_to_m(), 5),
                crate::fmt::sig(hi / v.units.length_to_m(), 5),
                v.units.length(),
                crate::fmt::sig(a, 5)
            )));
        }
        veh.flight.air = Air::Altitude(a);
    }
    if let Some(s) = spec.speed {
        crate::vehicle::plausible::check_speed(&veh, s)
            .map_err(|m| crate::study::invalid(format!("speed: {m}")))?;
        veh.flight.speed = s;
    }
    Ok(crate::model::accelerometer::with_requested(&veh, &spec.outputs)?.unwrap_or(veh))
}

/// The design velocity at each H.
fn velocities(veh: &Vehicle<f64>, spec: &GustSpec) -> Result<Vec<f64>, Error> {
    match spec.velocity {
        Some(u) => {
            let max = veh.flight.speed.abs();
            if !(u.is_finite() && u.abs() <= max) {
                return Err(crate::study::invalid(format!(
                    "U: expected a finite design gust velocity within +-{} {} (the flight speed), \
                     found {}",
                    crate::fmt::sig(max, 4),
                    veh.units.speed(),
                    crate::fmt::sig(u, 4)
                )));
            }
            Ok(vec![u; spec.h.len()])
        }
        None => spec
            .h
            .iter()
            .map(|&h| {
                gust::rule_velocity(veh, h, spec.f_g).ok_or_else(|| {
                    crate::study::invalid(
                        "U: the file gives a density, not an altitude: give the design gust \
                         velocity (the rule's velocity needs an ISA altitude)",
                    )
                })
            })
            .collect(),
    }
}

/// Compute the document.
pub fn gust_doc(v: &Vehicle<f64>, spec: &GustSpec) -> Result<GustDoc, Error> {
    check_spec(v, spec)?;
    let veh = flight(v, spec)?;
    let us = velocities(&veh, spec)?;
    let omega = crate::analysis::response::log_space(spec.omega.0, spec.omega.1, PSD_POINTS)?;
    let mut models = Vec::new();
    let mut skipped = Vec::new();
    for &kind in &spec.models {
        let built = assemble(&veh, kind).map_err(Error::from).and_then(|m| {
            let ks = spec
                .outputs
                .iter()
                .map(|o| crate::analysis::residues::output_index(&m, o))
                .collect::<Result<Vec<_>, _>>()?;
            Ok((m, ks))
        });
        let (m, ks) = match built {
            Ok(x) => x,
            Err(e) if spec.lenient && spec.models.len() > 1 => {
                skipped.push(Skipped {
                    kind,
                    reason: e.to_string(),
                });
                continue;
            }
            Err(e) => return Err(e),
        };
        let doc = model_doc(&m, &ks, spec, &us, &omega, &veh)
            .map_err(|e| e.context(format!("{} model", kind.name())))?;
        models.push(doc);
    }
    if models.is_empty() {
        let why: Vec<String> = skipped
            .iter()
            .map(|s| format!("{}: {}", s.kind.name(), s.reason))
            .collect();
        return Err(crate::study::invalid(format!(
            "no model can give these outputs ({})",
            why.join("; ")
        )));
    }
    Ok(GustDoc {
        aircraft: v.name.clone(),
        units: UnitsDoc::of(v),
        speed: veh.flight.speed,
        density: veh.density(),
        altitude: match veh.flight.air {
            Air::Altitude(a) => Some(a),
            Air::Density(_) => None,
        },
        gust: GustInputDoc {
            velocity: match spec.velocity {
                Some(_) => "given".into(),
                None => "14 CFR 25.341(a)".into(),
            },
            f_g: spec.velocity.is_none().then_some(spec.f_g),
            h: spec.h.clone(),
            u: us,
        },
        turbulence: TurbulenceDoc {
            spectrum: spec.turbulence.spectrum.name(),
            sigma: spec.turbulence.sigma,
            scale: spec.turbulence.scale,
        },
        omega,
        models,
        skipped,
    })
}

fn model_doc(
    m: &StateSpace<f64>,
    ks: &[usize],
    spec: &GustSpec,
    us: &[f64],
    omega: &[f64],
    veh: &Vehicle<f64>,
) -> Result<ModelGustDoc, Error> {
    let stable = crate::linalg::eigen(&m.a)?
        .values
        .iter()
        .all(|l| l.re < 0.0);
    let mut outputs = Vec::with_capacity(ks.len());
    for (&k, name) in ks.iter().zip(&spec.outputs) {
        let mut sweep = Vec::with_capacity(spec.h.len());
        for (&h, &u) in spec.h.iter().zip(us) {
            let (t, y) = gust::peak_response(m, k, &OneMinusCosine { h, u })
                .map_err(|e| crate::study::invalid(format!("{name}: {e}")))?;
            sweep.push(GustPeakDoc {
                h,
                u,
                peak: y,
                t_peak: t,
            });
        }
        let critical = *sweep
            .iter()
            .max_by(|a, b| a.peak.abs().total_cmp(&b.peak.abs()))
            .unwrap_or(&sweep[0]);
        let mut notes = Vec::new();
        let mut defined = |r: Result<f64, turbulence::TurbulenceError>, what: &str| match r {
            Ok(x) => Some(x),
            Err(e) => {
                notes.push(format!("{what}: {e}"));
                None
            }
        };
        let rms = defined(turbulence::rms(m, k, &spec.turbulence, false), "rms");
        let n0 = defined(turbulence::rms(m, k, &spec.turbulence, true), "n0");
        let psd = match stable {
            true => Some(
                turbulence::psd(m, k, &spec.turbulence, omega)
                    .map_err(|e| crate::study::invalid(format!("{name}: {e}")))?,
            ),
            false => None,
        };
        outputs.push(OutputGustDoc {
            output: name.clone(),
            unit: output_unit(name, veh),
            one_minus_cosine: sweep,
            critical,
            rms,
            n0,
            psd,
            notes,
        });
    }
    Ok(ModelGustDoc {
        kind: m.kind,
        stable,
        outputs,
        model: m.clone(),
    })
}

fn num(x: f64) -> String {
    crate::fmt::sig(x, 5)
}

fn opt(x: Option<f64>) -> String {
    x.map_or("-".into(), num)
}

/// A file-name fragment for an output (`nz(x=1,y=0)` -> `nz_x_1_y_0`).
pub fn slug(output: &str) -> String {
    let s: String = output
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let s = s.trim_matches('_').to_string();
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if !(c == '_' && out.ends_with('_')) {
            out.push(c);
        }
    }
    out
}

impl GustDoc {
    fn lengths(&self) -> &'static str {
        self.units.length
    }
    fn speeds(&self) -> &'static str {
        self.units.speed
    }

    /// One line on the flight condition, the gusts and the turbulence.
    pub fn heading(&self) -> String {
        let (h0, h1) = (
            self.gust.h.iter().copied().fold(f64::INFINITY, f64::min),
            self.gust
                .h
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
        );
        let velocity = match &self.gust.f_g {
            Some(f) => format!(
                "U_ds by 14 CFR 25.341(a) (Fg = {}) from {} to {} {}",
                num(*f),
                num(self.gust.u.iter().copied().fold(f64::INFINITY, f64::min)),
                num(self
                    .gust
                    .u
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max)),
                self.speeds()
            ),
            None => format!(
                "U_ds = {} {} (given)",
                num(self.gust.u.first().copied().unwrap_or(0.0)),
                self.speeds()
            ),
        };
        let alt = self.altitude.map_or(String::new(), |a| {
            format!(", altitude {} {}", num(a), self.lengths())
        });
        format!(
            "{} at V = {} {}{alt}, density {} {}: 1-cos vertical gusts, H = {} to {} {} ({} \
             values), {velocity}; {} turbulence, sigma = {} {}, L = {} {}",
            self.aircraft,
            num(self.speed),
            self.speeds(),
            num(self.density),
            self.units.density,
            num(h0),
            num(h1),
            self.lengths(),
            self.gust.h.len(),
            self.turbulence.spectrum,
            num(self.turbulence.sigma),
            self.speeds(),
            num(self.turbulence.scale),
            self.lengths()
        )
    }

    /// Per model and output: the critical gust, RMS and N0.
    pub fn summary_table(&self) -> Table {
        let header = vec![
            "Model".into(),
            "Output".into(),
            "Unit".into(),
            format!("Critical H ({})", self.lengths()),
            format!("U_ds ({})", self.speeds()),
            "Peak".into(),
            "t_peak (s)".into(),
            "RMS".into(),
            "N0 (Hz)".into(),
        ];
        let mut rows = Vec::new();
        for m in &self.models {
            for o in &m.outputs {
                rows.push(vec![
                    m.kind.name().to_string(),
                    o.output.clone(),
                    o.unit.clone(),
                    num(o.critical.h),
                    num(o.critical.u),
                    num(o.critical.peak),
                    format!("{:.4}", o.critical.t_peak),
                    opt(o.rms),
                    opt(o.n0),
                ]);
            }
        }
        Table { header, rows }
    }

    /// The sweep: one row per H, one column per model and output (peaks).
    pub fn sweep_table(&self) -> Table {
        let mut header = vec![
            format!("H ({})", self.lengths()),
            format!("U_ds ({})", self.speeds()),
        ];
        for m in &self.models {
            for o in &m.outputs {
                header.push(format!("{} {}", m.kind.name(), o.output));
            }
        }
        let rows = (0..self.gust.h.len())
            .map(|i| {
                let mut r = vec![num(self.gust.h[i]), num(self.gust.u[i])];
                for m in &self.models {
                    for o in &m.outputs {
                        r.push(num(o.one_minus_cosine[i].peak));
                    }
                }
                r
            })
            .collect();
        Table { header, rows }
    }

    fn notes(&self) -> String {
        let mut s = crate::study::response::skipped_notes(&self.skipped);
        for m in &self.models {
            for o in &m.outputs {
                for n in &o.notes {
                    s.push_str(&format!("note: {} {}: {n}\n", m.kind.name(), o.output));
                }
            }
        }
        s
    }

    /// The text of `flexdyn gust`.
    pub fn to_text(&self) -> String {
        format!(
            "{}\n{}\n\nPeaks over the gradient distances\n{}\n{}",
            self.heading(),
            self.summary_table().to_text(),
            self.sweep_table().to_text(),
            self.notes()
        )
    }

    /// CSV: one row per model, output and H (RMS and N0 repeated).
    pub fn to_csv(&self) -> String {
        let header = [
            "model", "output", "unit", "h", "u", "peak", "t_peak", "rms", "n0",
        ]
        .map(String::from)
        .to_vec();
        let e = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:e}"));
        let mut rows = Vec::new();
        for m in &self.models {
            for o in &m.outputs {
                for p in &o.one_minus_cosine {
                    rows.push(vec![
                        m.kind.name().to_string(),
                        o.output.clone(),
                        o.unit.clone(),
                        format!("{:e}", p.h),
                        format!("{:e}", p.u),
                        format!("{:e}", p.peak),
                        format!("{:e}", p.t_peak),
                        e(o.rms),
                        e(o.n0),
                    ]);
                }
            }
        }
        Table { header, rows }.to_csv()
    }

    /// The charts of every output into `dir`: `envelope_<output>.svg` (peak
    /// magnitude over H), `gusts_<output>.svg` (the critical gust's
    /// response of each model), `sweep_<output>.svg` (the first model's
    /// responses over H), `psd_<output>.svg`. Returns the files written.
    pub fn write_plots(&self, dir: &Path) -> Result<Vec<PathBuf>, Error> {
        let labelled: Vec<(String, &ModelGustDoc)> = self
            .models
            .iter()
            .map(|m| (m.kind.title().to_string(), m))
            .collect();
        let mut files = write_charts(dir, self, &labelled)?;
        if let Some(m) = self.models.first() {
            for o in &m.outputs {
                let path = dir.join(format!("sweep_{}.svg", slug(&o.output)));
                let step = self.gust.h.len().div_ceil(6).max(1);
                let mut series = Vec::new();
                for p in o.one_minus_cosine.iter().step_by(step) {
                    let kk = crate::analysis::residues::output_index(&m.model, &o.output)?;
                    let (t, y) = history(&m.model, kk, p)?;
                    series.push(Series::new(
                        format!("H = {} {}", num(p.h), self.lengths()),
                        t,
                        y,
                    ));
                }
                let axes = Axes::new(
                    format!(
                        "{}: {} 1-cos gust responses ({} model)",
                        self.aircraft,
                        o.output,
                        m.kind.name()
                    ),
                    "time (s)",
                    format!("{} ({})", o.output, o.unit),
                )
                .hline(0.0);
                write(&path, &axes, &series)?;
                files.push(path);
            }
        }
        Ok(files)
    }
}

fn write(path: &Path, axes: &Axes, series: &[Series]) -> Result<(), Error> {
    let svg = plot::line_chart(axes, series).map_err(|e| crate::study::chart("plot", e))?;
    plot::write_svg(path, &svg).map_err(|e| Error::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The response of output `k` to one gust, at most [`CHART_POINTS`] samples.
fn history(m: &StateSpace<f64>, k: usize, p: &GustPeakDoc) -> Result<(Vec<f64>, Vec<f64>), Error> {
    let (t, y) = gust::response(m, k, &OneMinusCosine { h: p.h, u: p.u })
        .map_err(|e| crate::study::invalid(e.to_string()))?;
    let stride = t.len().div_ceil(CHART_POINTS).max(1);
    Ok((
        t.iter().step_by(stride).copied().collect(),
        y.iter().step_by(stride).copied().collect(),
    ))
}

/// The envelope, critical-gust and PSD charts of every output of `doc`,
/// one series per labelled model (models of `doc` or of other documents
/// with the same outputs and gusts: open and closed loop).
pub fn write_charts(
    dir: &Path,
    doc: &GustDoc,
    models: &[(String, &ModelGustDoc)],
) -> Result<Vec<PathBuf>, Error> {
    let mut files = Vec::new();
    let Some((_, first)) = models.first() else {
        return Ok(files);
    };
    for (k, o) in first.outputs.iter().enumerate() {
        let s = slug(&o.output);
        let ylabel = format!("{} ({})", o.output, o.unit);
        // the tuned-gust envelope
        let series: Vec<Series> = models
            .iter()
            .map(|(label, m)| {
                let p = &m.outputs[k].one_minus_cosine;
                Series::new(
                    label.clone(),
                    p.iter().map(|p| p.h).collect(),
                    p.iter().map(|p| p.peak.abs()).collect(),
                )
            })
            .collect();
        let axes = Axes::new(
            format!(
                "{}: tuned 1-cos gust envelope of {}",
                doc.aircraft, o.output
            ),
            format!("gradient distance H ({})", doc.lengths()),
            format!("peak |{}| ({})", o.output, o.unit),
        )
        .points();
        let path = dir.join(format!("envelope_{s}.svg"));
        write(&path, &axes, &series)?;
        files.push(path);
        // each model's critical gust
        let mut series = Vec::new();
        for (label, m) in models {
            let c = &m.outputs[k].critical;
            let kk = crate::analysis::residues::output_index(&m.model, &o.output)?;
            let (t, y) = history(&m.model, kk, c)?;
            series.push(Series::new(
                format!("{label}, H = {} {}", num(c.h), doc.lengths()),
                t,
                y,
            ));
        }
        let axes = Axes::new(
            format!("{}: {} in the critical 1-cos gust", doc.aircraft, o.output),
            "time (s)",
            ylabel.clone(),
        )
        .hline(0.0);
        let path = dir.join(format!("gusts_{s}.svg"));
        write(&path, &axes, &series)?;
        files.push(path);
        // spectral densities (stable models)
        let series: Vec<Series> = models
            .iter()
            .filter_map(|(label, m)| {
                m.outputs[k].psd.as_ref().map(|p| {
                    let (w, y): (Vec<f64>, Vec<f64>) = doc
                        .omega
                        .iter()
                        .zip(p)
                        .filter(|(_, y)| **y > 0.0)
                        .map(|(w, y)| (*w, *y))
                        .unzip();
                    Series::new(label.clone(), w, y)
                })
            })
            .filter(|s| !s.x.is_empty())
            .collect();
        if !series.is_empty() {
            let axes = Axes::new(
                format!(
                    "{}: PSD of {} in {} turbulence (sigma = {} {}, L = {} {})",
                    doc.aircraft,
                    o.output,
                    doc.turbulence.spectrum,
                    num(doc.turbulence.sigma),
                    doc.speeds(),
                    num(doc.turbulence.scale),
                    doc.lengths()
                ),
                "frequency (rad/s)",
                format!("PSD ({}^2 per rad/s)", o.unit),
            )
            .log_x()
            .log_y();
            let path = dir.join(format!("psd_{s}.svg"));
            write(&path, &axes, &series)?;
            files.push(path);
        }
    }
    Ok(files)
}
