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
use crate::model::{ModelKind, StateSpace};
use crate::study::analyze::UnitsDoc;
use crate::study::response::{output_unit, Skipped};
use crate::vehicle::{Air, Vehicle};
use crate::Error;
use serde::Serialize;

mod charts;
mod text;
pub use charts::write_charts;

/// Frequencies of the spectral densities (log-spaced).
const PSD_POINTS: usize = 200;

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
    let (built, skipped) = crate::study::response::models_with_outputs(
        &veh,
        &spec.models,
        &spec.outputs,
        spec.lenient,
    )?;
    let mut models = Vec::with_capacity(built.len());
    for (m, ks) in &built {
        let doc = model_doc(m, ks, spec, &us, &omega, &veh)
            .map_err(|e| e.context(format!("{} model", m.kind.name())))?;
        models.push(doc);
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

pub(super) fn num(x: f64) -> String {
    crate::fmt::sig(x, 5)
}

pub(super) fn opt(x: Option<f64>) -> String {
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
